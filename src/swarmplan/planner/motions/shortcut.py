"""Deterministic shortening of a joint-space polyline: vertex reduction and partial shortcuts.

Bounded by an attempt count and driven by a seeded generator, never by time, so the same path
and seed give the same result; every edge it adds passes the caller's checks.
"""

from __future__ import annotations

import numpy as np


def simplify_path(path: np.ndarray, query, rng: np.random.Generator) -> np.ndarray:
    """Vertex reduction, random partial shortcuts, vertex reduction; every new edge checked.

    Args:
        path: Waypoints (M, nq) [rad], straight joint-space edges.
        query: The free-motion query: ``valid(q)``, ``edge_ok(a, b, resolution)`` and
            ``settings`` (``resolution``, ``shortcut_attempts``).
        rng: The seeded generator of the shortcut points (so the result is deterministic).
    """
    res = query.settings.resolution
    path = _reduce_vertices(_dedupe(path), query, res)
    for _ in range(query.settings.shortcut_attempts):
        if len(path) <= 2:
            break
        candidate = _partial_shortcut(path, rng)
        if candidate is None:
            continue
        i, p1, p2, j = candidate
        if query.valid(p1) and query.edge_ok(p1, p2, res):
            path = _dedupe(np.vstack([path[: i + 1], p1, p2, path[j + 1 :]]))
    return _reduce_vertices(path, query, res)


def _partial_shortcut(
    path: np.ndarray, rng: np.random.Generator
) -> tuple[int, np.ndarray, np.ndarray, int] | None:
    """Two random points on the path (by arc length) on different edges, if joining them helps.

    Returns:
        ``(i, p1, p2, j)`` with ``p1`` on edge i and ``p2`` on edge j > i, or ``None``.
    """
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate(([0.0], np.cumsum(seg)))
    t1, t2 = np.sort(rng.uniform(0.0, cum[-1], size=2))
    i = min(int(np.searchsorted(cum, t1, side="right")) - 1, len(seg) - 1)
    j = min(int(np.searchsorted(cum, t2, side="right")) - 1, len(seg) - 1)
    if i == j:
        return None
    p1 = path[i] + (path[i + 1] - path[i]) * ((t1 - cum[i]) / seg[i])
    p2 = path[j] + (path[j + 1] - path[j]) * ((t2 - cum[j]) / seg[j])
    if (t2 - t1) - float(np.linalg.norm(p2 - p1)) <= 1e-9 * cum[-1]:
        return None
    return i, p1, p2, j


def _reduce_vertices(path: np.ndarray, query, resolution: float) -> np.ndarray:
    """Greedy: from each kept vertex jump to the farthest later vertex with a valid edge."""
    keep = [0]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not query.edge_ok(path[i], path[j], resolution):
            j -= 1
        keep.append(j)
        i = j
    return path[keep]


def _dedupe(path: np.ndarray) -> np.ndarray:
    """Drop waypoints equal to the previous kept one; the first and last rows stay."""
    keep = [0]
    for k in range(1, len(path)):
        if np.any(path[k] != path[keep[-1]]):
            keep.append(k)
    if len(keep) == 1:
        keep.append(len(path) - 1)
    keep[-1] = len(path) - 1  # equal values; keep the goal row itself
    return path[keep]
