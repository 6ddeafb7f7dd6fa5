"""Pairwise end-effector segment lengths between a scene's targets, blocked pairs set to ∞.

The paper's rule (Section 3.1): the straight segment between two targets that meets an obstacle
makes that edge's length infinite. Here "meets" means: comes within the scene's
``[collision] margin`` (0 by default; see :mod:`swarmplan.collision.segments` for the exact rule).
A target that is itself inside an obstacle or within ``margin`` of one is bad input: every edge
to it would be blocked, so :func:`check_targets` raises :class:`TargetObstacleError` naming the
target and the obstacle (:func:`swarmplan.planner.world.scene_distance_matrix` calls it first).

Scale: a broad phase (:mod:`swarmplan.collision.broad_phase`) rules most (segment, obstacle)
pairs out with vectorised lower bounds, and only the rest go to coal, in one batched loop
(:func:`~swarmplan.collision.segments.segment_obstacle_distances`). Measured with
``scripts/bench_scale.py`` (2 shared cores): 1000 targets (499 500 segments) against the
paper's 2 cylinders in 0.33–0.43 s and against 7 pillars in 1.2–1.3 s, where one coal query per
segment (the previous loop, timed on a sample in the same run) takes ~25 s and ~34 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.collision.broad_phase import pair_lower_bounds
from swarmplan.collision.obstacles import CoalObstacle
from swarmplan.collision.segments import CONTACT_TOLERANCE, segment_obstacle_distances
from swarmplan.errors import TargetObstacleError


@dataclass(frozen=True)
class TargetClearance:
    """Each target's clearance from the obstacles.

    Attributes:
        distance: Signed distance of each target from its closest obstacle, shape (n,) [m]
            (``inf`` without obstacles).
        obstacle: Index of that obstacle per target, shape (n,) (−1 without obstacles).
    """

    distance: np.ndarray
    obstacle: np.ndarray


@dataclass(frozen=True)
class DistanceMatrix:
    """Segment lengths between targets with blocked pairs at infinity.

    Attributes:
        lengths: Straight-line length of each pair, ``inf`` when blocked, 0 on the diagonal,
            shape (n, n) [m].
        blocked: Blocked pairs ``(i, j)`` with ``i < j`` (0-based), in lexicographic order.
        min_distance: Signed clearance of each segment from the obstacles, shape (n, n) [m];
            the diagonal holds each target's own clearance; ``inf`` without obstacles. Exact
            for every blocked pair and for the unblocked pair(s) with the smallest clearance;
            for the other unblocked pairs it may be a lower bound (always above ``margin``).
        nearest: Index of the obstacle closest to each segment, shape (n, n) (−1: none);
            where ``min_distance`` is a lower bound, the obstacle with the smallest bound.
        margin: The clearance a segment had to keep [m].
        obstacles: Names of the obstacles, in scene order.
        per_obstacle: Signed clearance of each segment from each obstacle,
            shape (n, n, n_obstacles) [m] (the diagonal: each target's, exact). An entry is
            coal's exact distance when the broad phase could not rule that obstacle out
            (its lower bound was within ``margin``), else that lower bound, which is above
            ``margin`` and never above the exact value; so :meth:`blocking` is exact.
    """

    lengths: np.ndarray
    blocked: list[tuple[int, int]]
    min_distance: np.ndarray
    nearest: np.ndarray
    margin: float
    obstacles: tuple[str, ...]
    per_obstacle: np.ndarray

    def blocking(self, i: int, j: int) -> list[str]:
        """Names of the obstacles that block the segment between targets i and j."""
        d = self.per_obstacle[i, j]
        return [
            n
            for n, v in zip(self.obstacles, d, strict=True)
            if v <= self.margin + CONTACT_TOLERANCE
        ]

    @property
    def pairs(self) -> int:
        """Number of unordered target pairs, n (n − 1) / 2."""
        n = len(self.lengths)
        return n * (n - 1) // 2


def target_clearance(targets: np.ndarray, obstacles: tuple[CoalObstacle, ...]) -> TargetClearance:
    """Signed distance of each target from its closest obstacle [m]."""
    targets = np.atleast_2d(np.asarray(targets, dtype=float))
    n = len(targets)
    if not obstacles:
        return TargetClearance(np.full(n, np.inf), np.full(n, -1))
    per = np.column_stack([o.point_clearance(targets) for o in obstacles])  # (n, n_obs)
    k = np.argmin(per, axis=1)
    return TargetClearance(per[np.arange(n), k], k)


def check_targets(
    targets: np.ndarray,
    obstacles: tuple[CoalObstacle, ...],
    margin: float,
    *,
    scale: float = 1.0,
    unit: str = "m",
    file: str | None = None,
) -> TargetClearance:
    """Raise :class:`TargetObstacleError` for the first target inside or within ``margin``.

    Args:
        targets: Target points, shape (n, 3) [m].
        obstacles: The coal obstacles.
        margin: Required segment clearance [m].
        scale: Metres per output unit (messages use that unit).
        unit: Name of the output unit.
        file: The scene file, named in the message.
    """
    clearance = target_clearance(targets, obstacles)
    for i, (d, k) in enumerate(zip(clearance.distance, clearance.obstacle, strict=True)):
        if d > margin + CONTACT_TOLERANCE:
            continue
        name = obstacles[int(k)].name
        point = ", ".join(f"{c / scale:g}" for c in targets[i])
        if d <= CONTACT_TOLERANCE:
            what = f"lies inside or on obstacle {name!r}"
        else:
            what = (
                f"is {d / scale:.4g} {unit} from obstacle {name!r}, within the collision margin "
                f"{margin / scale:g} {unit}"
            )
        raise TargetObstacleError(
            f"target {i} ({point}) {what}; move the target or the obstacle",
            target=i,
            obstacle=name,
            clearance=float(d),
            file=file,
        )
    return clearance


def distance_matrix_from(
    targets: np.ndarray, obstacles: tuple[CoalObstacle, ...], margin: float = 0.0
) -> DistanceMatrix:
    """The distance matrix of target points against coal obstacles (targets not validated).

    A broad phase (:mod:`swarmplan.collision.broad_phase`) bounds every (pair, obstacle)
    distance from below in numpy; only the entries whose bound is within ``margin`` go to
    coal's exact query, so which pairs are blocked is decided exactly, as if every segment had
    been checked. Afterwards the unblocked pairs' smallest entries are refined until the
    smallest clearance of any unblocked pair is exact (see :class:`DistanceMatrix` for what
    the other entries hold).

    Args:
        targets: Target points, shape (n, 3) [m].
        obstacles: The coal obstacles.
        margin: Segment clearance [m]; a segment within it is blocked.
    """
    targets = np.atleast_2d(np.asarray(targets, dtype=float))
    n = len(targets)
    lengths = np.linalg.norm(targets[:, None, :] - targets[None, :, :], axis=2)
    min_distance = np.full((n, n), np.inf)
    nearest = np.full((n, n), -1, dtype=int)
    blocked = []
    per = np.full((n, n, len(obstacles)), np.inf)
    if obstacles:
        points = np.column_stack([o.point_clearance(targets) for o in obstacles])  # (n, n_obs)
        k = np.argmin(points, axis=1)
        diagonal = np.arange(n)
        per[diagonal, diagonal] = points
        min_distance[diagonal, diagonal] = points[diagonal, k]
        nearest[diagonal, diagonal] = k
        i, j = np.triu_indices(n, 1)
        entry, _ = _pair_distances(targets, i, j, obstacles, points, margin)
        per[i, j] = per[j, i] = entry
        k = np.argmin(entry, axis=1)
        closest = entry[np.arange(len(i)), k]
        min_distance[i, j] = min_distance[j, i] = closest
        nearest[i, j] = nearest[j, i] = k
        hit = closest <= margin + CONTACT_TOLERANCE
        blocked = [(int(a), int(b)) for a, b in zip(i[hit], j[hit], strict=True)]
        lengths[i[hit], j[hit]] = lengths[j[hit], i[hit]] = np.inf
    np.fill_diagonal(lengths, 0.0)
    for a in (lengths, min_distance, nearest, per):
        a.setflags(write=False)
    names = tuple(o.name for o in obstacles)
    return DistanceMatrix(lengths, blocked, min_distance, nearest, float(margin), names, per)


def _pair_distances(
    targets: np.ndarray,
    i: np.ndarray,
    j: np.ndarray,
    obstacles: tuple[CoalObstacle, ...],
    points: np.ndarray,
    margin: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Each pair segment's signed distance to each obstacle, exact where it matters [m].

    Returns:
        ``(entry, exact)``, both shape (pairs, n_obstacles): coal's exact value where
        ``exact``, else the broad phase's lower bound (always above ``margin``).
    """
    entry = pair_lower_bounds(targets, (i, j), obstacles, within=margin + CONTACT_TOLERANCE)
    exact = np.zeros(entry.shape, dtype=bool)

    def refine(todo: np.ndarray) -> None:
        rows, ks = np.nonzero(todo)
        ends = np.stack([points[i[rows], ks], points[j[rows], ks]], axis=1)
        entry[rows, ks] = segment_obstacle_distances(
            targets[i[rows]], targets[j[rows]], ks, obstacles, endpoint_clearance=ends
        )
        exact[rows, ks] = True

    refine(entry <= margin + CONTACT_TOLERANCE)  # the narrow phase: decides every blocked pair
    free = entry.min(axis=1) > margin + CONTACT_TOLERANCE
    while free.any():  # make the smallest clearance of an unblocked pair exact
        todo = free[:, None] & ~exact & (entry <= entry[free].min())
        if not todo.any():
            break
        refine(todo)
    return entry, exact
