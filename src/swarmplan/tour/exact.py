"""Exact tours by Held–Karp dynamic programming, vectorised over subsets with numpy.

``best[S, j]`` is the shortest path that leaves the first target, visits exactly the set ``S``
of the other targets and ends at ``j ∈ S``; subsets are processed by size, and for each end ``j``
all subsets of that size are updated at once. Time O(2^m m²), memory O(2^m m) for
``m = n − 1``. The first target is fixed (for a closed tour this loses nothing: rotating a cycle
keeps its length); an open tour may end anywhere.
"""

from __future__ import annotations

import time

import numpy as np

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult

MAX_EXACT_NODES = 18
"""Largest number of targets the exact solver accepts (2^17·17 states, ≈ 20 MB, ≈ 1 s)."""


def solve_exact(problem: TourProblem) -> TourResult:
    """Return a proven shortest tour.

    Args:
        problem: The tour problem (at most :data:`MAX_EXACT_NODES` targets).

    Returns:
        The optimal tour (``optimal=True``), starting at ``problem.first``.

    Raises:
        InputError: If the problem has more than :data:`MAX_EXACT_NODES` targets.
        InfeasibleError: If no tour avoids the blocked pairs (a proof, not a heuristic failure).
    """
    n = problem.n
    if n > MAX_EXACT_NODES:
        raise InputError(
            f"the exact solver handles at most {MAX_EXACT_NODES} targets, this problem has {n}; "
            "use --solver maco (or two-opt)"
        )
    start = time.perf_counter()
    problem.check_feasible()
    first = problem.first
    others = np.array([k for k in range(n) if k != first], dtype=int)
    m = len(others)
    d = problem.lengths
    if m == 0:
        order, length = np.array([first]), 0.0
    else:
        order, length = _held_karp(d, first, others, problem.closed)
    if not np.isfinite(length):
        raise InfeasibleError(
            f"no collision-free tour exists through all {n} targets "
            f"({len(problem.blocked)} blocked pairs; proven by the exact solver)"
        )
    elapsed = time.perf_counter() - start
    return TourResult(
        solver="exact",
        order=problem.canonical(order),
        length=float(length),
        history=np.array([length]),
        best_iteration=0,
        time_s=elapsed,
        optimal=True,
    )


def _held_karp(
    d: np.ndarray, first: int, others: np.ndarray, closed: bool
) -> tuple[np.ndarray, float]:
    """Held–Karp over the subsets of ``others``: the shortest tour from ``first``.

    Args:
        d: Pair lengths (n, n) [m], ``inf`` when blocked.
        first: The fixed first target.
        others: The other targets (at most :data:`MAX_EXACT_NODES` − 1).
        closed: Whether the tour returns to ``first``.

    Returns:
        ``(order, length)``: the order from ``first`` and its length [m]; an empty order and
        ``inf`` when every tour uses a blocked pair.
    """
    m = len(others)
    full = (1 << m) - 1
    sub = d[np.ix_(others, others)]
    best = np.full((1 << m, m), np.inf)
    parent = np.full((1 << m, m), -1, dtype=np.int8)
    singles = 1 << np.arange(m)
    best[singles, np.arange(m)] = d[first, others]
    masks = np.arange(1 << m)
    popcount = np.bitwise_count(masks)
    by_size = np.argsort(popcount, kind="stable")
    bounds = np.searchsorted(popcount[by_size], np.arange(m + 2))
    for size in range(2, m + 1):
        layer = by_size[bounds[size] : bounds[size + 1]]
        for j in range(m):
            bit = 1 << j
            with_j = layer[(layer & bit) != 0]
            candidates = best[with_j ^ bit] + sub[:, j]
            k = candidates.argmin(axis=1)
            best[with_j, j] = candidates[np.arange(len(with_j)), k]
            parent[with_j, j] = k
    ends = best[full] + (d[others, first] if closed else 0.0)
    j = int(ends.argmin())
    length = float(ends[j])
    if not np.isfinite(length):
        return np.array([], dtype=int), np.inf
    path = []
    mask = full
    while j >= 0:
        path.append(j)
        k = int(parent[mask, j])
        mask ^= 1 << j
        j = k if mask else -1
    order = np.concatenate([[first], others[np.array(path[::-1])]])
    return order.astype(int), length
