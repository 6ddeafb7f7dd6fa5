"""The one check of a joint-space path: the whole arm, and the end effector by the motion's kind.

Every joint-space path the planner accepts or reports goes through :func:`check_path`: a
candidate line of a ladder (:class:`~swarmplan.planner.motions.ladder.Ladder`, a
reconfiguration is a ladder of zero length), a free motion's polylines inside RRT-Connect
(:class:`~swarmplan.planner.motions.edges.EdgeBook`), every motion of the plan as executed
(:func:`~swarmplan.planner.motions.assemble.checked_motion`) and the chords of a smooth timed
path (:func:`~swarmplan.planner.timing.timed_plan.check_timed`). A path is straight joint-space
lines between its waypoints, and it is checked at every point of them, not only at the samples:

* **Arm.** The whole arm keeps the checker's ``link_margin`` from the obstacles and does not
  touch itself, proven between samples: exactly
  (:func:`~swarmplan.collision.motion.motion_clear`: the measured minimum, the proven bound and
  the first collision) or, for the many candidate checks, coarse to fine
  (:func:`~swarmplan.collision.motion.motion_clear_fast`: only whether it is clear and the
  first segment that is not). A timed path's chords are
  checked by a checker whose margin is widened by the chord allowance.
* **End effector.** For a ``line`` motion it stays within ``tolerance`` of its segment
  ``a → b``, for a ``reconfigure`` motion within ``tolerance`` of its target ``a``, proven
  (:func:`~swarmplan.collision.ee_path.ee_path_check`). A ``free`` motion claims nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.collision import ArmChecker
from swarmplan.collision.bounds import ee_lever_arms
from swarmplan.collision.ee_path import EEPathCheck, ee_path_check
from swarmplan.collision.motion import MotionCollision
from swarmplan.planner.result import MotionKind
from swarmplan.planner.world import World


@dataclass(frozen=True)
class PathCheck:
    """A checked joint-space path (see the module docstring).

    Attributes:
        arm_clear: The whole arm keeps the checker's ``link_margin`` at every point (proven).
        min_clearance: Smallest link–obstacle clearance over the samples [m] (``nan`` from
            the fast check, which measures none).
        clearance_bound: Proven lower bound of the clearance at every point [m]; from the fast
            check, the checker's ``link_margin`` when clear (what it proves), else ``-inf``.
        first_collision: The first place the arm is not clear (``None`` when clear, and from
            the fast check).
        segment: Index of the first polyline segment not proven: the arm's, else the end
            effector's; ``-1`` when the path is clear.
        ee: The end-effector check (``None`` for a free motion, or when it was skipped).
        within: The end effector is proven within the tolerance (``True`` for a free motion,
            ``False`` when its check was skipped).
    """

    arm_clear: bool
    min_clearance: float
    clearance_bound: float
    first_collision: MotionCollision | None
    segment: int
    ee: EEPathCheck | None
    within: bool

    @property
    def clear(self) -> bool:
        """The arm is clear and the end effector within the tolerance, everywhere."""
        return self.arm_clear and self.within

    @property
    def line_error(self) -> float:
        """The end effector's distance from its segment [m].

        The proven bound when within the tolerance, else the largest measured; ``nan`` without
        an end-effector check.
        """
        if self.ee is None:
            return float("nan")
        return float(self.ee.deviation_bound if self.ee.within else self.ee.max_deviation)


def _arm(checker: ArmChecker, W: np.ndarray, fast: bool):
    """``(clear, min_clearance, clearance_bound, first_collision, segment)`` of the arm."""
    if fast:
        clear, segment = checker.motion_is_clear(W)
        bound = checker.link_margin if clear else -np.inf
        return clear, float("nan"), bound, None, segment
    arm = checker.motion_clear(W)
    c = arm.first_collision
    segment = -1 if c is None else c.segment
    return arm.clear, arm.min_clearance, arm.clearance_bound, c, segment


def check_path(
    checker: ArmChecker,
    waypoints: np.ndarray,
    kind: MotionKind,
    a: np.ndarray | None = None,
    b: np.ndarray | None = None,
    tolerance: float | None = None,
    *,
    fast: bool = False,
    stop_at_arm: bool = False,
) -> PathCheck:
    """Check a joint-space path with the whole arm and, by its kind, the end effector.

    Args:
        checker: The whole-arm checker (its robot, obstacles and ``link_margin``); a timed
            path's chords use one whose margin is widened by the chord allowance.
        waypoints: Configurations, shape (M, nq) [rad or m], executed as straight joint lines.
        kind: ``"line"`` (the end effector near ``a → b``), ``"reconfigure"`` (near ``a``;
            ``b`` is ignored) or ``"free"`` (no end-effector check; ``a``, ``b`` ignored).
        a: Start of the segment, or the target of a reconfiguration [m].
        b: End of the segment [m].
        tolerance: Largest distance of the end effector from its segment [m] (positive; not
            used for a free motion).
        fast: Check the arm coarse to fine, as for candidates
            (:meth:`~swarmplan.collision.arm.ArmChecker.motion_is_clear`), instead of exactly
            (:meth:`~swarmplan.collision.arm.ArmChecker.motion_clear`).
        stop_at_arm: Skip the end-effector check when the arm is not clear.

    Returns:
        The check.
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    arm_clear, c_min, bound, collision, segment = _arm(checker, W, fast)
    ee, within = None, kind == "free"
    if kind != "free" and (arm_clear or not stop_at_arm):
        end = a if kind == "reconfigure" else b
        robot = checker.robot
        ee = ee_path_check(robot, ee_lever_arms(robot), W, a, end, tolerance)
        within = ee.within
        if arm_clear and not within:
            segment = ee.first_violation[0]
    return PathCheck(bool(arm_clear), float(c_min), float(bound), collision, segment, ee, within)


def motion_ends(
    world: World, kind: MotionKind, start: int | None, end: int | None, waypoints: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | tuple[None, None]:
    """The segment a motion's end effector follows: ``(a, b)`` [m] (``b = a``: a target).

    Args:
        world: The cell (its targets and robot).
        kind: The motion's kind (a ``reconfigure`` motion stays at ``a``; a ``free`` one
            follows no segment: ``(None, None)``).
        start: Target index the motion leaves (``None``: the start configuration, where the end
            effector is at ``fk(waypoints[0])``).
        end: Target index it reaches (``None``: the start configuration).
        waypoints: Configurations, shape (M, nq) [rad or m].
    """
    if kind == "free":
        return None, None
    W = np.atleast_2d(waypoints)
    a = world.robot.fk(W[0]) if start is None else world.targets[start]
    if kind == "reconfigure":
        return a, a
    return a, (world.robot.fk(W[-1]) if end is None else world.targets[end])
