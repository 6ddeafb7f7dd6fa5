"""Motions stage: track every leg along its straight end-effector line and check the whole arm.

Motions run start → first target → … → last (→ first when closed). Between two targets the end
effector follows the straight segment that the ordering checked
(:func:`~swarmplan.planner.line_tracking.track_line`, steps of at most ``[plan] spacing``); from
the start configuration it follows the straight line from where the end effector starts. Every
motion is checked as joint-space lines between its waypoints with
:meth:`~swarmplan.collision.ArmChecker.motion_clear`; a motion that collides is reported, never
written as clear.
"""

from __future__ import annotations

import numpy as np

from swarmplan.ik import SequenceResult
from swarmplan.planner.line_tracking import track_line
from swarmplan.planner.result import Motion
from swarmplan.planner.setup import PlanContext

CLEARANCE_BUFFERS = (None, 0.02, 0.06)
"""Tracking attempts per leg: without the clearance push, then with it starting this far above
``link_margin`` [m]; the first clear attempt (else the clearest) is kept."""


def track(
    ctx: PlanContext,
    start: int | None,
    end: int,
    q_a: np.ndarray,
    q_b: np.ndarray,
    spacing: float,
) -> Motion:
    """Track one leg; if it collides, again with the clearance push, then a wider buffer.

    Args:
        ctx: The plan's context.
        start: Target index the leg leaves (``None``: the start configuration).
        end: Target index it reaches.
        q_a: Configuration it leaves [rad or m].
        q_b: Configuration it reaches [rad or m].
        spacing: Largest end-effector step between waypoints [m].
    """
    robot, checker = ctx.robot, ctx.checker
    best = None
    for buffer in CLEARANCE_BUFFERS:
        tracked = track_line(
            robot,
            q_a,
            q_b,
            robot.fk(q_a),
            robot.fk(q_b),
            spacing,
            clearance=None if buffer is None else ctx.clearance,
            clearance_margin=checker.link_margin,
            clearance_buffer=buffer or 0.0,
        )
        check = checker.motion_clear(tracked.waypoints)
        motion = Motion(
            start,
            end,
            tracked.waypoints,
            bool(check.clear),
            float(check.min_clearance),
            check.first_collision,
            tracked.max_line_error,
            tracked.joint_space_tail,
        )
        if best is None or (motion.clear, motion.min_clearance) > (best.clear, best.min_clearance):
            best = motion
        if motion.clear:
            break
    return best


def plan_motions(ctx: PlanContext, sequence: SequenceResult) -> tuple[Motion, ...]:
    """Every motion of the plan, in execution order (see the module docstring)."""
    configs = [s.result.q for s in sequence.steps]
    ends = [s.index for s in sequence.steps]
    legs: list[tuple[int | None, int, np.ndarray, np.ndarray]] = [
        (None, ends[0], ctx.scene.start, configs[0])
    ]
    legs += [(ends[k], ends[k + 1], configs[k], configs[k + 1]) for k in range(len(ends) - 1)]
    if ctx.scene.tour.closed and len(ends) > 1:
        legs.append((ends[-1], ends[0], configs[-1], configs[0]))
    return tuple(track(ctx, *leg, ctx.settings.spacing) for leg in legs)


def edge_motion_clear(ctx: PlanContext, sequence: SequenceResult, spacing: float):
    """A judge for :func:`~swarmplan.planner.ordering.screen_edges`.

    It tells whether the arm follows the edge (i, j) clear between ``sequence``'s configurations
    of i and j (a coarser ``spacing`` suffices: the check itself samples densely).
    """
    q_at = {s.index: s.result.q for s in sequence.steps}

    def edge_clear(i: int, j: int) -> bool:
        return track(ctx, i, j, q_at[i], q_at[j], spacing).clear

    return edge_clear
