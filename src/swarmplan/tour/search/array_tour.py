"""The array tour with position index that the neighbour-list search works on (numba).

A cyclic tour is an int64 array ``tour`` (open tours: with the dummy node ``n`` on a fixed edge
to ``first``) and its inverse ``pos`` (``tour[pos[c]] == c``). This module holds the compiled
primitives of :mod:`swarmplan.tour.search.neighbour_search`:

* the search's distance (:func:`_dist`: 0 to the dummy, blocked pairs capped at ``big``) and
  the fixed edge test (:func:`_fixed`);
* navigation: successor, predecessor, a step either way, and whether a target lies on a path;
* the 2-opt move (:func:`_swap2`, reversing the shorter side of the cycle), logged so that a
  chain of moves can be undone (:func:`_undo`). Or-opt, 3-opt and Lin–Kernighan moves are all
  applied as sequences of such swaps.

Numba's cache checks only the file a jitted function is defined in, so the functions compiled
with these inlined or linked in (:mod:`swarmplan.tour.search.three_opt`,
:mod:`swarmplan.tour.search.dont_look`) keep a stale cached copy after an edit here: delete
``src/swarmplan/tour/search/__pycache__`` (or touch those modules) when changing this file.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def _dist(d, i, j, n, big):
    """The search's length of (i, j) [m]: 0 to the dummy (index >= n), at most ``big``."""
    if i >= n or j >= n:
        return 0.0
    x = d[i, j]
    return x if x < big else big


@njit(cache=True, inline="always")
def _fixed(x, y, fa, fb):
    """Whether (x, y) is the fixed edge (fa, fb) that no move may remove (open tours)."""
    return (x == fa and y == fb) or (x == fb and y == fa)


@njit(cache=True, inline="always")
def _succ(tour, pos, c, size):
    """The target after ``c`` on the cyclic tour."""
    return tour[(pos[c] + 1) % size]


@njit(cache=True, inline="always")
def _pred(tour, pos, c, size):
    """The target before ``c`` on the cyclic tour."""
    return tour[(pos[c] - 1 + size) % size]


@njit(cache=True)
def _reverse_path(tour, pos, b, c, size):
    """Reverse the path b → … → c (successor direction), or its complement if that is shorter."""
    i = pos[b]
    j = pos[c]
    length = (j - i) % size + 1
    if 2 * length > size:
        i, j = (j + 1) % size, (i - 1 + size) % size
        length = size - length
    for _ in range(length // 2):
        x = tour[i]
        y = tour[j]
        tour[i] = y
        pos[y] = i
        tour[j] = x
        pos[x] = j
        i = (i + 1) % size
        j = (j - 1 + size) % size


@njit(cache=True)
def _swap2(tour, pos, a, b, c, e, size, log, nlog):
    """Remove edges (a, b) and (c, e), add (a, c) and (b, e) (a 2-opt move, either orientation).

    Requires ``succ(a) = b, succ(c) = e`` or, in the mirrored orientation, ``succ(b) = a,
    succ(e) = c``. The move is appended to ``log`` (``nlog[0]`` entries) so it can be undone.
    """
    if _succ(tour, pos, a, size) == b:
        _reverse_path(tour, pos, b, c, size)
    else:
        _reverse_path(tour, pos, a, e, size)
    k = nlog[0]
    if k < log.shape[0]:
        log[k, 0], log[k, 1], log[k, 2], log[k, 3] = a, b, c, e
        nlog[0] = k + 1


@njit(cache=True)
def _undo(tour, pos, size, log, nlog, keep):
    """Undo the logged moves after the first ``keep`` (newest first)."""
    for k in range(nlog[0] - 1, keep - 1, -1):
        a, b, c, e = log[k, 0], log[k, 1], log[k, 2], log[k, 3]
        if _succ(tour, pos, a, size) == c:  # swap2(a, c, b, e) without logging
            _reverse_path(tour, pos, c, b, size)
        else:
            _reverse_path(tour, pos, a, e, size)
    nlog[0] = keep


@njit(cache=True, inline="always")
def _step(tour, pos, c, size, forward):
    """The neighbour of ``c`` after it (``forward``) or before it."""
    return _succ(tour, pos, c, size) if forward else _pred(tour, pos, c, size)


@njit(cache=True, inline="always")
def _between(pos, a, b, c, size, forward):
    """Whether b lies on the path a → … → c in the given direction (ends included)."""
    if not forward:
        a, c = c, a
    return (pos[b] - pos[a]) % size <= (pos[c] - pos[a]) % size
