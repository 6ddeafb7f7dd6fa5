"""Timing laws along joint-space paths, polyline helpers and closed-form trapezoids.

The time-parametrisation stage (:mod:`swarmplan.planner.timing.methods`) represents every timed
motion
the same way: a geometric path ``p(s)`` parametrised by its joint-space length ``s`` [rad] and
a timing law ``s(t)`` with constant path acceleration ``s̈`` on each time interval
(:class:`PathTiming`). This is exactly toppra's ``ParametrizeConstAccel`` semantics, so the
executed path is the geometric path and nothing else (toppra's default ``ParametrizeSpline``
fits a new spline through the timed gridpoints instead; it exceeded ``amax`` by 17 % on a dense
path where this gave 0.14 %).

On a straight joint-space line the time-optimal rest-to-rest law under per-joint limits is a
synchronised trapezoid (:func:`line_trapezoids`); :func:`stop_at_waypoints` chains them along a
polyline, coming to rest at every waypoint.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from swarmplan.geometry import point_segment_distance

DUPLICATE_TOL = 1e-9
"""Consecutive waypoints closer than this [rad] are duplicates."""

COLLINEAR_TOL = 1e-9
"""Interior waypoints within this distance [rad] of a straight run are merged into it."""

PathFn = Callable[[np.ndarray, np.ndarray, int], np.ndarray]
"""``path(s, k, order)``: ``p``, ``p'`` or ``p''`` at path positions ``s`` [rad] that lie in
timing intervals ``k`` (a polyline needs ``k`` to pick the segment at a corner)."""


class PathTiming:
    """A path ``p(s)`` and a timing law ``s(t)`` with constant ``s̈`` on each time interval.

    Interval ``k`` spans ``t[k] ≤ t < t[k+1]`` and ``s[k] ≤ s < s[k+1]``; its path speed goes
    from ``sd[k]`` to ``sd[k+1]`` at constant acceleration. With one breakpoint (``t = [0]``) it
    is a motion of duration 0.

    Args:
        path: The path (``None`` for a motion of duration 0).
        t: Breakpoint times (K,) [s], from 0, non-decreasing.
        s: Path positions at the breakpoints (K,) [rad].
        sd: Path speeds at the breakpoints (K,) [rad/s].
        q_start: First waypoint, returned exactly for ``t ≤ 0``.
        q_end: Last waypoint, returned exactly for ``t ≥ duration``.
    """

    def __init__(
        self,
        path: PathFn | None,
        t: np.ndarray,
        s: np.ndarray,
        sd: np.ndarray,
        q_start: np.ndarray,
        q_end: np.ndarray,
    ) -> None:
        self.path = path
        self.t = t
        self.s = s
        self.sd = sd
        dt = np.diff(t)
        self.u = np.divide(np.diff(sd), dt, out=np.zeros_like(dt), where=dt > 0)
        self.q_start = q_start
        self.q_end = q_end

    @property
    def duration(self) -> float:
        """Duration [s]."""
        return float(self.t[-1])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, q̇, q̈)`` at times ``t`` [s], each (len(t), nq); at rest outside [0, duration]."""
        t = np.asarray(t, dtype=float).ravel()
        nq = self.q_start.size
        q = np.empty((t.size, nq))
        qd = np.zeros((t.size, nq))
        qdd = np.zeros((t.size, nq))
        after = t >= self.duration
        before = (t <= 0.0) & ~after
        inside = ~(before | after)
        q[before] = self.q_start
        q[after] = self.q_end
        if inside.any():
            assert self.path is not None
            ti = t[inside]
            k = np.clip(np.searchsorted(self.t, ti, side="right") - 1, 0, self.u.size - 1)
            tau = ti - self.t[k]
            u = self.u[k]
            sd = np.maximum(self.sd[k] + u * tau, 0.0)
            s = np.clip(self.s[k] + self.sd[k] * tau + 0.5 * u * tau**2, self.s[k], self.s[k + 1])
            d1 = self.path(s, k, 1)
            q[inside] = self.path(s, k, 0)
            qd[inside] = d1 * sd[:, None]
            qdd[inside] = self.path(s, k, 2) * (sd**2)[:, None] + d1 * u[:, None]
        return q, qd, qdd


def rest_timing(q_start: np.ndarray, q_end: np.ndarray) -> PathTiming:
    """Duration 0 at ``q_start`` (``q_end``, within :data:`DUPLICATE_TOL`, from t = 0 on)."""
    z = np.zeros(1)
    return PathTiming(None, z, z, z, q_start, q_end)


# --------------------------------------------------------------------------------------------
# Polylines


