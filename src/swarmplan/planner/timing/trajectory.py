"""Trajectory stage: every motion of a plan timed under the joint limits, checked as executed.

:func:`time_plan` times each motion's checked polyline with
:func:`~swarmplan.planner.timing.methods.
time_parametrize` (TOPP-RA; the arm starts and ends every motion at rest) and strings the
motions into one trajectory with ``[plan] dwell`` seconds of rest at each target.

**Whatever is executed is what is checked.** A motion timed by ``polyline-rest`` follows the
polyline the planner checked, exactly. A TOPP-RA path (spline or circular blend) does not, so it
is accepted only after its own check, as strict as the motion's:

* **Samples.** :meth:`~swarmplan.planner.timing.timed_motion.TimedMotion.path_samples` samples the
  smooth
  path so that between consecutive samples no joint is farther from the straight chord than
  ``err_j`` (linear interpolation is off by at most ``h² max|p''_j| / 8``, with exact bounds on
  ``p''`` per spline piece or blend arc), with ``Σ_j w_j err_j ≤ δ``: ``w_j`` the larger of the
  collision geometry's and the end effector's lever arms, so no point of the arm (nor the end
  effector) is more than ``δ`` from where it is on the chord, at the matching parameter.
  ``δ = CHORD_ALLOWANCE × min(link_margin / 2, line_tolerance)`` (50 µm on the paper scene at a
  1 mm margin).
* **Arm.** The chords are checked with :func:`~swarmplan.collision.motion.motion_clear`
  (proven clearance along straight joint lines between the samples) by a checker with margin
  ``link_margin + δ``, whose self pairs keep ``step + 2δ`` (two points of the arm are each at
  most ``δ`` off): so the smooth path keeps ``link_margin`` at every point, not only at the
  samples. Joint position limits: a blend lies in the convex hull of consecutive waypoints
  (its lines on the segments, each arc inside the triangle of its tangent points and corner),
  so it keeps them when the waypoints do; a spline's chords are checked widened by ``err``.
* **End effector.** For ``line`` and ``reconfigure`` motions, :func:`~swarmplan.collision.
  ee_path.ee_path_check` on the chords with ``line_tolerance − δ``.

A smooth path that fails is rejected (the reason is kept), and the next candidate is tried:
the faster of spline and blend, then the other, then blends with a tenth and a hundredth of the
deviation budget (:func:`~swarmplan.planner.timing.methods.smooth_candidates`, the same choice
as ``method="auto"``), then ``polyline-rest`` — which needs no check and always exists. A motion
that is not clear itself (the plan reports it) is timed by ``polyline-rest``: it is executed as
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
from swarmplan.collision.ee_path import ee_path_check
from swarmplan.collision.motion import motion_step
from swarmplan.planner.result import Motion
from swarmplan.planner.timing.methods import smooth_candidates, time_parametrize
from swarmplan.planner.timing.timed_motion import JointLimits, TimedMotion
from swarmplan.planner.world import PlanContext

CHORD_ALLOWANCE = 0.1
"""``δ``, the largest distance of the smooth path from its checked chords, as a fraction of the
smaller of the motion check's step (``link_margin / 2``) and the line tolerance."""

POSITION_SLACK = 1e-12
"""Rounding allowed at the joint position limits [rad or m]."""


@dataclass(frozen=True)
class Rejected:
    """A smooth timed path that failed its check.

    Attributes:
        method: ``toppra-spline`` or ``toppra-blend``.
        budget_rad: The deviation budget it was made with [rad].
        duration_s: Its duration [s].
        reason: Why it was rejected, one line.
    """

    method: str
    budget_rad: float
    duration_s: float
    reason: str


@dataclass(frozen=True)
class MotionTiming:
    """One motion of the plan, timed.

    Attributes:
        timed: The timed motion (rest to rest).
        start_s: When it starts within the cycle [s].
        dwell_s: Rest after it [s] (``[plan] dwell`` after a first arrival at a target, else 0).
        rejected: Smooth paths tried before it that failed their check, in the order tried.
        clearance_bound: Proven link–obstacle clearance along the executed path [m] (the
            motion's own for an exact method).
        line_error: Proven bound of the end effector's distance from its segment or target
            along the executed path [m]; ``nan`` for a free motion.
        checked_samples: Configurations of the smooth path re-checked (0: exact method).
    """

    timed: TimedMotion
    start_s: float
    dwell_s: float
    rejected: tuple[Rejected, ...]
    clearance_bound: float
    line_error: float
    checked_samples: int = 0

    @property
    def duration_s(self) -> float:
        """Duration of the motion [s]."""
        return self.timed.duration_s

    @property
    def method(self) -> str:
        """The timing method used (:mod:`swarmplan.planner.timing.methods`)."""
        return self.timed.method

    @property
    def end_s(self) -> float:
        """When the motion ends (its dwell starts) [s]."""
        return self.start_s + self.timed.duration_s


