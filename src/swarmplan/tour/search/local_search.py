"""2-opt and Or-opt local search, and the nearest-neighbour tour it starts from.

Both moves are evaluated for all positions at once (numpy (n, n) delta matrices) and the best
improving move is applied, until none improves by more than a relative 1e-12. A tour is stored
as a padded sequence ``first, …, last, end`` whose ends stay fixed: ``end`` is ``first`` for a
closed tour and a virtual node at zero distance from every target for an open one, so the same
moves serve both.

Blocked pairs count as a large finite length (``BIG``, more than any feasible tour) inside the
search, so it also repairs an infeasible start tour when it can; the caller decides what an
infeasible final tour means.
"""

from __future__ import annotations

import time

import numpy as np

from swarmplan.errors import InfeasibleError
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult


def search_matrix(problem: TourProblem) -> tuple[np.ndarray, int]:
    """Padded length matrix used by the moves, and the index of the sequence's end node.

    Returns:
        ``(d, end)``: (n+1, n+1) lengths [m] with blocked pairs replaced by a big finite value
        (the last row/column is the virtual end node of an open tour), and the end node index.
    """
    n = problem.n
    d = problem.lengths
    finite = np.isfinite(d)
    big = 10.0 * n * (float(d[finite].max()) if finite.any() else 1.0) + 1.0
    padded = np.zeros((n + 1, n + 1))
    padded[:n, :n] = np.where(finite, d, big)
    return padded, (problem.first if problem.closed else n)


def two_opt(
    problem: TourProblem,
    order: np.ndarray,
    *,
    or_opt: bool = True,
    max_rounds: int = 100_000,
    matrix: tuple[np.ndarray, int] | None = None,
) -> tuple[np.ndarray, int]:
    """Improve one tour with 2-opt (and Or-opt) moves until no move helps.

    Args:
        problem: The tour problem.
        order: A tour starting at ``problem.first``.
        or_opt: Also move segments of 1–3 targets elsewhere (optionally reversed).
        max_rounds: Safety cap on the number of applied moves.
        matrix: A cached :func:`search_matrix` result.

    Returns:
        ``(order, moves)``: the improved tour and how many moves were applied.
    """
    orders, moves = two_opt_batch(
        problem, np.asarray(order)[None, :], or_opt=or_opt, max_rounds=max_rounds, matrix=matrix
    )
    return orders[0], int(moves[0])


