"""Geometric paths for TOPP-RA: a spline and a blend through a joint-space polyline.

Two smooth paths through a joint-space polyline, both parametrised by joint-space length ``s``
[rad] (see :mod:`swarmplan.planner.timing.methods` for when each is used):

* :class:`Spline` (:func:`spline_geometry`): toppra's natural cubic spline through the
  waypoints by chord length. It passes through every waypoint; its distance from the polyline
  is sampled (:func:`spline_deviation`).
* :class:`BlendPath` (:func:`blend_geometry`): the polyline with every corner replaced by a
  tangent circular arc whose farthest point from the polyline is exactly ``max_deviation``.

TOPP-RA itself runs in :mod:`swarmplan.planner.timing.toppra_run`.
:func:`chord_samples` samples a path so densely that the straight chords between samples stay
within a given distance of the path in the workspace, which is what lets the planner re-check a
smooth path with its straight-line motion checker.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import toppra
from toppra.interpolator import AbstractGeometricPath

from swarmplan.geometry import point_segment_distance
from swarmplan.planner.timing.law import subdivide

DEVIATION_SAMPLES = 16
"""Samples per spline piece when measuring the spline's deviation from the polyline."""

DEVIATION_WINDOW = 2
"""A spline piece on segment j is compared with segments j-2 … j+2 of the polyline."""

MIN_BLEND_RATIO = 1e-4
"""Smallest blend radius relative to its tangent length, ``tan((π − θ)/2)``: a corner that turns
by more than π − 2e-4 rad (a reversal) makes the blend unavailable."""


class Spline(toppra.SplineInterpolator):
    """toppra's cubic spline with the evaluation interface of :class:`BlendPath`.

    The spline is C2, so its one-sided values are its values.
    """

    def within(self, s: np.ndarray, s_from: np.ndarray, order: int) -> np.ndarray:
        """``p``, ``p'`` or ``p''`` at ``s`` (``s_from`` is ignored)."""
        return self(s, order)

    def left(self, s: np.ndarray, order: int) -> np.ndarray:
        """``p``, ``p'`` or ``p''`` at ``s``, approached from below."""
        return self(s, order)

    def second_derivative_bounds(self, breaks: np.ndarray) -> np.ndarray:
        """Per interval between the knots ``breaks``, a bound on ``|p''_j|`` (n, nq).

        ``p''`` is linear on each cubic piece, so its largest magnitude is at an end.
        """
        d2 = np.abs(self(breaks, 2))
        return np.maximum(d2[:-1], d2[1:])


class BlendPath(AbstractGeometricPath):
    """Straight lines joined by circular arcs; parametrised by arc length [rad].

    Piece ``i`` starts at path position ``start[i]`` and point ``origin[i]`` with direction
    ``e[i]``. For ``x = s − start[i]`` a line is ``origin + x e`` and an arc of radius ``r``
    turning towards the unit normal ``y`` is ``origin + r sin(x/r) e + 2 r sin²(x/2r) y`` (this
    form stays accurate for the huge radii of nearly straight corners).
    """

    def __init__(
        self,
        start: np.ndarray,
        origin: np.ndarray,
        e: np.ndarray,
        y: np.ndarray,
        radius: np.ndarray,
        end: float,
    ) -> None:
        self.start, self.origin, self.e, self.y, self.radius = start, origin, e, y, radius
        self.end = end
        self.is_arc = np.isfinite(radius)

    @property
    def dof(self) -> int:
        """Number of joints."""
        return self.origin.shape[1]

    @property
    def path_interval(self) -> np.ndarray:
        """``[0, length]`` [rad]."""
        return np.array([0.0, self.end])

    def __call__(self, path_positions: float | np.ndarray, order: int = 0) -> np.ndarray:
        """``p``, ``p'`` or ``p''`` at ``path_positions`` (from above at the junctions)."""
        s = np.asarray(path_positions, dtype=float)
        out = self.within(np.atleast_1d(s), np.atleast_1d(s), order)
        return out[0] if s.ndim == 0 else out

    def left(self, s: np.ndarray, order: int) -> np.ndarray:
        """``p``, ``p'`` or ``p''`` at ``s``, approached from below.

        The curvature jumps where lines meet arcs; ``__call__`` gives the value from above.
        """
        return self._evaluate(s, self._piece(s, "left"), order)

    def within(self, s: np.ndarray, s_from: np.ndarray, order: int) -> np.ndarray:
        """``p``, ``p'`` or ``p''`` at ``s`` on the piece that contains ``s_from``."""
        return self._evaluate(s, self._piece(s_from, "right"), order)

    def second_derivative_bounds(self, breaks: np.ndarray) -> np.ndarray:
        """Per piece (``breaks`` are the piece starts and the end), a bound on ``|p''_j|``.

        0 on lines; on an arc ``p'' = (cos φ y − sin φ e) / r``, whose joint ``j`` is at most
        ``sqrt(y_j² + e_j²) / r``.
        """
        assert len(breaks) == len(self.start) + 1
        out = np.zeros((len(self.start), self.dof))
        arc = self.is_arc
        out[arc] = np.hypot(self.e[arc], self.y[arc]) / self.radius[arc][:, None]
        return out

    def _piece(self, s: np.ndarray, side: str) -> np.ndarray:
        i = np.searchsorted(self.start, s, side="right" if side == "right" else "left") - 1
        return np.clip(i, 0, len(self.start) - 1)

    def _evaluate(self, s: np.ndarray, i: np.ndarray, order: int) -> np.ndarray:
        x = s - self.start[i]
        e = self.e[i]
        if order == 0:
            out = self.origin[i] + x[:, None] * e
        elif order == 1:
            out = e.copy()
        elif order == 2:
            out = np.zeros_like(e)
        else:
            raise ValueError(f"order must be 0, 1 or 2, got {order}")
        arc = self.is_arc[i]
        if arc.any():
            ia = i[arc]
            r = self.radius[ia][:, None]
            phi = x[arc][:, None] / r
            ea, ya = self.e[ia], self.y[ia]
            if order == 0:
                bulge = 2 * np.sin(0.5 * phi) ** 2
                out[arc] = self.origin[ia] + r * (np.sin(phi) * ea + bulge * ya)
            elif order == 1:
                out[arc] = np.cos(phi) * ea + np.sin(phi) * ya
            else:
                out[arc] = (np.cos(phi) * ya - np.sin(phi) * ea) / r
        return out