@dataclass(frozen=True)
class Trajectory:
    """The whole plan, timed: motions at rest at both ends, dwells at the targets.

    Attributes:
        limits: The joint limits it keeps.
        motions: The motions' timings, in execution order (the plan's motions).
        dwell_s: ``[plan] dwell`` [s].
        rate_hz: ``[plan] rate_hz``, the rate ``trajectory.csv`` is sampled at [Hz].
        allowance: ``δ`` of the smooth paths' checks [m] (module docstring).
        compute_time_s: Wall time of the parametrisation alone (every TOPP-RA and closed-form
            timing, the rejected ones included) [s].
        check_time_s: Wall time of the smooth paths' checks [s].
    """

    limits: JointLimits
    motions: tuple[MotionTiming, ...]
    dwell_s: float
    rate_hz: float
    allowance: float
    compute_time_s: float
    check_time_s: float

    @property
    def cycle_time_s(self) -> float:
        """Motions plus dwells [s]."""
        if not self.motions:
            return 0.0
        last = self.motions[-1]
        return last.end_s + last.dwell_s

    @property
    def motion_time_s(self) -> float:
        """Σ of the motions' durations [s]."""
        return float(sum(m.duration_s for m in self.motions))

    @property
    def dwell_time_s(self) -> float:
        """Σ of the dwells [s]."""
        return float(sum(m.dwell_s for m in self.motions))

    @cached_property
    def _starts(self) -> np.ndarray:
        return np.array([m.start_s for m in self.motions])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities, accelerations and motion index at cycle times ``t``.

        Args:
            t: Times from the start of the cycle [s]; before 0 the arm is at the first motion's
                start, after the cycle at the last motion's end, at rest.

        Returns:
            ``(q, qd, qdd, motion)``: (len(t), nq) each [rad, rad/s, rad/s² or m, m/s, m/s²]
            and the index of the motion being executed (or whose end the arm rests at).
        """
        t = np.asarray(t, dtype=float).ravel()
        k = np.clip(np.searchsorted(self._starts, t, side="right") - 1, 0, len(self.motions) - 1)
        nq = self.limits.nq
        q, qd, qdd = np.empty((len(t), nq)), np.empty((len(t), nq)), np.empty((len(t), nq))
        for index in np.unique(k):
            rows = k == index
            m = self.motions[index]
            q[rows], qd[rows], qdd[rows] = m.timed.sample(t[rows] - m.start_s)
        return q, qd, qdd, k

    def sample_uniform(
        self, rate_hz: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The trajectory at ``t = i / rate_hz``, ``i = 0 … ⌈cycle · rate_hz⌉``.

        The last sample is at or just after the end of the cycle (the arm at rest at its final
        configuration), so every sample is one period after the previous one.

        Args:
            rate_hz: Sampling rate [Hz] (default: :attr:`rate_hz`).

        Returns:
            ``(t, q, qd, qdd, motion)`` (see :meth:`sample`).
        """
        rate = self.rate_hz if rate_hz is None else float(rate_hz)
        if not rate > 0:
            raise ValueError(f"rate_hz must be positive, got {rate}")
        n = int(np.ceil(self.cycle_time_s * rate - 1e-9))
        t = np.arange(n + 1) / rate
        return (t, *self.sample(t))


@dataclass
class _Checks:
    """What the smooth paths' checks need, built once per plan."""

    ctx: PlanContext
    allowance: float

    @cached_property
    def weights(self) -> np.ndarray:
        return np.maximum(self.ctx.checker.lever_arms, ee_lever_arms(self.ctx.robot))

    @cached_property
    def ee_levers(self) -> np.ndarray:
        return ee_lever_arms(self.ctx.robot)

    @cached_property
    def checker(self) -> ArmChecker:
        base, delta = self.ctx.checker, self.allowance
        margin = base.link_margin + delta
        return ArmChecker(
            base.robot,
            base.obstacles,
            margin,
            n_threads=base.n_threads,
            convex_hulls=base.convex_hulls,
            self_margin=motion_step(margin) + 2 * delta,
        )


