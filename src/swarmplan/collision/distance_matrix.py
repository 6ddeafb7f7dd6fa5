"""Pairwise end-effector segment lengths between a scene's targets, blocked pairs set to ∞.

The paper's rule (Section 3.1): the straight segment between two targets that meets an obstacle
makes that edge's length infinite. Here "meets" means: comes within the scene's
``[collision] margin`` (0 by default; see :mod:`swarmplan.collision.segments` for the exact rule).
A target that is itself inside an obstacle or within ``margin`` of one is bad input: every edge
to it would be blocked, so :func:`check_targets` raises :class:`TargetObstacleError` naming the
target and the obstacle (:func:`swarmplan.planner.setup.scene_distance_matrix` calls it first).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.collision.obstacles import CoalObstacle
from swarmplan.collision.segments import CONTACT_TOLERANCE, segment_distances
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
            the diagonal holds each target's own clearance; ``inf`` without obstacles.
        nearest: Index of the obstacle closest to each segment, shape (n, n) (−1: none).
        margin: The clearance a segment had to keep [m].
        obstacles: Names of the obstacles, in scene order.
        per_obstacle: Signed clearance of each segment from each obstacle,
            shape (n, n, n_obstacles) [m] (the diagonal: each target's).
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
        clearance = target_clearance(targets, obstacles)
        per[np.arange(n), np.arange(n)] = np.column_stack(
            [o.point_clearance(targets) for o in obstacles]
        )
        min_distance[np.arange(n), np.arange(n)] = clearance.distance
        nearest[np.arange(n), np.arange(n)] = clearance.obstacle
        for i in range(n):
            for j in range(i + 1, n):
                d = segment_distances(targets[i], targets[j], obstacles)
                per[i, j] = per[j, i] = d
                k = int(np.argmin(d))
                min_distance[i, j] = min_distance[j, i] = d[k]
                nearest[i, j] = nearest[j, i] = k
                if d[k] <= margin + CONTACT_TOLERANCE:
                    blocked.append((i, j))
                    lengths[i, j] = lengths[j, i] = np.inf
    np.fill_diagonal(lengths, 0.0)
    for a in (lengths, min_distance, nearest, per):
        a.setflags(write=False)
    names = tuple(o.name for o in obstacles)
    return DistanceMatrix(lengths, blocked, min_distance, nearest, float(margin), names, per)
