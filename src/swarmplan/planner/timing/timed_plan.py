"""Trajectory stage: every motion of a plan timed under the joint limits, checked as executed.

:func:`time_plan` times each motion's checked polyline with
:func:`~swarmplan.planner.timing.methods.time_parametrize` (TOPP-RA; the arm starts and ends
every motion at rest) and strings the motions into one trajectory with ``[plan] dwell`` seconds
of rest at each target.

**Whatever is executed is what is checked.** A motion timed by ``polyline-rest`` follows the
polyline the planner checked, exactly. A TOPP-RA path (spline or circular blend) does not, so it
is accepted only after its own check, as strict as the motion's:

* **Samples.** :meth:`~swarmplan.planner.timing.timed_motion.TimedMotion.path_samples` samples the
  smooth path so that between consecutive samples no joint is farther from the straight chord than
  ``err_j`` (linear interpolation is off by at most ``h² max|p''_j| / 8``, with exact bounds on
  ``p''`` per spline piece or blend arc), with ``Σ_j w_j err_j ≤ δ``: ``w_j`` the larger of the
  collision geometry's and the end effector's lever arms, so no point of the arm (nor the end
  effector) is more than ``δ`` from where it is on the chord, at the matching parameter.
  ``δ = CHORD_ALLOWANCE × min(link_margin / 2, line_tolerance)`` (50 µm on the paper scene at a
  1 mm margin).
* **Arm.** The chords are checked with :func:`~swarmplan.planner.motions.check.check_path`, as
  every motion is, the arm exactly (proven clearance along straight joint lines between the
  samples) by a checker with margin ``link_margin + δ``, whose self pairs keep ``step + 2δ``
  (two points of the arm are each at most ``δ`` off): so the smooth path keeps ``link_margin``
  at every point, not only at the samples. Joint position limits: a blend lies in the convex
  hull of consecutive waypoints (its lines on the segments, each arc inside the triangle of its
  tangent points and corner), so it keeps them when the waypoints do; a spline's chords are
  checked widened by ``err``.
* **End effector.** For ``line`` and ``reconfigure`` motions, the same check keeps the end
  effector on the chords within ``line_tolerance − δ`` of its segment or target.

A smooth path that fails is rejected (the reason is kept), and the next candidate is tried:
the faster of spline and blend, then the other, then blends with a tenth and a hundredth of the
deviation budget (:func:`~swarmplan.planner.timing.methods.smooth_candidates`, the same choice
as ``method="auto"``), then ``polyline-rest`` — which needs no check and always exists. A motion
that
is not clear itself (the plan reports it) is timed by ``polyline-rest``: it is executed as
checked, never smoothed into something else.

**Dwell.** The arm rests ``[plan] dwell`` seconds once at each target, after the first motion
that arrives there (the return of a closed tour to its first target and a reconfiguration there
add none). The cycle time is the motions' durations plus the dwells.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from swarmplan.collision import ArmChecker
from swarmplan.collision.bounds import ee_lever_arms
from swarmplan.collision.motion import motion_step
from swarmplan.planner.motions.check import check_path, motion_ends
from swarmplan.planner.result import Motion
from swarmplan.planner.stages import Stages
from swarmplan.planner.timing.methods import smooth_candidates, time_parametrize
from swarmplan.planner.timing.timed_motion import JointLimits, TimedMotion
from swarmplan.planner.timing.trajectory import MotionTiming, Rejected, Trajectory
from swarmplan.planner.world import World
from swarmplan.scene.plan_section import PlanSettings

CHORD_ALLOWANCE = 0.1
"""``δ``, the largest distance of the smooth path from its checked chords, as a fraction of the
smaller of the motion check's step (``link_margin / 2``) and the line tolerance."""

POSITION_SLACK = 1e-12
"""Rounding allowed at the joint position limits [rad or m]."""


@dataclass
class _Checks:
    """What the smooth paths' checks need, built once per plan."""

    world: World
    line_tolerance: float
    allowance: float

    @cached_property
    def weights(self) -> np.ndarray:
        return np.maximum(self.world.checker.lever_arms, ee_lever_arms(self.world.robot))

    @cached_property
    def checker(self) -> ArmChecker:
        base, delta = self.world.checker, self.allowance
        margin = base.link_margin + delta
        return ArmChecker(
            base.robot,
            base.obstacles,
            margin,
            n_threads=base.n_threads,
            convex_hulls=base.convex_hulls,
            self_margin=motion_step(margin) + 2 * delta,
        )


def chord_allowance(link_margin: float, line_tolerance: float) -> float:
    """``δ`` [m]: :data:`CHORD_ALLOWANCE` × min(the motion check's step, line_tolerance) [m]."""
    return CHORD_ALLOWANCE * min(motion_step(link_margin), line_tolerance)