@dataclass(frozen=True)
class Geometry:
    """A geometric path ``p(s)`` for TOPP-RA and what is known about it.

    Attributes:
        path: The path, parametrised by its length (spline: chord length) [rad].
        breaks: Path positions that must be gridpoints (spline knots, blend junctions).
        arc_turn: For each interval between breaks, its turning angle [rad] (0 on lines).
        deviation: Largest distance of the path from the polyline [rad].
        waypoint_error: Largest distance from an interior waypoint to the path [rad].
        in_hull: Every point of the path is a convex combination of consecutive corners of the
            polyline (true for the blend: its lines lie on the segments and each arc inside the
            triangle of its tangent points and its corner), so it stays inside any box — the
            joint position limits — that holds the corners.
    """

    path: Spline | BlendPath
    breaks: np.ndarray
    arc_turn: np.ndarray
    deviation: float
    waypoint_error: float
    in_hull: bool = False


def spline_geometry(W: np.ndarray, step: float | None) -> Geometry:
    """Natural cubic spline through W by chord length; segments longer than ``step`` split."""
    L = np.linalg.norm(np.diff(W, axis=0), axis=1)
    n = np.ones(len(L), int) if step is None else np.maximum(1, np.ceil(L / step)).astype(int)
    Q = subdivide(W, n)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(Q, axis=0), axis=1))])
    path = Spline(s, Q, bc_type="natural")
    s_waypoints = s[np.concatenate([[0], np.cumsum(n)])]
    waypoint_error = float(np.linalg.norm(path(s_waypoints) - W, axis=1).max())
    segment_of_piece = np.repeat(np.arange(len(L)), n)
    return Geometry(
        path,
        s,
        np.zeros(len(s) - 1),
        spline_deviation(path, s, segment_of_piece, W),
        waypoint_error,
    )


def spline_deviation(
    path: Spline, s_knots: np.ndarray, segment_of_piece: np.ndarray, W: np.ndarray
) -> float:
    """Largest distance [rad] of the spline from the polyline W.

    Each spline piece is sampled :data:`DEVIATION_SAMPLES` times and compared with the segments
    within :data:`DEVIATION_WINDOW` of the one it spans: an upper bound of the distance to the
    whole polyline at the samples, equal to it unless the polyline comes back within that
    distance of itself. (A sampled figure, used to choose a path; the planner's re-check of the
    executed path does not rely on it.)
    """
    frac = np.arange(DEVIATION_SAMPLES) / DEVIATION_SAMPLES
    s = np.append((s_knots[:-1, None] + frac * np.diff(s_knots)[:, None]).ravel(), s_knots[-1])
    seg = np.append(np.repeat(segment_of_piece, DEVIATION_SAMPLES), segment_of_piece[-1])
    P = path(s)
    best = np.full(len(s), np.inf)
    for offset in range(-DEVIATION_WINDOW, DEVIATION_WINDOW + 1):
        j = np.clip(seg + offset, 0, len(W) - 2)
        best = np.minimum(best, point_segment_distance(P, W[j], W[j + 1]))
    return float(best.max())


