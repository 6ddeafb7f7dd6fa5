"""Broad phase for segment–obstacle distances: vectorised lower bounds that skip far pairs.

The distance matrix checks every target pair's segment against every obstacle; with 1000
targets that is ~500 000 segments per obstacle, and coal's exact query (plus building its
placement) costs microseconds each from Python. Most segments pass nowhere near a given
obstacle, so each (segment, obstacle) pair first gets a cheap lower bound of its distance,
computed in numpy over all segments at once, and only the pairs whose bound is within the
margin go on to coal (:func:`swarmplan.collision.segments.segment_obstacle_distances`).

Bounds (each obstacle is enclosed in two volumes, both valid, the larger bound is kept):

* **Oriented box gap.** The obstacle's local AABB (coal's, in the obstacle's frame; exact for
  boxes). Projecting onto one of its axes is 1-Lipschitz, so the gap between the segment's and
  the box's intervals along any axis is a lower bound. Decides floors, walls and heights:
  a segment above a pillar's top, or above the floor, is skipped.
* **Bounding capsule.** A segment ``a b`` and a radius ``r`` whose capsule contains the
  obstacle: a cylinder's own axis and radius, a sphere's centre and radius, otherwise the
  local AABB's longest axis with the half-diagonal of the other two. Any obstacle point lies
  within ``r`` of ``a b``, so ``dist(segment, obstacle) ≥ dist(segment, a b) − r`` (triangle
  inequality). Sharp beside a vertical cylinder, which is what the paper's scenes have.

The segment–segment distance is computed so that it can only be *under*-estimated: the
closest points of the two lines are used only when both line parameters lie inside the
segments (with a slack of 1e-4 in the parameters) or the lines are nearly parallel (then the
line distance itself, which never exceeds the segment distance); otherwise the minimum of the
four endpoint-to-segment distances, which is exact when the minimum is on a boundary.
:data:`BOUND_SLACK` is subtracted from every bound so rounding never skips a pair.

Decision: coal's own broad-phase managers were not used; they work on collision objects, one
per segment, which would mean 500 000 Python objects and callbacks, while these bounds are a
few numpy passes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np

from swarmplan.collision.obstacles import CoalObstacle
from swarmplan.geometry import point_segment_distance

BOUND_SLACK = 1e-9
"""Subtracted from every lower bound [m], so floating-point rounding never skips a pair."""

CHUNK = 65536
"""Segments bounded at once (limits the numpy temporaries to a few tens of MB)."""

_PARALLEL = 1e-8
"""``sin²`` of the angle below which two segments count as parallel (line distance used)."""

_PARAM_SLACK = 1e-4
"""Slack on the line parameters when deciding that the closest points are interior."""


@dataclass(frozen=True)
class ObstacleBounds:
    """The bounding volumes of one obstacle, in world coordinates [m].

    Attributes:
        rotation: Columns are the local box axes, shape (3, 3).
        centre: Centre of the local box, shape (3,) [m].
        half: Half extents of the local box along its axes, shape (3,) [m].
        axis_start: One end of the bounding capsule's axis, shape (3,) [m].
        axis_end: The other end (equal to ``axis_start`` for a sphere), shape (3,) [m].
        radius: The bounding capsule's radius [m].
    """

    rotation: np.ndarray
    centre: np.ndarray
    half: np.ndarray
    axis_start: np.ndarray
    axis_end: np.ndarray
    radius: float


def obstacle_bounds(obstacle: CoalObstacle) -> ObstacleBounds:
    """Bounding box (in the obstacle's frame) and bounding capsule of a coal obstacle [m]."""
    geometry = obstacle.geometry.clone()
    geometry.computeLocalAABB()
    lo = np.asarray(geometry.aabb_local.min_, dtype=float).copy()
    hi = np.asarray(geometry.aabb_local.max_, dtype=float).copy()
    R = np.asarray(obstacle.transform[:3, :3], dtype=float)
    t = np.asarray(obstacle.transform[:3, 3], dtype=float)
    local_centre = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    g = obstacle.geometry
    if isinstance(g, coal.Cylinder):
        h = float(g.halfLength)
        a, b, radius = np.array([0.0, 0.0, -h]), np.array([0.0, 0.0, h]), float(g.radius)
    elif isinstance(g, coal.Sphere):
        a = b = np.zeros(3)
        radius = float(g.radius)
    else:
        k = int(np.argmax(half))
        others = [i for i in range(3) if i != k]
        a, b = local_centre.copy(), local_centre.copy()
        a[k] -= half[k]
        b[k] += half[k]
        radius = float(np.hypot(half[others[0]], half[others[1]]))
    return ObstacleBounds(
        rotation=R.copy(),
        centre=R @ local_centre + t,
        half=half,
        axis_start=R @ a + t,
        axis_end=R @ b + t,
        radius=radius,
    )


def segment_segment_lower(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A lower bound (never above the true value) of the distance between segments [m].

    Args:
        p: Starts of the first segments, shape (m, 3) [m].
        q: Their ends, shape (m, 3) [m].
        a: Start of the second segment, shape (3,) [m].
        b: Its end, shape (3,) [m] (``a == b``: a point).

    Returns:
        Shape (m,) [m]: exact up to rounding, except for nearly parallel segments whose
        projections overlap, where it is the larger of the lines' distance and the
        projections' gap.
    """
    d1 = q - p
    d2 = np.broadcast_to(b - a, d1.shape)
    ends = np.minimum.reduce(
        [
            point_segment_distance(p, a, direction=d2),
            point_segment_distance(q, a, direction=d2),
            point_segment_distance(np.broadcast_to(a, d1.shape), p, direction=d1),
            point_segment_distance(np.broadcast_to(b, d1.shape), p, direction=d1),
        ]
    )
    aa = np.einsum("ij,ij->i", d1, d1)
    ee = float(np.dot(b - a, b - a))
    if ee == 0.0:
        return ends
    n = np.cross(d1, d2)
    nn = np.einsum("ij,ij->i", n, n)
    r = p - a
    bb = np.einsum("ij,ij->i", d1, d2)
    c = np.einsum("ij,ij->i", d1, r)
    f = np.einsum("ij,ij->i", d2, r)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (bb * f - c * ee) / nn  # nn = aa·ee − bb² (Lagrange)
        t = (aa * f - bb * c) / nn
        line = np.abs(np.einsum("ij,ij->i", r, n)) / np.sqrt(nn)
    parallel = nn <= _PARALLEL * aa * ee
    lo, hi = -_PARAM_SLACK, 1.0 + _PARAM_SLACK
    interior = (s >= lo) & (s <= hi) & (t >= lo) & (t <= hi)
    use_line = (aa > 0) & (parallel | interior)
    lower = np.where(use_line, np.minimum(np.where(np.isfinite(line), line, 0.0), ends), ends)
    # The gap between the projections onto the second segment's direction is a lower bound
    # too (projection is 1-Lipschitz); it makes collinear and parallel offset segments sharp.
    u = (b - a) / np.sqrt(ee)
    sp, sq, sa, sb = p @ u, q @ u, float(a @ u), float(b @ u)
    gap = np.maximum(np.minimum(sp, sq) - max(sa, sb), min(sa, sb) - np.maximum(sp, sq))
    return np.maximum(lower, gap)


def segment_lower_bounds(
    p: np.ndarray, q: np.ndarray, bounds: ObstacleBounds, within: float | None = None
) -> np.ndarray:
    """Lower bounds of the signed distance of segments ``p → q`` to one obstacle [m].

    Args:
        p: Segment starts, shape (m, 3) [m].
        q: Segment ends, shape (m, 3) [m].
        bounds: The obstacle's bounding volumes.
        within: If given, the capsule bound is computed only for segments whose box bound is
            at most this [m]; the others keep the (valid, looser) box bound.

    Returns:
        Shape (m,) [m], each at most the exact signed distance (minus :data:`BOUND_SLACK`).
    """
    out = np.empty(len(p))
    for start in range(0, len(p), CHUNK):
        sl = slice(start, start + CHUNK)
        lp = (p[sl] - bounds.centre) @ bounds.rotation
        lq = (q[sl] - bounds.centre) @ bounds.rotation
        gap = np.maximum(np.minimum(lp, lq) - bounds.half, -bounds.half - np.maximum(lp, lq))
        box = gap.max(axis=1) - BOUND_SLACK
        near = np.arange(len(box)) if within is None else np.nonzero(box <= within)[0]
        rows = near + start
        capsule = segment_segment_lower(p[rows], q[rows], bounds.axis_start, bounds.axis_end)
        box[near] = np.maximum(box[near], capsule - bounds.radius - BOUND_SLACK)
        out[sl] = box
    return out


def pair_lower_bounds(
    targets: np.ndarray,
    pairs: tuple[np.ndarray, np.ndarray],
    obstacles: Sequence[CoalObstacle],
    within: float | None = None,
) -> np.ndarray:
    """Lower bounds of every pair segment's signed distance to every obstacle [m].

    Args:
        targets: Points, shape (n, 3) [m].
        pairs: Index arrays ``(i, j)`` of the segments, each shape (m,).
        obstacles: The coal obstacles.
        within: See :func:`segment_lower_bounds` (the distance matrix passes its margin).

    Returns:
        Shape (m, n_obstacles) [m].
    """
    i, j = pairs
    p, q = targets[i], targets[j]
    out = np.empty((len(i), len(obstacles)))
    for k, obstacle in enumerate(obstacles):
        out[:, k] = segment_lower_bounds(p, q, obstacle_bounds(obstacle), within)
    return out
