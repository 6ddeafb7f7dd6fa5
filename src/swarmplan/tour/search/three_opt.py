"""Sequential 3-opt moves for the neighbour-list search, and their Lin–Kernighan chains (numba).

LKH's ``Best3OptMove`` (:func:`_best3`: the best sequential 3-opt move from a removed edge,
new edges from the candidate lists, every partial gain positive, no tabu edge removed) and
``Make3OptMove`` (:func:`_make3`: that move applied as two or three of LKH's ``Flip``,
:func:`_flip`, each a logged 2-opt swap of :mod:`swarmplan.tour.search.array_tour`). The tabu
list holds the edges a Lin–Kernighan chain has added, which the chain may not remove again; the
chain itself is driven by :mod:`swarmplan.tour.search.dont_look`.

Numba's cache checks only the file a jitted function is defined in: after an edit here, delete
``src/swarmplan/tour/search/__pycache__`` (or touch :mod:`swarmplan.tour.search.dont_look`),
whose cached search would otherwise keep the old code.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarmplan.tour.search.array_tour import _between, _dist, _fixed, _pred, _step, _succ, _swap2


@njit(cache=True)
def _flip(tour, pos, t1, t2, t3, size, log, nlog):
    """LKH's ``Flip(t1, t2, t3)``: replace (t1, t2), (t4, t3) by (t2, t3), (t4, t1).

    ``t2`` is a tour neighbour of ``t1``; ``t4`` is the neighbour of ``t3`` on the side the
    orientation of (t1, t2) determines. Nothing happens when ``t3`` is next to ``t2``.
    """
    if t3 == _succ(tour, pos, t2, size) or t3 == _pred(tour, pos, t2, size):
        return
    if _succ(tour, pos, t1, size) == t2:
        t4 = _pred(tour, pos, t3, size)
    else:
        t4 = _succ(tour, pos, t3, size)
    _swap2(tour, pos, t1, t2, t4, t3, size, log, nlog)


@njit(cache=True)
def _make3(tour, pos, size, case, t1, t2, t3, t4, t5, t6, log, nlog):
    """LKH's ``Make3OptMove``: the 3-opt move of :func:`_best3` as two or three flips."""
    if case <= 2:
        _flip(tour, pos, t1, t2, t3, size, log, nlog)
        _flip(tour, pos, t6, t5, t4, size, log, nlog)
    elif case == 5:
        _flip(tour, pos, t1, t2, t4, size, log, nlog)
        _flip(tour, pos, t6, t5, t4, size, log, nlog)
        _flip(tour, pos, t6, t2, t3, size, log, nlog)
    else:
        _flip(tour, pos, t3, t4, t5, size, log, nlog)
        _flip(tour, pos, t1, t2, t3, size, log, nlog)


@njit(cache=True, inline="always")
def _is_tabu(x, y, tabu, ntabu):
    """Whether (x, y), either way round, is among the first ``ntabu`` edges of ``tabu``."""
    for k in range(ntabu):
        if (tabu[k, 0] == x and tabu[k, 1] == y) or (tabu[k, 0] == y and tabu[k, 1] == x):
            return True
    return False


@njit(cache=True)
def _best3(d, tour, pos, nbr, cnt, lens, n, fa, fb, big, t1, t2, g0, tabu, ntabu):
    """Best sequential 3-opt move from the removed edge (t1, t2) (LKH's ``Best3OptMove``).

    Removes (t1, t2), (t3, t4), (t5, t6), adds (t2, t3), (t4, t5), (t6, t1); every partial
    gain (starting from ``g0``) stays positive; no edge in ``tabu`` is removed.

    Returns:
        ``(gain, case, t3, t4, t5, t6, g4, case4, u3, u4, u5, u6)``: the closing move with the
        largest total gain, and the move with the largest gain before closing (``g4``) that
        could still be continued (``g4`` above the cheapest candidate edge of ``u6``); ``case``
        is 0 when there is none.
    """
    size = len(tour)
    fw = _succ(tour, pos, t1, size) == t2
    best = -np.inf
    bc = b3 = b4 = b5 = b6 = 0
    best4 = 0.0
    oc = o3 = o4 = o5 = o6 = 0
    for s3 in range(cnt[t2]):
        t3 = nbr[t2, s3]
        g1 = g0 - _dist(d, t2, t3, n, big)
        if g1 <= 0.0:
            break
        if t3 == _succ(tour, pos, t2, size) or t3 == _pred(tour, pos, t2, size):
            continue
        for x4 in range(1, 3):
            t4 = _step(tour, pos, t3, size, not fw if x4 == 1 else fw)
            if t4 >= n or _fixed(t3, t4, fa, fb) or _is_tabu(t3, t4, tabu, ntabu):
                continue
            g2 = g1 + _dist(d, t3, t4, n, big)
            for s5 in range(cnt[t4]):
                t5 = nbr[t4, s5]
                g3 = g2 - _dist(d, t4, t5, n, big)
                if g3 <= 0.0:
                    break
                if t5 == t1 or t5 == _succ(tour, pos, t4, size) or t5 == _pred(tour, pos, t4, size):
                    continue
                if x4 == 2 and not _between(pos, t2, t5, t3, size, fw):
                    continue
                for x6 in range(1, x4 + 1):
                    if x4 == 1:
                        case = 1 if _between(pos, t2, t5, t4, size, fw) else 2
                        t6 = _step(tour, pos, t5, size, fw if case == 1 else not fw)
                    else:
                        case = 4 + x6
                        t6 = _step(tour, pos, t5, size, fw if x6 == 1 else not fw)
                    if t6 == t1 or _fixed(t5, t6, fa, fb) or _is_tabu(t5, t6, tabu, ntabu):
                        continue
                    g4 = g3 + _dist(d, t5, t6, n, big)
                    gain = g4 - _dist(d, t6, t1, n, big)
                    if gain > best:
                        best = gain
                        bc, b3, b4, b5, b6 = case, t3, t4, t5, t6
                    if t6 < n and cnt[t6] > 0 and g4 > lens[t6, 0] and g4 > best4:
                        best4 = g4
                        oc, o3, o4, o5, o6 = case, t3, t4, t5, t6
    return best, bc, b3, b4, b5, b6, best4, oc, o3, o4, o5, o6