def two_opt_batch(
    problem: TourProblem,
    orders: np.ndarray,
    *,
    or_opt: bool = True,
    max_rounds: int = 100_000,
    matrix: tuple[np.ndarray, int] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Improve many tours at once: each round applies every tour's best improving move.

    Args:
        problem: The tour problem.
        orders: Tours, shape (m, n), each starting at ``problem.first``.
        or_opt: Also try Or-opt moves (segments of 1–3 targets, optionally reversed).
        max_rounds: Safety cap on the number of rounds.
        matrix: A cached :func:`search_matrix` result.

    Returns:
        ``(orders, moves)``: the improved tours (m, n) and the moves applied to each (m,).
    """
    d, end = matrix if matrix is not None else search_matrix(problem)
    orders = np.asarray(orders, dtype=int)
    m, n = orders.shape
    moves = np.zeros(m, dtype=int)
    if n < 4 if problem.closed else n < 3:
        return orders.copy(), moves
    seqs = np.concatenate([orders, np.full((m, 1), end)], axis=1)
    n_edges = n
    positions = np.arange(n + 1)
    scale = d[seqs[:, :-1], seqs[:, 1:]].sum(axis=1)
    active = np.arange(m)
    tri = np.triu(np.ones((n_edges, n_edges), dtype=bool), 1)
    for _ in range(max_rounds):
        seq = seqs[active]
        pm = d[seq[:, :, None], seq[:, None, :]]  # lengths between tour positions, (m, n+1, n+1)
        cost = np.diagonal(pm, offset=1, axis1=1, axis2=2)  # edge e joins positions e, e+1
        delta = pm[:, :-1, :-1] + pm[:, 1:, 1:] - cost[:, :, None] - cost[:, None, :]
        delta = np.where(tri, delta, np.inf).reshape(len(active), -1)
        flat = delta.argmin(axis=1)
        best = delta[np.arange(len(active)), flat]
        a, b = np.divmod(flat, n_edges)
        # 2-opt: reverse positions a+1 .. b
        p = positions[None, :]
        inside = (p > a[:, None]) & (p <= b[:, None])
        index = np.where(inside, a[:, None] + b[:, None] + 1 - p, p)
        if or_opt:
            or_best, or_index = _best_or_moves(pm, cost, positions)
            use_or = or_best < best
            best = np.where(use_or, or_best, best)
            index = np.where(use_or[:, None], or_index, index)
        improving = best < -1e-12 * np.maximum(scale[active], 1e-300)
        if not improving.any():
            break
        rows = active[improving]
        seqs[rows] = np.take_along_axis(seq[improving], index[improving], axis=1)
        moves[rows] += 1
        active = rows
    return seqs[:, :-1].copy(), moves


def _best_or_moves(
    pm: np.ndarray, edge_cost: np.ndarray, positions: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each tour's best Or-opt move: its delta (m,) and the index map (m, n+1) applying it.

    ``pm[t, i, j]`` is the length between positions i and j of tour t, ``edge_cost[t, e]`` the
    length of its edge e (positions e, e+1).
    """
    m, n_edges = edge_cost.shape
    best = np.full(m, np.inf)
    best_i = np.zeros(m, dtype=int)
    best_len = np.ones(m, dtype=int)
    best_k = np.zeros(m, dtype=int)
    best_rev = np.zeros(m, dtype=bool)
    rows = np.arange(m)
    edges = np.arange(n_edges)
    for length in (1, 2, 3):
        starts = np.arange(1, n_edges - length + 1)  # the segment at positions i .. i+length-1
        if len(starts) == 0 or n_edges - length < 2:
            break
        last = starts + length - 1
        gain = pm[:, starts - 1, starts] + pm[:, last, last + 1] - pm[:, starts - 1, last + 1]
        touching = (edges[None, :] >= starts[:, None] - 1) & (edges[None, :] <= last[:, None])
        for reverse in (False, True) if length > 1 else (False,):
            first_rows = slice(1, n_edges - length + 1)  # positions `starts`
            last_rows = slice(length, n_edges)  # positions `last`
            head, tail = (last_rows, first_rows) if reverse else (first_rows, last_rows)
            # insert between positions e and e+1: + d(e, head) + d(tail, e+1) - d(e, e+1)
            added = pm[:, head, :-1] + pm[:, tail, 1:] - edge_cost[:, None, :]
            delta = np.where(touching[None], np.inf, added - gain[:, :, None]).reshape(m, -1)
            flat = delta.argmin(axis=1)
            value = delta[rows, flat]
            better = value < best
            row, k = np.divmod(flat, n_edges)
            best = np.where(better, value, best)
            best_i = np.where(better, starts[row], best_i)
            best_len = np.where(better, length, best_len)
            best_k = np.where(better, k, best_k)
            best_rev = np.where(better, reverse, best_rev)
    i, ln, k = best_i[:, None], best_len[:, None], best_k[:, None]
    pos = positions[None, :]
    offset_before = pos - k - 1  # insertion before the segment (k < i - 1)
    seg_before = np.where(best_rev[:, None], i + ln - 1 - offset_before, i + offset_before)
    before = np.select([pos <= k, pos < k + 1 + ln, pos < i + ln], [pos, seg_before, pos - ln], pos)
    offset_after = pos - (k - ln + 1)  # insertion after the segment (k >= i + length)
    seg_after = np.where(best_rev[:, None], i + ln - 1 - offset_after, i + offset_after)
    after = np.select([pos < i, pos <= k - ln, pos <= k], [pos, pos + ln, seg_after], pos)
    index = np.where(k < i, before, after)
    return best, index


def nearest_neighbour(problem: TourProblem) -> np.ndarray:
    """Greedy tour from the first target: always go to the nearest unvisited target.

    Blocked pairs are taken only when every unvisited target is blocked from the current one
    (the tour is then infeasible; :func:`two_opt` may repair it).
    """
    n = problem.n
    d, _ = search_matrix(problem)
    visited = np.zeros(n, dtype=bool)
    order = np.empty(n, dtype=int)
    current = problem.first
    for step in range(n):
        order[step] = current
        visited[current] = True
        if step < n - 1:
            row = np.where(visited, np.inf, d[current, :n])
            current = int(row.argmin())
    return order


def solve_two_opt(problem: TourProblem, *, or_opt: bool = True) -> TourResult:
    """Baseline: nearest-neighbour tour improved by 2-opt and Or-opt.

    Raises:
        InfeasibleError: If the local search ends on a tour that still uses a blocked pair.
    """
    start = time.perf_counter()
    problem.check_feasible()
    initial = nearest_neighbour(problem)
    order, moves = two_opt(problem, initial, or_opt=or_opt)
    length = problem.tour_length(order)
    if not np.isfinite(length):
        raise InfeasibleError(
            "2-opt found no collision-free tour (every tour it reached uses a blocked pair); "
            "try --solver maco or --solver exact"
        )
    return TourResult(
        solver="two-opt",
        order=problem.canonical(order),
        length=length,
        history=np.array([length]),
        best_iteration=0,
        time_s=time.perf_counter() - start,
        info={"moves": moves, "initial_length": problem.tour_length(initial)},
    )
