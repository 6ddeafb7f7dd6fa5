"""What the planner returns: the frozen :class:`Plan` and its :class:`Motion` records."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from swarmplan.collision.motion import MotionCollision
from swarmplan.ik import SequenceResult
from swarmplan.planner.timing.trajectory import Trajectory
from swarmplan.scene import Scene
from swarmplan.tour import TourResult

MotionKind = Literal["line", "free", "reconfigure"]
MOTION_KINDS = ("line", "free", "reconfigure")


@dataclass(frozen=True)
class Motion:
    """One motion of the plan, checked as it is executed.

    Attributes:
        start: Target index the motion leaves, or ``None`` for the start configuration.
        end: Target index it reaches, or ``None`` for the start configuration (a return).
        kind: ``"line"``: the end effector follows the straight segment from ``start``'s point
            to ``end``'s, within ``[plan] line_tolerance`` at every point of the executed
            joint-space lines; ``"free"``: a collision-free joint-space path, the end effector
            anywhere; ``"reconfigure"``: the end effector stays at a target (within the
            tolerance) while the arm changes configuration.
        waypoints: Joint configurations, shape (M, nq) [rad or m]; the robot moves in straight
            joint-space lines between consecutive waypoints.
        clear: Whether the motion passes its kind's check: the whole arm keeps ``link_margin``
            from obstacles (proven at every point) and never touches itself, and for ``line``
            and ``reconfigure`` the end effector stays within the tolerance.
        min_clearance: Smallest link–obstacle clearance over the checked samples [m].
        clearance_bound: Proven lower bound of that clearance at every point [m].
        collision: The first place that is not clear, or ``None``.
        line_error: Proven bound of the end effector's distance from its segment (or target)
            [m]; ``nan`` for a free motion.
        within_tolerance: Whether ``line_error`` is within the tolerance (always ``True`` for a
            free motion).
        ee_path_length: The end effector's path length [m]: the segment's length for a line
            (the end effector follows it, within the tolerance), 0 for a reconfiguration, the
            measured length of the path for a free motion.
        joint_path_length: Σ over the joint-space lines of Σ_j |Δq_j| [rad or m].
    """

    start: int | None
    end: int | None
    kind: MotionKind
    waypoints: np.ndarray
    clear: bool
    min_clearance: float
    clearance_bound: float
    collision: MotionCollision | None
    line_error: float
    within_tolerance: bool
    ee_path_length: float
    joint_path_length: float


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
        arm_blocked: Edges (i, j) the whole arm cannot take as a line: with the ``single``
            method, edges whose one tracked line collides; with ``sets``, edges judged free
            or blocked although their segment is clear of the obstacles.
        sequence: IK results in visiting order.
        target_clearance: Whole-arm clearance of each target configuration, in visiting order [m].
        target_clear: Whether each target configuration is clear, in visiting order.
        motions: The motions, in execution order.
        seed: Seed of the stochastic stages.
        timings: Wall time of each stage [s].
        problems: Why the plan is not complete and clear (empty when it is).
        method: ``sets`` or ``single`` (``[plan] method``).
        edge_kinds: The judged edges (i < j): ``line``, ``free`` or ``blocked`` (``sets``).
        set_sizes: Configurations in each target's set (``sets``).
        movement: Joint movement of the chosen configurations' motions [rad] (``sets``).
        greedy_movement: The same for the greedy choice, for comparison [rad] (``None`` when
            the greedy choice gets stuck).
        free_on_line: Free motions on line edges in the chosen configurations' motions: the
            selection minimises ``movement`` plus 4π rad for each (``sets``).
        greedy_free_on_line: The same for the greedy choice.
        ordering_length: The tour's length as the ordering priced it [m] (line edges at their
            segment's length, free edges at their free motion's end-effector path length).
        reference_length: LKH-3's tour on the same costs [m] where the exact solver cannot run
            (``None``: it can, or elkai is not installed, or LKH found no tour).
        trajectory: The motions timed under the joint limits, with the cycle time
            (:mod:`~swarmplan.planner.timing.trajectory`); ``None`` until that stage has run.
        checks: The whole-arm checks the plan made, worker processes included
            (:mod:`~swarmplan.collision.queries`): ``configurations`` tested for collision and
            exact link–obstacle ``distance_queries``.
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
    method: str = "sets"
    edge_kinds: dict[tuple[int, int], str] = field(default_factory=dict)
    set_sizes: dict[int, int] = field(default_factory=dict)
    movement: float | None = None
    greedy_movement: float | None = None
    free_on_line: int | None = None
    greedy_free_on_line: int | None = None
    ordering_length: float | None = None
    reference_length: float | None = None
    trajectory: Trajectory | None = None
    checks: dict[str, int] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Whether every target is reached and every motion is clear."""
        return not self.problems

    @property
    def tour_length(self) -> float:
        """Σ of the end-effector path lengths of the motions between targets [m]."""
        return float(
            sum(m.ee_path_length for m in self.motions if m.start is not None and m.end is not None)
        )

    @property
    def reversed(self) -> bool:
        """Whether the tour runs opposite to the solver's order."""
        return list(self.order) != [int(i) for i in self.tour.order]