def check_timed(
    checks: _Checks, motion: Motion, timed: TimedMotion
) -> tuple[str | None, float, float, int]:
    """Check a smooth timed path as strictly as its motion (module docstring).

    Returns:
        ``(reason, clearance_bound, line_error, samples)``: ``reason`` is ``None`` when it
        passes; the bounds hold along the smooth path itself [m].
    """
    delta = checks.allowance
    robot = checks.world.robot
    Q, err = timed.path_samples(checks.weights, delta)
    if timed.in_polyline_hull:  # a blend stays inside the box of the waypoints' limits
        low = high = motion.waypoints
    else:  # the spline may overshoot: the chords, widened by how far the path can be off them
        low = np.minimum(Q[:-1], Q[1:]) - err
        high = np.maximum(Q[:-1], Q[1:]) + err
    outside = (low < robot.lower - POSITION_SLACK) | (high > robot.upper + POSITION_SLACK)
    if outside.any():
        joint = robot.joint_names[int(np.flatnonzero(outside.any(axis=0))[0])]
        return f"leaves joint {joint}'s position limits", -np.inf, np.inf, len(Q)
    kind = motion.kind
    a, b = motion_ends(checks.world, kind, motion.start, motion.end, motion.waypoints)
    tolerance = checks.line_tolerance - delta
    check = check_path(checks.checker, Q, kind, a, b, tolerance, stop_at_arm=True)
    clearance = check.clearance_bound - delta
    if not check.arm_clear:
        c = check.first_collision
        margin = f"link_margin + {delta * 1e3:.3g} mm"
        if c is None or not c.proven:
            what = "its clearance cannot be proven to keep " + margin
        elif c.self_collision:
            what = f"the arm comes too close to itself ({c.link} vs {c.obstacle})"
        else:
            what = f"{c.link} comes closer than {margin} to {c.obstacle}"
        return what, clearance, np.nan, len(Q)
    if check.ee is None:  # a free motion: nothing claimed about the end effector
        return None, clearance, np.nan, len(Q)
    line_error = check.line_error + delta
    if not check.within:
        what = "its segment" if kind == "line" else "its target"
        return (
            f"the end effector leaves {what} by {check.ee.max_deviation * 1e3:.3g} mm, more "
            f"than line_tolerance − {delta * 1e3:.3g} mm",
            clearance,
            line_error,
            len(Q),
        )
    return None, clearance, line_error, len(Q)


def time_motion(
    settings: PlanSettings,
    checks: _Checks,
    motion: Motion,
    limits: JointLimits,
    spent: list[float],
    check_spent: list[float],
) -> tuple[TimedMotion, tuple[Rejected, ...], float, float, int]:
    """Time one motion: the fastest candidate that passes its check, else ``polyline-rest``.

    Returns:
        ``(timed, rejected, clearance_bound, line_error, checked_samples)``.
    """
    t0 = time.perf_counter()
    exact = time_parametrize(motion.waypoints, limits, method="polyline-rest")
    spent.append(time.perf_counter() - t0)
    own = (exact, (), motion.clearance_bound, motion.line_error, 0)
    if settings.timing == "polyline-rest" or not motion.clear or exact.duration_s == 0:
        return own
    rejected: list[Rejected] = []
    budget = settings.timing_deviation
    W = motion.waypoints
    for timed, used in smooth_candidates(W, limits, exact, settings.timing, budget, spent):
        t0 = time.perf_counter()
        reason, clearance, line_error, samples = check_timed(checks, motion, timed)
        check_spent.append(time.perf_counter() - t0)
        if reason is None:
            return timed, tuple(rejected), clearance, line_error, samples
        rejected.append(Rejected(timed.method, used, timed.duration_s, reason))
    return exact, tuple(rejected), motion.clearance_bound, motion.line_error, 0


def time_plan(
    world: World,
    settings: PlanSettings,
    motions: tuple[Motion, ...],
    stages: Stages | None = None,
) -> Trajectory:
    """Time every motion of a plan and string them into one cycle (module docstring).

    Args:
        world: The cell: its joint limits, and the checker the smooth paths are checked with.
        settings: ``[plan]``: ``timing``, ``timing_deviation``, ``dwell``, ``rate_hz`` and the
            ``line_tolerance`` smooth line motions keep.
        motions: The plan's motions, in execution order.
        stages: Where progress is reported (one step per motion).

    Returns:
        The trajectory.
    """
    limits = world.limits
    allowance = chord_allowance(world.link_margin, settings.line_tolerance)
    checks = _Checks(world, settings.line_tolerance, allowance)
    spent: list[float] = []
    check_spent: list[float] = []
    visited: set[int] = set()
    out, clock = [], 0.0
    for k, motion in enumerate(motions):
        timed, rejected, clearance, line_error, samples = time_motion(
            settings, checks, motion, limits, spent, check_spent
        )
        if stages is not None:
            stages.step("trajectory", k + 1, len(motions))
        dwell = 0.0
        if motion.end is not None and motion.end not in visited:
            visited.add(motion.end)
            dwell = settings.dwell
        out.append(MotionTiming(timed, clock, dwell, rejected, clearance, line_error, samples))
        clock += timed.duration_s + dwell
    return Trajectory(
        limits,
        tuple(out),
        settings.dwell,
        settings.rate_hz,
        allowance,
        float(sum(spent)),
        float(sum(check_spent)),
    )
