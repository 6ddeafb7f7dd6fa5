"""Length units a scene or DH file may declare, and their size in metres."""

from __future__ import annotations

METRES_PER_UNIT: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
"""Supported length units [m per unit]. Angles in files are always degrees."""


def metres_per_unit(unit: str) -> float:
    """Return the size of one ``unit`` in metres.

    Raises:
        KeyError: If the unit is unknown (callers turn this into an :class:`InputError`).
    """
    return METRES_PER_UNIT[unit]
