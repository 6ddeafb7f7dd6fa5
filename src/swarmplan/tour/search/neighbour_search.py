"""Neighbour-list 2-opt and Or-opt with don't-look bits (numba): the design and the entry point.

The numpy local search (:mod:`swarmplan.tour.search.local_search`) evaluates every move of a tour at
once, O(n²) per applied move: exact best-improvement, fast below ~50 targets, hopeless at 1000.
This one is the classic scalable form:

* **Neighbour lists.** From a target ``t1``, only moves whose new edge joins ``t1`` to one of
  its candidates (:mod:`swarmplan.tour.search.neighbours`, the k nearest unblocked targets) are
  tried;
  2-opt also requires that new edge to be shorter than the removed one next to ``t1`` (every
  improving 2-opt move passes that test from one of its ends), Or-opt that it be shorter than
  what removing the segment saves. (An open tour's free end is the exception: its edge to the
  dummy costs 0, so from the last target every candidate is tried.)
* **Don't-look bits.** A queue of targets to examine; a target whose moves all fail leaves it,
  and the end points of every changed edge are queued again.
* **Array tour with position index**; a 2-opt move reverses the shorter side of the cycle. An
  Or-opt move (a segment of 1–3 targets put between two other neighbours, either way round) is
  applied as two or three such reversals.

Both directions are tried from ``t1``. For each ``t1`` the best move found is applied
(first-improvement over targets, best-improvement over ``t1``'s moves). A move must gain more
than ``eps``.

Open tours use a dummy node (index n) at zero distance from everything, joined to ``first``
by a *fixed* edge that no move may remove, so ``first`` stays an end. Blocked pairs count as
``big`` inside the search (more than any feasible tour), so a tour that uses one is repaired
when a move can remove it, and a feasible tour never gains one (a move that adds a blocked
edge must remove one to gain); the caller measures the result with the true lengths.

The compiled parts: the array tour and its logged 2-opt swaps
(:mod:`swarmplan.tour.search.array_tour`), 3-opt moves and Lin–Kernighan chains
(:mod:`swarmplan.tour.search.three_opt`) and the don't-look-bits loop that chooses and applies the
moves (:mod:`swarmplan.tour.search.dont_look`). This module holds the entry point
(:func:`neighbour_two_opt`) and what it needs in Python: the search's scale and the targets
that start in the queue.
"""

from __future__ import annotations

import numpy as np

from swarmplan.tour.problem import TourProblem
from swarmplan.tour.search.dont_look import _improve_tours
from swarmplan.tour.search.neighbours import CandidateLists


def changed_targets(orders: np.ndarray, reference: np.ndarray, closed: bool) -> np.ndarray:
    """(m, n) mask: targets whose two tour neighbours differ from those in ``reference``."""
    orders = np.atleast_2d(orders)

    def neighbours(o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nxt = np.roll(o, -1, axis=-1)
        prv = np.roll(o, 1, axis=-1)
        if not closed:  # the ends' missing neighbour: -1
            nxt[..., -1] = -1
            prv[..., 0] = -1
        a = np.empty(o.shape, dtype=np.int64)
        b = np.empty(o.shape, dtype=np.int64)
        np.put_along_axis(a, o, np.minimum(nxt, prv), axis=-1)
        np.put_along_axis(b, o, np.maximum(nxt, prv), axis=-1)
        return a, b

    a, b = neighbours(orders)
    ra, rb = neighbours(np.asarray(reference)[None])
    return (a != ra) | (b != rb)


def search_scale(problem: TourProblem) -> tuple[float, float]:
    """``(big, eps)`` [m]: the search's length of a blocked pair and its smallest gain.

    ``big`` = 10 n × the longest unblocked pair + 1 m (more than any feasible tour), ``eps`` =
    1e-12 n × that pair (relative rounding of a tour's length).
    """
    finite = problem.finite
    longest = float(problem.lengths[finite].max()) if finite.any() else 1.0
    return 10.0 * problem.n * longest + 1.0, 1e-12 * problem.n * longest


def neighbour_two_opt(
    problem: TourProblem,
    orders: np.ndarray,
    lists: CandidateLists,
    *,
    three_opt: bool = False,
    depth: int = 1,
    reference: np.ndarray | None = None,
    max_moves: int | None = None,
    gains: np.ndarray | None = None,
    scale: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Improve tours with neighbour-list 2-opt + Or-opt (and 3-opt), with don't-look bits.

    Args:
        problem: The tour problem.
        orders: Tours, shape (m, n) or (n,), each starting at ``problem.first``.
        lists: Candidate lists of the problem
            (:func:`~swarmplan.tour.search.neighbours.candidate_lists`).
        three_opt: Also try sequential 3-opt moves (LKH's ``Best3OptMove`` cases): new edges
            from candidate lists, every partial gain positive.
        depth: With ``three_opt``: when no move improves from a target, chain up to ``depth``
            3-opt moves Lin–Kernighan style (each the best with a positive gain so far, edges
            added in the chain never removed again) and keep the chain if it ends with a gain,
            else undo it. 1: plain 3-opt.
        reference: Optional tour, itself a local optimum of this search (MACO passes its best
            so far): only the targets whose tour neighbours differ from it start in the queue
            (the rest is assumed locally optimal until a move touches it), which makes a
            search of a tour close to the reference O(changes) instead of O(n).
        max_moves: Safety cap on the moves per tour (default 50 n).
        gains: Optional (m,) array that receives each tour's summed move gains [m] (with
            blocked pairs at the search's big value; a self-check for tests).
        scale: A cached :func:`search_scale` of the problem (it costs O(n²)).

    Returns:
        ``(orders, moves)``: the improved tours (same shape, starting at ``first``) and the
        moves applied to each.
    """
    orders = np.asarray(orders, dtype=np.int64)
    single = orders.ndim == 1
    orders = np.atleast_2d(orders)
    m, n = orders.shape
    moves = np.zeros(m, dtype=np.int64)
    if n < 4 if problem.closed else n < 3:
        return (orders[0] if single else orders).copy(), (moves[0] if single else moves)
    d = problem.lengths
    big, eps = scale if scale is not None else search_scale(problem)
    if problem.closed:
        tours = orders.copy()
        fa = fb = -1
    else:
        tours = np.concatenate([orders, np.full((m, 1), n, dtype=np.int64)], axis=1)
        fa, fb = n, problem.first
    out = np.zeros((m, 2))
    if reference is None:
        look = np.ones((m, n), dtype=bool)
    else:
        look = changed_targets(orders, reference, problem.closed)
    _improve_tours(
        d, tours, lists.neighbours, lists.count, lists.lengths, n, fa, fb, big, eps,
        max_moves or 50 * n, bool(three_opt), int(depth) if three_opt else 0, look, out,
    )  # fmt: skip
    moves = out[:, 0].astype(np.int64)
    if gains is not None:
        gains[:] = out[:, 1]
    result = np.array([_from_cycle(problem, t) for t in tours])
    return (result[0] if single else result), (moves[0] if single else moves)


def _from_cycle(problem: TourProblem, tour: np.ndarray) -> np.ndarray:
    """A cyclic tour (with the dummy node for open tours) as an order from ``first``."""
    n = problem.n
    k = int(np.nonzero(tour == problem.first)[0][0])
    seq = np.roll(tour, -k)
    if problem.closed:
        return seq
    if seq[-1] == n:  # dummy just before first: read forwards
        return seq[:-1]
    return np.concatenate([seq[:1], seq[1:][::-1]])[:-1]  # dummy just after first
