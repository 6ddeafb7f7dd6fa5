"""Length units a scene or DH file may declare, and their size in metres.

Joint values in files are degrees (revolute) or the file's length unit (prismatic); the factor
per joint is :meth:`swarmplan.robot.Robot.display_factors`.
"""

from __future__ import annotations

METRES_PER_UNIT: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
"""Supported length units [m per unit]. Angles in files are always degrees."""
