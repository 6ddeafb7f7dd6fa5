"""Colours of everything the viewer draws (RGB in [0, 1]); the browser test looks for some."""

from __future__ import annotations

from collections.abc import Sequence

from swarmplan.robot.dh import ROBOT_RGBA

ROBOT_RGB = tuple(ROBOT_RGBA[:3])
"""The Table-1 arm's links (orange, from its URDF materials)."""

OBSTACLE_RGB = (0.25, 0.42, 0.68)
"""Obstacles (blue-grey)."""

TARGET_RGB = (0.10, 0.65, 0.25)
"""Target spheres (green)."""

TOUR_RGB = (0.55, 0.10, 0.60)
"""The tour polyline (purple)."""

APPROACH_RGB = (0.75, 0.55, 0.80)
"""The line from the start end-effector position to the first target (light purple)."""

LIVE_TOUR_RGB = (0.90, 0.20, 0.55)
"""The best tour streamed while the ant colony runs (pink)."""

SWARM_RGB = (0.05, 0.70, 0.80)
"""QPSO swarm end-effector points streamed while solving (cyan)."""

BACKGROUND_TOP_RGB = (0.98, 0.98, 0.98)
BACKGROUND_BOTTOM_RGB = (0.80, 0.80, 0.80)
"""Background gradient (neutral grey, so colour tests see only the drawn objects)."""

FLOOR_RGB = (0.55, 0.55, 0.55)
"""Floor grid lines (grey)."""


def rgb_to_int(rgb: Sequence[float]) -> int:
    """Pack an RGB triple in [0, 1] into the ``0xRRGGBB`` integer three.js expects."""
    r, g, b = (min(255, max(0, round(float(c) * 255))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


FREE_RGB = (0.95, 0.55, 0.05)
"""The end-effector path of a free joint-space motion (orange), beside the tour's straight lines."""

START_RGB = (0.12, 0.12, 0.12)
"""The start configuration's end-effector marker and its "start" label (near black)."""
