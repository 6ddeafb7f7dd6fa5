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
    max_moves: int = 100_000,
    matrix: tuple[np.ndarray, int] | None = None,
) -> tuple[np.ndarray, int]:
    """Improve a tour with 2-opt (and Or-opt) moves until no move helps.

    Args:
        problem: The tour problem.
        order: A tour starting at ``problem.first``.
        or_opt: Also move segments of 1–3 targets elsewhere (optionally reversed).
        max_moves: Safety cap on the number of applied moves.
        matrix: A cached :func:`search_matrix` result.

    Returns:
        ``(order, moves)``: the improved tour and how many moves were applied.
    """
    d, end = matrix if matrix is not None else search_matrix(problem)
    seq = np.concatenate([np.asarray(order, dtype=int), [end]])
    n_edges = len(seq) - 1
    if n_edges < 3:
        return seq[:-1].copy(), 0
    tri = np.triu(np.ones((n_edges, n_edges), dtype=bool), 1)
    scale = float(d[seq[:-1], seq[1:]].sum())
    moves = 0
    while moves < max_moves:
        a_nodes, b_nodes = seq[:-1], seq[1:]
        cost = d[a_nodes, b_nodes]
        delta = (
            d[a_nodes[:, None], a_nodes[None, :]]
            + d[b_nodes[:, None], b_nodes[None, :]]
            - cost[:, None]
            - cost[None, :]
        )
        delta = np.where(tri, delta, np.inf)
        flat = int(delta.argmin())
        best = float(delta.flat[flat])
        best_move: tuple = ("2opt", *divmod(flat, n_edges))
        if or_opt:
            candidate = _best_or_move(d, seq)
            if candidate is not None and candidate[0] < best:
                best, best_move = candidate[0], ("or", *candidate[1:])
        if not best < -1e-12 * max(scale, 1e-300):
            break
        if best_move[0] == "2opt":
            _, a, b = best_move
            seq[a + 1 : b + 1] = seq[a + 1 : b + 1][::-1].copy()
        else:
            _, i, length, k, reverse = best_move
            segment = seq[i : i + length].copy()
            if reverse:
                segment = segment[::-1]
            rest = np.concatenate([seq[:i], seq[i + length :]])
            insert_at = k + 1 if k < i else k + 1 - length
            seq = np.concatenate([rest[:insert_at], segment, rest[insert_at:]])
        moves += 1
    return seq[:-1].copy(), moves


def _best_or_move(d: np.ndarray, seq: np.ndarray) -> tuple | None:
    """Best Or-opt move: (delta, start, length, edge, reversed) or None."""
    n_edges = len(seq) - 1
    x, y = seq[:-1], seq[1:]
    edge_cost = d[x, y]
    best = None
    for length in (1, 2, 3):
        starts = np.arange(1, n_edges - length + 1)  # segment seq[i : i+length] is interior
        if len(starts) == 0 or n_edges - length < 2:
            break
        p, q = seq[starts - 1], seq[starts + length]
        s0, s1 = seq[starts], seq[starts + length - 1]
        gain = d[p, s0] + d[s1, q] - d[p, q]
        forward = d[x[None, :], s0[:, None]] + d[s1[:, None], y[None, :]] - edge_cost[None, :]
        backward = d[x[None, :], s1[:, None]] + d[s0[:, None], y[None, :]] - edge_cost[None, :]
        edges = np.arange(n_edges)[None, :]
        touching = (edges >= starts[:, None] - 1) & (edges <= starts[:, None] + length - 1)
        for reverse, added in ((False, forward), (True, backward)):
            if reverse and length == 1:
                continue
            delta = np.where(touching, np.inf, added - gain[:, None])
            flat = int(delta.argmin())
            value = float(delta.flat[flat])
            if best is None or value < best[0]:
                row, k = divmod(flat, n_edges)
                best = (value, int(starts[row]), length, int(k), reverse)
    return best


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
        order=order,
        length=length,
        history=np.array([length]),
        best_iteration=0,
        time_s=time.perf_counter() - start,
        info={"moves": moves, "initial_length": problem.tour_length(initial)},
    )
