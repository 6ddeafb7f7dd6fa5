"""Motions stage: every motion checked by its kind, as it will be executed.

:func:`checked_motion` is the one check every motion of a plan goes through, whatever produced
it: :func:`~swarmplan.planner.motions.check.check_path` with the exact arm check — the whole arm
along every joint-space line between the waypoints (proven ≥ ``link_margin``), and for ``line``
and ``reconfigure`` motions the end effector within ``[plan] line_tolerance`` of its segment or
its target at every point. A motion that fails is reported, never written as clear.

:func:`assemble` turns a :class:`~swarmplan.planner.selection.Selection` into motions: each leg's
line, free or reconfigure motion. (A line motion may begin or end by settling the arm into its
configuration at the segment's end point, the end effector held there: that is on the segment,
so it stays part of the line.) The single-configuration
method's tracked lines (:func:`track`, :func:`plan_motions`) are checked the same way.
"""

from __future__ import annotations

import numpy as np

from swarmplan.collision.bounds import ee_lever_arms
from swarmplan.collision.ee_path import ee_path_length
from swarmplan.ik import SequenceResult
from swarmplan.planner.motions.check import check_path, motion_ends
from swarmplan.planner.motions.line_tracking import track_line
from swarmplan.planner.result import Motion, MotionKind
from swarmplan.planner.selection import START, Selection
from swarmplan.planner.stages import Stages
from swarmplan.planner.world import World

CLEARANCE_BUFFERS = (None, 0.02, 0.06)
"""Tracking attempts per leg (``single`` method): without the clearance push, then with it
starting this far above ``link_margin`` [m]; the first clear attempt (else the clearest) is kept."""


def checked_motion(
    world: World,
    line_tolerance: float,
    start: int | None,
    end: int | None,
    kind: MotionKind,
    waypoints: np.ndarray,
) -> Motion:
    """Check one motion by its kind (see the module docstring) and record what was measured.

    Args:
        world: The cell.
        line_tolerance: ``[plan] line_tolerance``: how far the end effector may be from its
            segment (or target) along a line or reconfigure motion [m].
        start: Target index the motion leaves (``None``: the start configuration).
        end: Target index it reaches (``None``: the start configuration).
        kind: ``"line"``, ``"free"`` or ``"reconfigure"``.
        waypoints: Configurations, shape (M, nq) [rad or m].
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    a, b = motion_ends(world, kind, start, end, W)
    check = check_path(world.checker, W, kind, a, b, line_tolerance)
    if kind == "free":
        length = ee_path_length(world.robot, ee_lever_arms(world.robot), W)
    else:
        length = float(np.linalg.norm(b - a))  # the segment it follows (0: it stays put)
    return Motion(
        start=start,
        end=end,
        kind=kind,
        waypoints=W,
        clear=check.clear,
        min_clearance=check.min_clearance,
        clearance_bound=check.clearance_bound,
        collision=check.first_collision,
        line_error=check.line_error,
        within_tolerance=check.within,
        ee_path_length=float(length),
        joint_path_length=float(np.abs(np.diff(W, axis=0)).sum()),
    )


def assemble(
    world: World, line_tolerance: float, selection: Selection, stages: Stages | None = None
) -> tuple[Motion, ...]:
    """The checked motions of a selection, in execution order (see the module docstring).

    Args:
        world: The cell.
        line_tolerance: ``[plan] line_tolerance`` [m].
        selection: The chosen configurations and the motions that join them.
        stages: Where progress is reported (one step per motion).
    """
    motions: list[Motion] = []
    for k, leg in enumerate(selection.legs):
        start = None if leg.start == START else leg.start
        end = None if leg.end == START else leg.end
        W = leg.motion.waypoints
        motions.append(checked_motion(world, line_tolerance, start, end, leg.kind, W))
        if stages is not None:
            stages.step("motions", k + 1, len(selection.legs))
    return tuple(motions)


def track(
    world: World,
    line_tolerance: float,
    start: int | None,
    end: int,
    q_a: np.ndarray,
    q_b: np.ndarray,
    spacing: float,
) -> Motion:
    """Track one leg (``single`` method); if it collides, again with the clearance push.

    Args:
        world: The cell.
        line_tolerance: ``[plan] line_tolerance`` [m].
        start: Target index the leg leaves (``None``: the start configuration).
        end: Target index it reaches.
        q_a: Configuration it leaves [rad or m].
        q_b: Configuration it reaches [rad or m].
        spacing: Largest end-effector step between waypoints [m].
    """
    robot, checker = world.robot, world.checker
    best = None
    for buffer in CLEARANCE_BUFFERS:
        tracked = track_line(
            robot,
            q_a,
            q_b,
            robot.fk(q_a),
            robot.fk(q_b),
            spacing,
            clearance=None if buffer is None else world.clearance,
            link_margin=checker.link_margin,
            clearance_buffer=buffer or 0.0,
        )
        motion = checked_motion(world, line_tolerance, start, end, "line", tracked.waypoints)
        if best is None or (motion.clear, motion.min_clearance) > (best.clear, best.min_clearance):
            best = motion
        if motion.clear:
            break
    return best


def plan_motions(
    world: World, line_tolerance: float, spacing: float, sequence: SequenceResult
) -> tuple[Motion, ...]:
    """Every tracked line of the ``single`` method, in execution order.

    Args:
        world: The cell.
        line_tolerance: ``[plan] line_tolerance`` [m].
        spacing: ``[plan] spacing``: largest end-effector step between waypoints [m].
        sequence: One configuration per target, in visiting order.
    """
    configs = [s.result.q for s in sequence.steps]
    ends = [s.index for s in sequence.steps]
    legs: list[tuple[int | None, int, np.ndarray, np.ndarray]] = [
        (None, ends[0], world.start, configs[0])
    ]
    legs += [(ends[k], ends[k + 1], configs[k], configs[k + 1]) for k in range(len(ends) - 1)]
    if world.closed and len(ends) > 1:
        legs.append((ends[-1], ends[0], configs[-1], configs[0]))
    return tuple(track(world, line_tolerance, *leg, spacing) for leg in legs)


def edge_motion_clear(
    world: World, line_tolerance: float, sequence: SequenceResult, spacing: float
):
    """A judge for :func:`~swarmplan.planner.ordering.screen_edges` (``single`` method).

    It tells whether the arm follows the edge (i, j) clear between ``sequence``'s configurations
    of i and j (a coarser ``spacing`` suffices: the check itself samples densely).
    """
    q_at = {s.index: s.result.q for s in sequence.steps}

    def edge_clear(i: int, j: int) -> bool:
        return track(world, line_tolerance, i, j, q_at[i], q_at[j], spacing).clear

    return edge_clear