def blend_geometry(C: np.ndarray, max_deviation: float) -> Geometry | None:
    """Circular blends at the corners of C (a polyline without collinear waypoints).

    At a corner turning by θ the arc radius is ``r = max_deviation / (1 − cos(θ/2))``, so the
    arc's farthest point from the polyline is exactly ``max_deviation``; it is shrunk if a
    tangent point would lie beyond 0.45 of either segment (every segment keeps a line piece).

    Returns:
        The geometry, or None if a corner (nearly) reverses the direction
        (:data:`MIN_BLEND_RATIO`): the arm has to stop there.
    """
    D = np.diff(C, axis=0)
    L = np.linalg.norm(D, axis=1)
    E = D / L[:, None]
    cos_turn = np.einsum("ij,ij->i", E[:-1], E[1:])
    N = E[1:] - cos_turn[:, None] * E[:-1]
    sin_turn = np.linalg.norm(N, axis=1)
    turn = np.arctan2(sin_turn, cos_turn)  # turning angle at corners 1 … M-2
    bend = turn > 1e-12  # smaller turns are straight (the direction changes by < 1e-12)
    half = 0.5 * turn[bend]
    radius = np.full(len(turn), np.inf)
    tangent = np.zeros(len(turn))  # distance from the corner to the arc's tangent points
    radius[bend] = max_deviation / (2 * np.sin(0.5 * half) ** 2)  # 1 − cos = 2 sin²
    tangent[bend] = radius[bend] * np.tan(half)
    cap = 0.45 * np.minimum(L[:-1], L[1:])  # leave a line piece on every segment
    over = bend & (tangent > cap)
    tangent[over] = cap[over]
    radius[over] = cap[over] / np.tan(0.5 * turn[over])
    if (radius[bend] < MIN_BLEND_RATIO * tangent[bend]).any():
        return None
    ell = np.concatenate([[0.0], tangent, [0.0]])
    pieces = []  # (start s, origin, direction, normal, radius, turn) of lines and arcs
    s = 0.0
    for j in range(len(L)):
        pieces.append((s, C[j] + ell[j] * E[j], E[j], np.zeros_like(E[j]), np.inf, 0.0))
        s += L[j] - ell[j] - ell[j + 1]
        if j + 1 < len(L) and bend[j]:
            arc_start = C[j + 1] - ell[j + 1] * E[j]
            pieces.append((s, arc_start, E[j], N[j] / sin_turn[j], radius[j], turn[j]))
            s += radius[j] * turn[j]
    start, origin, e, y, r, turns = (np.array(column) for column in zip(*pieces, strict=True))
    path = BlendPath(start, origin, e, y, r, s)
    breaks = np.append(start, s)
    rb, hb = radius[bend], 0.5 * turn[bend]
    deviation = float(np.max(rb * (1.0 - np.cos(hb)), initial=0.0))
    waypoint_error = float(np.max(rb * (1.0 / np.cos(hb) - 1.0), initial=0.0))
    return Geometry(path, breaks, turns, deviation, waypoint_error, in_hull=True)


def chord_samples(
    geometry: Geometry, weights: np.ndarray, allowance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Samples of the path whose straight chords stay within ``allowance`` of it.

    Linear interpolation of a C2 function over an interval of length ``h`` is off by at most
    ``h² max|f''| / 8``. Each interval between breaks gets equal sub-intervals so that
    ``Σ_j weights_j · h² M_j / 8 ≤ allowance``, with ``M_j`` the bound on ``|p''_j|`` over
    the interval (``second_derivative_bounds``); lines need no interior samples.

    Args:
        geometry: The path.
        weights: Per joint, how far a point of interest moves per unit of joint motion (lever
            arms) [m/rad], shape (nq,).
        allowance: Largest distance, in those weights' units [m], between a point at ``p(s)``
            and the same point at the matching chord configuration.

    Returns:
        ``(Q, err)``: the samples (K, nq), including both ends, and per chord a bound on each
        joint's distance from the path (K − 1, nq) [rad]; ``err @ weights ≤ allowance``.
    """
    if not allowance > 0:
        raise ValueError(f"allowance must be positive, got {allowance}")
    b = geometry.breaks
    h = np.diff(b)
    M = geometry.path.second_derivative_bounds(b)
    K = M @ np.asarray(weights, dtype=float)
    n = np.maximum(1, np.ceil(h * np.sqrt(K / (8.0 * allowance)))).astype(int)
    s = subdivide(b, n)
    Q = geometry.path.within(s, s, 0)
    err = np.repeat((h / n)[:, None] ** 2 / 8.0 * M, n, axis=0)
    return Q, err
