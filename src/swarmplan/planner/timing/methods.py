"""Time-parametrise joint-space polylines under per-joint velocity and acceleration limits.

A motion of a plan is a joint-space polyline ``W`` (M, nq) [rad]: the planner checked the straight
joint-space lines between consecutive waypoints, and the arm is at rest at both ends. This module
turns a polyline into a trajectory ``q(t)`` with ``|q̇_j| ≤ vmax_j`` and ``|q̈_j| ≤ amax_j`` and
reports how far the timed path leaves the polyline (``TimedMotion.max_deviation_rad``), so that
the planner re-checks the executed path whenever it is not the polyline itself
(:mod:`swarmplan.planner.timing.trajectory`, with :meth:`TimedMotion.path_samples`).

Methods (``TimedMotion.method``)
--------------------------------
``"toppra-spline"``
    TOPP-RA along a natural cubic spline through the waypoints (consecutive duplicates removed)
    by chord length ``s`` [rad] (:func:`~swarmplan.planner.timing.toppra_paths.spline_geometry`). It
    passes through every waypoint. Chord length keeps ``|p'(s)| ≈ 1``, which keeps TOPP-RA's
    numbers scaled (it solved paths down to 1e-8 rad; a [0, 1] parameter failed at 1e-4 rad).
    ``"natural"``, not ``"clamped"``: a clamped spline has ``p'(s) = 0`` at the ends, and
    TOPP-RA then exceeded ``amax`` by 2× between gridpoints or, on a finer grid, crawled through
    the last interval (1.7 s → 32 s). Suits dense *line* motions (≤ 1.7e-3 rad from the polyline
    on the paper scene); on sparse *free* motions it cuts corners by 0.2–0.4 rad.
    ``densify_step`` splits long segments first; that pins the spline to the lines (deviation
    ≈ 0.085 × step) but makes it ring at every corner: it was then no faster than stopping
    there (median 0.99× at step 0.2 rad, 1.06–1.08× at 0.05 and 0.01 rad), so ``"auto"`` never
    densifies.

``"toppra-blend"``
    TOPP-RA along the polyline with every corner replaced by a tangent circular arc (the path
    model of Kunz & Stilman's time-optimal path following) whose distance from the polyline is
    exactly ``max_deviation``, shrunk at short segments
    (:func:`~swarmplan.planner.timing.toppra_paths.blend_geometry`). The deviation is exact, not
    sampled. Against stopping at every corner of sparse free motions: 1 % faster at 0.001 rad,
    4 % at 0.01 rad, 22 % at 0.1 rad. A corner that reverses the direction cannot be blended.

``"polyline-rest"``
    Follows the polyline exactly and comes to rest at every corner (collinear waypoints merged),
    each straight run with the synchronised time-optimal trapezoid — what TOPP-RA computes on a
    straight line (tested: within 1 %), in closed form. The fallback: it is the checked path.

``"trapezoid-waypoints"`` / ``"trapezoid-direct"``
    Baselines: a synchronised trapezoid on every waypoint-to-waypoint line, stopping at every
    waypoint; one on the straight joint line from start to goal.

``"rest"``
    One waypoint, or all waypoints identical (within 1e-9 rad): duration 0.

``method="auto"`` (default): the first of :func:`smooth_candidates` — the smooth paths the
planner tries, in the order it tries them — that is faster than ``"polyline-rest"``, else
``"polyline-rest"``: TOPP-RA on the spline (if its deviation is within ``max_deviation``) and on
the blend, the faster first, then blends with a tenth and a hundredth of the budget. So it is
within the budget, never slower than following the polyline exactly, a TOPP-RA failure only
removes a candidate, and it is what the trajectory stage
(:mod:`swarmplan.planner.timing.trajectory`) chooses when every smooth path passes its arm check.
Both paths are needed: on smooth synthetic line motions the spline was 2 % faster than the blend;
on the paper scene's line motions — which turn sharply where the tracking starts and settles at a
target — the blend was 2–10 % faster and ≥ 25× closer to the polyline.

TOPP-RA set-up (toppra 0.6.10; :mod:`swarmplan.planner.timing.toppra_run`)
-----------------------------------------------------------------
``TOPPRA([JointVelocityConstraint(v), OneSidedJointAcceleration(a)], path, gridpoints=...,
solver_wrapper="seidel")`` (the only solver installed) and ``compute_parameterization(0, 0)``
(rest at both ends), with the limits scaled by ``safety`` (default 0.995: 0.2 % of duration).

* Gridpoints are explicit: every spline knot or blend junction, subdivided so that no interval
  exceeds ``path_length / min_gridpoints`` (default 200: 0.4 % (dense) and 0.04 % (sparse)
  slower than 3000, at 1/10 and 1/20 of the compute), arcs in steps of at most 0.1 rad.
* TOPP-RA enforces the limits at gridpoints only; the result is checked at 15 points inside
  every grid interval against the unscaled limits and failing intervals are refined
  (2.2 TOPP-RA runs per ``"auto"`` call over both candidates, measured on 20 motions; the
  spline is timed before its deviation is compared with the budget, as the planner does).
* The result is evaluated as ``q(t) = p(s(t))`` with constant ``s̈`` per grid interval
  (:class:`~swarmplan.planner.timing.law.PathTiming`), so the timed path is the geometric path.

Caveats: the deviation is a Euclidean joint-space distance (rad; prismatic joints in m), not a
Cartesian one — a smooth path must be re-checked with the arm. Every profile is bang-bang (no
jerk limit): ``q̈`` steps at the start, the end and the switch points. IK jitter in the
waypoints makes interpolating paths slow (1e-4 rad of noise: 44–61 % slower).

The figures quoted here come from ``scripts/bench_timing.py`` and ``scripts/experiments_timing.py``
(seeded synthetic 5-joint motions, vmax 180/225 deg/s, amax 360/450 deg/s²; the paper scene's
line motions with ``--plan``).

Sampling conventions: ``sample`` returns exactly the first waypoint for ``t ≤ 0`` and the last
for ``t ≥ duration``, with ``q̇ = q̈ = 0`` (the value *at* 0 and at the duration is the at-rest
one; ``q̈`` steps right after).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from swarmplan.errors import ToppraError
from swarmplan.planner.timing.law import (
    PathTiming,
    merge_collinear,
    remove_duplicates,
    rest_timing,
    stop_at_waypoints,
)
from swarmplan.planner.timing.timed_motion import JointLimits, TimedMotion, sample_uniform
from swarmplan.planner.timing.toppra_paths import (
    Geometry,
    blend_geometry,
    spline_geometry,
)
from swarmplan.planner.timing.toppra_run import toppra_timing

METHODS = ("auto", "toppra-spline", "toppra-blend", "polyline-rest", "trapezoid-waypoints")
"""Values of ``time_parametrize(method=...)``."""

SMALLER_BLENDS = (0.1, 0.01)
"""Deviation budgets (fractions of the budget) of the blends tried after the first ones."""

__all__ = [
    "METHODS",
    "JointLimits",
    "TimedMotion",
    "ToppraError",
    "sample_uniform",
    "smooth_candidates",
    "time_parametrize",
    "trapezoid_direct",
    "trapezoid_waypoints",
]


def _check_waypoints(waypoints: np.ndarray, limits: JointLimits) -> np.ndarray:
    W = np.array(waypoints, dtype=float)
    if W.ndim == 1:
        W = W[None, :]
    if W.ndim != 2 or W.shape[0] == 0 or W.shape[1] != limits.nq:
        raise ValueError(
            f"waypoints must have shape (M, {limits.nq}) with M ≥ 1, got {np.shape(waypoints)}"
        )
    if not np.isfinite(W).all():
        raise ValueError("waypoints must be finite (found NaN or inf)")
    return W


def _motion(
    timing: PathTiming,
    method: str,
    t_start: float,
    corners: np.ndarray,
    geometry: Geometry | None = None,
    n_gridpoints: int = 0,
) -> TimedMotion:
    deviation = 0.0 if geometry is None else geometry.deviation
    waypoint_error = 0.0 if geometry is None else geometry.waypoint_error
    return TimedMotion(
        timing.duration,
        method,
        deviation,
        waypoint_error,
        time.perf_counter() - t_start,
        n_gridpoints,
        timing,
        corners,
        geometry,
    )


def _rest(W: np.ndarray, t_start: float) -> TimedMotion:
    return _motion(rest_timing(W[0], W[-1]), "rest", t_start, W[[0, -1]])


def _exact(W: np.ndarray, limits: JointLimits, method: str, t_start: float) -> TimedMotion:
    timing = stop_at_waypoints(W, limits.velocity, limits.acceleration)
    return _motion(timing, method, t_start, W)


def trapezoid_waypoints(waypoints: np.ndarray, limits: JointLimits) -> TimedMotion:
    """Baseline: a synchronised trapezoid on each waypoint-to-waypoint line, stopping at each.

    ``time_parametrize(waypoints, limits, method="trapezoid-waypoints")``.

    Args:
        waypoints: Polyline (M, nq) [rad].
        limits: Joint limits.

    Returns:
        A motion with method ``"trapezoid-waypoints"`` (``"rest"`` if it does not move) that
        follows the polyline exactly.
    """
    return time_parametrize(waypoints, limits, method="trapezoid-waypoints")


def trapezoid_direct(q_start: np.ndarray, q_goal: np.ndarray, limits: JointLimits) -> TimedMotion:
    """Baseline: one synchronised trapezoid on the straight joint line from start to goal.

    Args:
        q_start: Start configuration (nq,) [rad].
        q_goal: Goal configuration (nq,) [rad].
        limits: Joint limits.

    Returns:
        A motion with method ``"trapezoid-direct"`` (``"rest"`` if start = goal); its polyline
        is that one line, so its deviation is 0.
    """
    line = trapezoid_waypoints(np.stack([q_start, q_goal]), limits)
    return line if line.method == "rest" else replace(line, method="trapezoid-direct")


def _smooth(
    geometry: Geometry,
    W: np.ndarray,
    limits: JointLimits,
    method: str,
    safety: float,
    min_gridpoints: int,
    t_start: float,
) -> TimedMotion:
    timing, n = toppra_timing(
        geometry, W, limits.velocity, limits.acceleration, safety, min_gridpoints
    )
    return _motion(timing, method, t_start, W, geometry, n)


def time_parametrize(
    waypoints: np.ndarray,
    limits: JointLimits,
    *,
    method: str = "auto",
    max_deviation: float = 1e-2,
    densify_step: float | None = None,
    safety: float = 0.995,
    min_gridpoints: int = 200,
) -> TimedMotion:
    """Time a rest-to-rest motion along a joint-space polyline.

    Args:
        waypoints: Polyline (M, nq) [rad]; the robot was checked on the straight lines between
            consecutive waypoints.
        limits: Joint limits.
        method: One of :data:`METHODS` (see the module docstring).
        max_deviation: Budget [rad] for the distance of the timed path from the polyline
            (``"auto"``), and the deviation of each blend arc (``"toppra-blend"``).
        densify_step: ``"toppra-spline"`` only: split segments longer than this [rad] before
            splining (None: spline through the waypoints as given).
        safety: Factor in (0, 1) on the limits given to TOPP-RA (headroom for the limits
            between gridpoints, which are checked against the unscaled limits).
        min_gridpoints: TOPP-RA grid intervals are at most path length / min_gridpoints.

    Returns:
        The timed motion.

    Raises:
        ValueError: Bad waypoints, method or parameters.
        ToppraError: ``method`` is ``"toppra-spline"`` or ``"toppra-blend"`` and TOPP-RA
            found no parametrisation within the limits, or the blend is unavailable (a corner
            reverses the direction).
    """
    t_start = time.perf_counter()
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; use one of {METHODS}")
    if not 0 < safety < 1:
        raise ValueError(f"safety must be in (0, 1) (headroom between gridpoints), got {safety}")
    if not max_deviation > 0:
        raise ValueError(f"max_deviation must be positive, got {max_deviation}")
    if densify_step is not None and not densify_step > 0:
        raise ValueError(f"densify_step must be positive or None, got {densify_step}")
    given = _check_waypoints(waypoints, limits)
    W = remove_duplicates(given)
    if len(W) < 2:
        return _rest(given, t_start)
    if method == "trapezoid-waypoints":
        return _exact(W, limits, method, t_start)
    if method == "toppra-spline":
        geometry = spline_geometry(W, densify_step)
        return _smooth(geometry, W, limits, method, safety, min_gridpoints, t_start)
    C = merge_collinear(W)
    if method == "toppra-blend":
        blend = blend_geometry(C, max_deviation)
        if blend is None:
            raise ToppraError("no blend: a corner of the polyline reverses the direction")
        return _smooth(blend, W, limits, method, safety, min_gridpoints, t_start)
    exact = _exact(C, limits, "polyline-rest", t_start)
    if method == "polyline-rest":
        return exact
    options = {"safety": safety, "min_gridpoints": min_gridpoints}
    candidates = smooth_candidates(W, limits, exact, "auto", max_deviation, **options)
    best = next((timed for timed, _ in candidates), exact)
    return replace(best, compute_time_s=time.perf_counter() - t_start)


def smooth_candidates(
    waypoints: np.ndarray,
    limits: JointLimits,
    exact: TimedMotion,
    method: str,
    budget: float,
    spent: list[float] | None = None,
    **options: float,
) -> Iterator[tuple[TimedMotion, float]]:
    """The smooth timed paths worth trying for a motion, in the order to try them, lazily.

    The one choice of smooth paths: ``method="auto"`` takes the first, the trajectory stage the
    first that passes its arm check. ``auto``: the TOPP-RA spline (if its deviation is within
    ``budget``) and blend, the faster first, then blends with the budgets of
    :data:`SMALLER_BLENDS` (each only when the previous blend was farther from the polyline;
    a TOPP-RA failure ends them); ``toppra-spline``: the spline alone; ``toppra-blend``: the
    blends. Only paths faster than ``exact`` are yielded.

    Args:
        waypoints: Polyline (M, nq) [rad], the one ``exact`` times.
        limits: Joint limits.
        exact: Its ``"polyline-rest"`` timing.
        method: ``auto``, ``toppra-spline`` or ``toppra-blend``.
        budget: Deviation budget [rad].
        spent: If given, the wall time of every TOPP-RA timing is appended to it [s].
        **options: ``safety`` and ``min_gridpoints`` of :func:`time_parametrize`.

    Yields:
        ``(timed, budget_rad)``: the path and the deviation budget it was made with [rad].
    """

    def timed(name: str, deviation: float) -> TimedMotion | None:
        t0 = time.perf_counter()
        try:
            return time_parametrize(
                waypoints, limits, method=name, max_deviation=deviation, **options
            )
        except ToppraError:
            return None
        finally:
            if spent is not None:
                spent.append(time.perf_counter() - t0)

    def faster(found: list[tuple[TimedMotion, float]]) -> Iterator[tuple[TimedMotion, float]]:
        for motion, used in found:
            if not motion.exact and motion.duration_s < exact.duration_s:
                yield motion, used

    first = []
    if method in ("auto", "toppra-spline"):
        spline = timed("toppra-spline", budget)
        if spline is not None and (method != "auto" or spline.max_deviation_rad <= budget):
            first.append((spline, budget))
    blend = None
    if method in ("auto", "toppra-blend"):
        blend = timed("toppra-blend", budget)
        if blend is not None:
            first.append((blend, budget))
    yield from faster(sorted(first, key=lambda c: c[0].duration_s))
    if blend is None:
        return
    deviation = blend.max_deviation_rad
    for fraction in SMALLER_BLENDS:
        smaller = budget * fraction
        if deviation <= smaller:  # the arcs were already that close: the same path again
            continue
        blend = timed("toppra-blend", smaller)
        if blend is None:
            return
        deviation = blend.max_deviation_rad
        yield from faster([(blend, smaller)])