def remove_duplicates(W: np.ndarray) -> np.ndarray:
    """Drop consecutive duplicates; the first and the last waypoint stay exactly."""
    idx = np.flatnonzero(
        np.concatenate([[True], np.linalg.norm(np.diff(W, axis=0), axis=1) > DUPLICATE_TOL])
    )
    if len(idx) > 1:
        idx[-1] = len(W) - 1
    return W[idx]


def subdivide(P: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Points P (K, …) with the interval from P[k] to P[k+1] split into n[k] equal parts."""
    k = np.repeat(np.arange(len(n)), n)
    frac = (np.arange(len(k)) - np.repeat(np.cumsum(n) - n, n) + 1) / n[k]
    frac = frac.reshape((-1,) + (1,) * (P.ndim - 1))
    inner = P[k] + frac * (P[k + 1] - P[k])
    out = np.concatenate([P[:1], inner])
    out[-1] = P[-1]
    return out


def merge_collinear(W: np.ndarray) -> np.ndarray:
    """The corners of the polyline: interior waypoints on a straight run are dropped.

    A waypoint is dropped only when every dropped waypoint since the last corner lies within
    :data:`COLLINEAR_TOL` of the straight line that replaces them, so the merged polyline is the
    same set of points (to that tolerance) as the one the planner checked.
    """
    local = point_segment_distance(W[1:-1], W[:-2], W[2:])
    keep = [0]
    for i in range(1, len(W) - 1):
        a = keep[-1]
        if (
            local[i - 1] > COLLINEAR_TOL
            or point_segment_distance(W[a + 1 : i + 1], W[a], W[i + 1]).max() > COLLINEAR_TOL
        ):
            keep.append(i)
    keep.append(len(W) - 1)
    return W[keep]


# --------------------------------------------------------------------------------------------
# Closed-form trapezoids on straight lines


def line_trapezoids(
    L: np.ndarray, E: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time-optimal rest-to-rest profiles along straight joint lines.

    Along a line's unit direction ``e`` the joints move in proportion (synchronised), so the
    path speed and acceleration are bounded by ``v = min_j vmax_j/|e_j|`` and
    ``a = min_j amax_j/|e_j|``: a trapezoid, or a triangle when the line is shorter than
    ``v²/a`` (its cruise phase then has zero length).

    Args:
        L: Lengths of the lines (n,) [rad], positive.
        E: Their unit directions (n, nq).
        velocity: Joint speed limits (nq,) [rad/s].
        acceleration: Joint acceleration limits (nq,) [rad/s²].

    Returns:
        ``(t, s, sd)``, each (n, 4): time, distance and path speed at the start, the end of
        the acceleration, the end of the cruise and the end of each line [s, rad, rad/s].
    """
    with np.errstate(divide="ignore"):
        v = np.min(velocity / np.abs(E), axis=1)
        a = np.min(acceleration / np.abs(E), axis=1)
    peak = np.minimum(v, np.sqrt(a * L))
    t_acc = peak / a
    s_acc = 0.5 * peak * t_acc
    t_cruise = np.maximum(L - 2 * s_acc, 0.0) / peak
    zero = np.zeros_like(L)
    t = np.stack([zero, t_acc, t_acc + t_cruise, 2 * t_acc + t_cruise], axis=1)
    s = np.stack([zero, s_acc, L - s_acc, L], axis=1)
    sd = np.stack([zero, peak, peak, zero], axis=1)
    return t, s, sd


def stop_at_waypoints(W: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> PathTiming:
    """A trapezoid on every segment of W (≥ 2 distinct points), at rest at every waypoint.

    Args:
        W: Polyline (M, nq) [rad] without consecutive duplicates.
        velocity: Joint speed limits (nq,) [rad/s].
        acceleration: Joint acceleration limits (nq,) [rad/s²].
    """
    D = np.diff(W, axis=0)
    L = np.linalg.norm(D, axis=1)
    E = D / L[:, None]
    S = np.concatenate([[0.0], np.cumsum(L)])
    t, s, sd = line_trapezoids(L, E, velocity, acceleration)
    t0 = np.concatenate([[0.0], np.cumsum(t[:, -1])])
    t = np.concatenate([[0.0], (t0[:-1, None] + t[:, 1:]).ravel()])
    s = np.concatenate([[0.0], (S[:-1, None] + s[:, 1:]).ravel()])
    sd = np.concatenate([[0.0], sd[:, 1:].ravel()])
    segment = np.repeat(np.arange(len(L)), 3)

    def path(s: np.ndarray, k: np.ndarray, order: int) -> np.ndarray:
        j = segment[k]
        if order == 0:
            return W[j] + (s - S[j])[:, None] * E[j]
        return E[j] if order == 1 else np.zeros_like(E[j])

    return PathTiming(path, t, s, sd, W[0], W[-1])
