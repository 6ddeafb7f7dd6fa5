"""Candidate lists: each target's ``k`` nearest *unblocked* neighbours, nearest first.

Big tour problems are solved on these lists instead of the full matrix: an ant chooses among
its position's candidates (ACS with candidate lists), and 2-opt / Or-opt only try moves whose
new edge joins a target to one of its candidates. Memory is O(n·k) (the problem's own (n, n)
lengths aside). A blocked pair is never a candidate, so moves built from the lists never
create one.

Ties in length are broken by the index, so the lists are deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.tour.problem import TourProblem

ROWS = 1024
"""Rows ranked at once (bounds the temporary to ROWS × n)."""


@dataclass(frozen=True)
class CandidateLists:
    """Nearest unblocked neighbours of every target.

    Attributes:
        neighbours: Shape (n, k), int64: ``neighbours[a, s]`` is the s-th nearest unblocked
            target of ``a``; −1 pads rows with fewer than ``k`` unblocked neighbours.
        count: Shape (n,): how many entries of each row are valid.
        reverse: Shape (n, k): the slot of ``a`` in the list of ``neighbours[a, s]``, −1 when
            ``a`` is not among that target's candidates (or the slot is padding).
        lengths: Shape (n, k): the pair lengths [m] (``inf`` on padding).
    """

    neighbours: np.ndarray
    count: np.ndarray
    reverse: np.ndarray
    lengths: np.ndarray

    @property
    def k(self) -> int:
        """List length."""
        return int(self.neighbours.shape[1])


def candidate_lists(problem: TourProblem, k: int) -> CandidateLists:
    """The ``k`` nearest unblocked neighbours of each target (``k`` capped at n − 1).

    Args:
        problem: The tour problem.
        k: Neighbours per target (>= 1).
    """
    n = problem.n
    k = max(1, min(int(k), n - 1))
    d = problem.lengths
    neighbours = np.full((n, k), -1, dtype=np.int64)
    lengths = np.full((n, k), np.inf)
    for start in range(0, n, ROWS):
        rows = np.arange(start, min(start + ROWS, n))
        block = np.array(d[rows], dtype=float)
        block[np.arange(len(rows)), rows] = np.inf  # never a neighbour of itself
        part = np.argpartition(block, k - 1, axis=1)[:, :k] if k < n else np.argsort(block, 1)
        part_len = np.take_along_axis(block, part, axis=1)
        order = np.lexsort((part, part_len), axis=1)  # by length, then index
        part = np.take_along_axis(part, order, axis=1)
        part_len = np.take_along_axis(part_len, order, axis=1)
        valid = np.isfinite(part_len)
        neighbours[rows] = np.where(valid, part, -1)
        lengths[rows] = part_len
    count = np.isfinite(lengths).sum(axis=1)
    # reverse[a, s]: where a sits in the list of c = neighbours[a, s]
    c = np.where(neighbours >= 0, neighbours, 0)
    match = neighbours[c] == np.arange(n)[:, None, None]  # (n, k, k)
    reverse = np.where(match.any(axis=2) & (neighbours >= 0), match.argmax(axis=2), -1)
    for a in (neighbours, count, reverse, lengths):
        a.setflags(write=False)
    return CandidateLists(neighbours, count, reverse.astype(np.int64), lengths)