def chord_allowance(ctx: PlanContext) -> float:
    """``δ`` [m]: :data:`CHORD_ALLOWANCE` × min(the motion check's step, line_tolerance)."""
    return CHORD_ALLOWANCE * min(motion_step(ctx.link_margin), ctx.settings.line_tolerance)


def _segment(ctx: PlanContext, motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    """The segment (or point) the end effector must stay near, as in ``checked_motion``."""
    W = motion.waypoints
    robot, targets = ctx.robot, ctx.scene.targets
    a = robot.fk(W[0]) if motion.start is None else targets[motion.start]
    if motion.kind == "reconfigure":
        return a, a
    return a, (robot.fk(W[-1]) if motion.end is None else targets[motion.end])


def check_timed(
    ctx: PlanContext, checks: _Checks, motion: Motion, timed: TimedMotion
) -> tuple[str | None, float, float, int]:
    """Check a smooth timed path as strictly as its motion (module docstring).

    Returns:
        ``(reason, clearance_bound, line_error, samples)``: ``reason`` is ``None`` when it
        passes; the bounds hold along the smooth path itself [m].
    """
    delta = checks.allowance
    robot = ctx.robot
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
    arm = checks.checker.motion_clear(Q)
    if not arm.clear:
        c = arm.first_collision
        margin = f"link_margin + {delta * 1e3:.3g} mm"
        if c is None or not c.proven:
            what = "its clearance cannot be proven to keep " + margin
        elif c.self_collision:
            what = f"the arm comes too close to itself ({c.link} vs {c.obstacle})"
        else:
            what = f"{c.link} comes closer than {margin} to {c.obstacle}"
        return what, float(arm.clearance_bound) - delta, np.nan, len(Q)
    clearance = float(arm.clearance_bound) - delta
    if motion.kind == "free":
        return None, clearance, np.nan, len(Q)
    a, b = _segment(ctx, motion)
    tolerance = ctx.settings.line_tolerance - delta
    ee = ee_path_check(robot, checks.ee_levers, Q, a, b, tolerance)
    if not ee.within:
        what = "its segment" if motion.kind == "line" else "its target"
        return (
            f"the end effector leaves {what} by {ee.max_deviation * 1e3:.3g} mm, more than "
            f"line_tolerance − {delta * 1e3:.3g} mm",
            clearance,
            float(ee.max_deviation) + delta,
            len(Q),
        )
    return None, clearance, float(ee.deviation_bound) + delta, len(Q)


def time_motion(
    ctx: PlanContext,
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
    settings = ctx.settings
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
        reason, clearance, line_error, samples = check_timed(ctx, checks, motion, timed)
        check_spent.append(time.perf_counter() - t0)
        if reason is None:
            return timed, tuple(rejected), clearance, line_error, samples
        rejected.append(Rejected(timed.method, used, timed.duration_s, reason))
    return exact, tuple(rejected), motion.clearance_bound, motion.line_error, 0


def time_plan(ctx: PlanContext, motions: tuple[Motion, ...], limits: JointLimits) -> Trajectory:
    """Time every motion of a plan and string them into one cycle (module docstring).

    Args:
        ctx: The plan's context (``[plan] timing``, ``timing_deviation``, ``dwell``,
            ``rate_hz``; the checker and tolerance the smooth paths are checked against).
        motions: The plan's motions, in execution order.
        limits: The joint limits (:func:`~swarmplan.planner.world.joint_limits`).

    Returns:
        The trajectory.
    """
    settings = ctx.settings
    allowance = chord_allowance(ctx)
    checks = _Checks(ctx, allowance)
    spent: list[float] = []
    check_spent: list[float] = []
    visited: set[int] = set()
    out, clock = [], 0.0
    for k, motion in enumerate(motions):
        timed, rejected, clearance, line_error, samples = time_motion(
            ctx, checks, motion, limits, spent, check_spent
        )
        ctx.report("trajectory", {"event": "step", "done": k + 1, "total": len(motions)})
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
