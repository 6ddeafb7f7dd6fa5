"""The budgets and tolerances of one free-motion query.

They live apart from :mod:`~swarmplan.planner.motions.free_motion` so that the OMPL wrapper
(:mod:`~swarmplan.planner.motions.rrt_connect`) can read them without importing the planner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class FreeMotionSettings:
    """Budgets and tolerances of :func:`plan_free_motion`.

    Attributes:
        planner: The OMPL planner; only ``"rrt_connect"`` (``og.RRTConnect``).
        max_iterations: Deterministic budget: RRT-Connect iterations per OMPL solve.
        max_time_s: Wall-clock safety cap [s] over all OMPL solves of one call. Reaching it
            returns ``None`` (machine-speed dependent), so set it well above the time
            ``max_iterations`` takes.
        range: RRT-Connect's maximum extension step [rad] (joint-space Euclidean); ``None`` for
            OMPL's default, 0.2 x the diagonal of the joint box.
        resolution: Discrete edge-check step as a fraction of the joint-box diagonal (OMPL's
            state-validity-checking resolution), 0 < resolution < 1. E.g. 0.005 on a 5-joint arm
            with [-pi, pi] limits is a step of 0.07 rad.
        simplify: Shorten the path by deterministic shortcutting and vertex reduction.
        shortcut_attempts: Random partial-shortcut attempts when simplifying.
        max_repairs: Total OMPL re-plans of edges that ``motion_valid`` rejects.
        repair_refinement: Factor applied to the resolution at each repair depth (0 < f < 1).
    """

    planner: Literal["rrt_connect"] = "rrt_connect"
    max_iterations: int = 10_000
    max_time_s: float = 30.0
    range: float | None = None
    resolution: float = 0.005
    simplify: bool = True
    shortcut_attempts: int = 100
    max_repairs: int = 4
    repair_refinement: float = 0.25

    def __post_init__(self) -> None:
        if self.planner != "rrt_connect":
            raise ValueError(f"planner must be 'rrt_connect', got {self.planner!r}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations}")
        if not self.max_time_s > 0.0:
            raise ValueError(f"max_time_s must be > 0, got {self.max_time_s}")
        if self.range is not None and not (math.isfinite(self.range) and self.range > 0.0):
            raise ValueError(f"range must be None or > 0 [rad], got {self.range}")
        if not 0.0 < self.resolution < 1.0:
            raise ValueError(f"resolution must be in (0, 1), got {self.resolution}")
        if self.shortcut_attempts < 0:
            raise ValueError(f"shortcut_attempts must be >= 0, got {self.shortcut_attempts}")
        if self.max_repairs < 0:
            raise ValueError(f"max_repairs must be >= 0, got {self.max_repairs}")
        if not 0.0 < self.repair_refinement < 1.0:
            raise ValueError(f"repair_refinement must be in (0, 1), got {self.repair_refinement}")
