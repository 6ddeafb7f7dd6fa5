"""Exact distance between a straight end-effector segment and the obstacles (coal, not sampled).

The segment p→q is a ``coal.Capsule`` of radius 0 (coal accepts it: a swept point) and length
``|q − p|``, centred on the midpoint with its local z along ``q − p``; ``p == q`` gives a
zero-length capsule, i.e. a point. Its distance to each obstacle is coal's signed distance
(GJK for separated shapes, EPA penetration depth, negative, for overlapping primitives) with the
GJK tolerance lowered to :data:`~swarmplan.collision.obstacles.GJK_TOLERANCE` so results are
exact to about 1e-11 m.

Decision (the paper's rule made robust): a segment is **clear** when its distance to every
obstacle exceeds ``margin`` by more than :data:`CONTACT_TOLERANCE`. Touching, grazing, or lying
exactly at ``margin`` counts as blocked; with ``margin = 0`` this is the paper's "an edge that
meets a cylinder is blocked". The margin is applied to the distance of a zero-radius segment,
which is the same as testing a capsule of radius ``margin`` for contact.

Meshes are surfaces for coal: a segment whose endpoint lies inside a closed mesh is reported with a
negative distance (the endpoint's depth), see :meth:`CoalObstacle.point_clearance`. A segment
between two outside points that never touches the surface cannot pass through the interior.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np

from swarmplan.collision.obstacles import GJK_TOLERANCE, CoalObstacle
from swarmplan.geometry import basis_with_z

CONTACT_TOLERANCE = 1e-9
"""Distances within this of ``margin`` count as touching [m]."""


@dataclass(frozen=True)
class SegmentCheck:
    """Result of checking one straight segment against the obstacles.

    Attributes:
        clear: Whether the segment stays more than ``margin`` away from every obstacle.
        min_distance: Smallest signed distance to any obstacle [m] (negative: overlap;
            ``inf`` without obstacles).
        obstacle: Name of the closest obstacle (``None`` without obstacles).
        obstacle_index: Its index in the obstacle list (``None`` without obstacles).
        distances: Signed distance to each obstacle, shape (n_obstacles,) [m].
    """

    clear: bool
    min_distance: float
    obstacle: str | None
    obstacle_index: int | None
    distances: np.ndarray


def segment_transform(p: np.ndarray, q: np.ndarray) -> tuple[float, coal.Transform3s]:
    """Length [m] and placement of a capsule along p→q (centred, local z along q − p)."""
    d = q - p
    length = float(np.linalg.norm(d))
    if length == 0.0:
        return 0.0, coal.Transform3s(np.eye(3), 0.5 * (p + q))
    return length, coal.Transform3s(basis_with_z(d / length), 0.5 * (p + q))


def segment_transforms(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`segment_transform` for many segments at once, vectorised.

    Args:
        P: Segment starts, shape (m, 3) [m].
        Q: Segment ends, shape (m, 3) [m].

    Returns:
        ``(lengths, rotations)``: shape (m,) [m] and (m, 3, 3); the placement's translation is
        the midpoint ``(P + Q) / 2``. The same formulas as :func:`segment_transform`.
    """
    d = Q - P
    lengths = np.linalg.norm(d, axis=1)
    R = np.broadcast_to(np.eye(3), (len(P), 3, 3)).copy()
    moving = lengths > 0.0
    z = d[moving] / lengths[moving, None]
    helper = np.where(
        (np.abs(z[:, 0]) < 0.9)[:, None], np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    )
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1)[:, None]
    R[moving] = np.stack([x, np.cross(z, x), z], axis=2)
    return lengths, R


