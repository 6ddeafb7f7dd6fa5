"""What the planner returns: the frozen :class:`Plan` and its :class:`Motion` records.

Also ``Progress``, the callback through which a running plan reports (live viewers, terminals).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from swarmplan.collision.motion import MotionCollision
from swarmplan.ik import SequenceResult
from swarmplan.scene import Scene
from swarmplan.tour import TourResult

Progress = Callable[[str, dict], None]
"""``progress(stage, info)``: called as stages start and finish (and per target in IK)."""


@dataclass(frozen=True)
class Motion:
    """One motion of the plan.

    Attributes:
        start: Target index the motion leaves, or ``None`` for the start configuration.
        end: Target index it reaches.
        waypoints: Joint configurations, shape (M, nq) [rad or m]; the robot moves in straight
            joint-space lines between consecutive waypoints.
        clear: Whether the whole arm stays ``link_margin`` clear of obstacles and itself.
        min_clearance: Smallest link–obstacle clearance along the motion [m].
        collision: The first sample that is not clear, or ``None``.
        line_error: Largest distance of the end effector from its straight line [m].
        joint_space_tail: Waypoints closed by a plain joint-space line (see
            :mod:`swarmplan.planner.line_tracking`).
    """

    start: int | None
    end: int
    waypoints: np.ndarray
    clear: bool
    min_clearance: float
    collision: MotionCollision | None
    line_error: float
    joint_space_tail: int


@dataclass(frozen=True)
class Plan:
    """A complete plan and everything measured on the way.

    Attributes:
        scene: The scene planned.
        tour: The ordering solver's tour (order starts at the scene's first target).
        order: The visiting order actually used (the tour, possibly reversed).
        optimal_length: Proven optimum [m] of the final tour problem (with the arm-blocked
            edges) when the exact solver ran, else ``None``.
        segment_optimal_length: Proven optimum [m] under the paper's rule alone (segments
            only), when the exact solver ran.
        arm_blocked: Edges (i, j) blocked because the whole arm cannot follow their straight
            segment clear of the obstacles (found by planning, see ``[plan] repair_tour``).
        sequence: IK results in visiting order.
        target_clearance: Whole-arm clearance of each target configuration, in visiting order [m].
        target_clear: Whether each target configuration is clear, in visiting order.
        motions: The motions, in execution order.
        seed: Seed of the stochastic stages.
        timings: Wall time of each stage [s].
        problems: Why the plan is not complete and clear (empty when it is).
    """

    scene: Scene
    tour: TourResult
    order: tuple[int, ...]
    optimal_length: float | None
    segment_optimal_length: float | None
    arm_blocked: tuple[tuple[int, int], ...]
    sequence: SequenceResult
    target_clearance: np.ndarray
    target_clear: np.ndarray
    motions: tuple[Motion, ...]
    seed: int
    timings: dict[str, float] = field(default_factory=dict)
    problems: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """Whether every target is reached and every motion is clear."""
        return not self.problems

    @property
    def reversed(self) -> bool:
        """Whether the tour runs opposite to the solver's order."""
        return list(self.order) != [int(i) for i in self.tour.order]