def segment_obstacle_distances(
    P: np.ndarray,
    Q: np.ndarray,
    which: np.ndarray,
    obstacles: Sequence[CoalObstacle],
    endpoint_clearance: np.ndarray | None = None,
) -> np.ndarray:
    """Exact signed distance of segment ``P[m] → Q[m]`` to obstacle ``which[m]``, for many m.

    The same query and rules as :func:`segment_distances` (coal, GJK tolerance
    :data:`~swarmplan.collision.obstacles.GJK_TOLERANCE`, a mesh's inside test on the
    endpoints), with the placements computed in numpy and one coal request reused, so a query
    costs a few microseconds instead of ~50.

    Args:
        P: Segment starts, shape (m, 3) [m].
        Q: Segment ends, shape (m, 3) [m].
        which: Obstacle index of each query, shape (m,).
        obstacles: The coal obstacles.
        endpoint_clearance: Optional (m, 2) signed clearance of each query's two endpoints from
            its obstacle [m] (used for meshes; computed when not given).

    Returns:
        Shape (m,) [m].
    """
    P = np.asarray(P, dtype=float).reshape(-1, 3)
    Q = np.asarray(Q, dtype=float).reshape(-1, 3)
    which = np.asarray(which, dtype=int).reshape(-1)
    lengths, R = segment_transforms(P, Q)
    centres = 0.5 * (P + Q)
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = GJK_TOLERANCE
    out = np.empty(len(P))
    geometries = [o.geometry for o in obstacles]
    placements = [o.coal_transform for o in obstacles]
    for m in range(len(P)):
        k = int(which[m])
        res.clear()
        tf = coal.Transform3s(R[m], centres[m])
        out[m] = coal.distance(
            coal.Capsule(0.0, float(lengths[m])), tf, geometries[k], placements[k], req, res
        )
    for k, obstacle in enumerate(obstacles):
        if obstacle.mesh is None:
            continue
        rows = np.nonzero((which == k) & (out > 0.0))[0]
        if len(rows) == 0:
            continue
        if endpoint_clearance is not None:
            ends = np.asarray(endpoint_clearance, dtype=float)[rows].min(axis=1)
        else:
            ends = obstacle.point_clearance(np.concatenate([P[rows], Q[rows]]))
            ends = np.minimum(ends[: len(rows)], ends[len(rows) :])
        inside = ends < 0.0
        out[rows[inside]] = ends[inside]
    return out


def segment_distances(
    p: np.ndarray, q: np.ndarray, obstacles: Sequence[CoalObstacle]
) -> np.ndarray:
    """Signed distance from the segment p→q [m] to each obstacle, shape (n_obstacles,) [m]."""
    p = np.asarray(p, dtype=float).reshape(3)
    q = np.asarray(q, dtype=float).reshape(3)
    length, tf = segment_transform(p, q)
    capsule = coal.Capsule(0.0, length)
    out = np.empty(len(obstacles))
    for k, obstacle in enumerate(obstacles):
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        req.gjk_tolerance = GJK_TOLERANCE
        out[k] = coal.distance(capsule, tf, obstacle.geometry, obstacle.coal_transform, req, res)
        if obstacle.mesh is not None and out[k] > 0.0:
            ends = obstacle.point_clearance(np.stack([p, q]))
            if ends.min() < 0.0:
                out[k] = float(ends.min())
    return out


def segment_clear(
    p: np.ndarray,
    q: np.ndarray,
    margin: float,
    obstacles: Sequence[CoalObstacle],
) -> SegmentCheck:
    """Whether the straight segment p→q stays more than ``margin`` away from every obstacle.

    Args:
        p: Segment start [m], shape (3,).
        q: Segment end [m], shape (3,) (``p == q`` checks a point).
        margin: Required clearance [m] (0: the segment may not touch an obstacle).
        obstacles: The obstacles (:mod:`swarmplan.collision.obstacles`).

    Returns:
        The check, with the minimum signed distance and the closest obstacle.
    """
    if margin < 0:
        raise ValueError(f"margin must be >= 0, got {margin}")
    distances = segment_distances(p, q, obstacles)
    if len(distances) == 0:
        return SegmentCheck(True, float("inf"), None, None, distances)
    k = int(np.argmin(distances))
    d = float(distances[k])
    return SegmentCheck(
        d > margin + CONTACT_TOLERANCE, d, obstacles[k].name, obstacles[k].index, distances
    )
