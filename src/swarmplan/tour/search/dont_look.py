"""The compiled neighbour-list search loop: a don't-look-bits queue of targets (numba).

For each target ``t1`` taken from the queue, every move from it is evaluated: 2-opt (remove
``t1``'s edge on either side, the new edge from ``t1`` to a candidate shorter than the removed
one), Or-opt (a segment of 1–3 targets with ``t1`` at one end moved between two other
neighbours, either way round) and, with ``three_opt``, sequential 3-opt
(:func:`~swarmplan.tour.search.three_opt._best3`). The best of them that gains more than
``eps`` is applied; when none does and ``depth`` > 1, a Lin–Kernighan chain of 3-opt moves is
tried and undone unless it ends with a gain. After an applied move the end points of every
changed edge and ``t1`` are queued again; a target whose moves all fail leaves the queue. The
entry point and the design (neighbour lists, the open tour's dummy, blocked pairs at ``big``)
are in :mod:`swarmplan.tour.search.neighbour_search`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarmplan.tour.search.array_tour import _dist, _fixed, _pred, _step, _succ, _swap2, _undo
from swarmplan.tour.search.three_opt import _best3, _make3


@njit(cache=True)
def _push(queue, queued, head, count, c, n, size):
    if c < n and not queued[c]:
        queue[(head + count) % size] = c
        queued[c] = True
        return count + 1
    return count


@njit(cache=True)
def _improve_tour(
    d, tour, nbr, cnt, lens, n, fa, fb, big, eps, max_moves, three_opt, depth, look, out
):
    """Improve one cyclic tour in place; ``out`` gets (moves applied, their summed gain [m]).

    Only targets with ``look[c]`` are queued at first.
    """
    size = len(tour)
    pos = np.empty(size, dtype=np.int64)
    for i in range(size):
        pos[tour[i]] = i
    queue = np.empty(size, dtype=np.int64)
    queued = np.zeros(size, dtype=np.bool_)
    head = 0
    count = 0
    for i in range(size):
        if tour[i] < n and look[tour[i]]:
            count = _push(queue, queued, head, count, tour[i], n, size)
    open0 = np.zeros((2, 6), dtype=np.int64)
    g40 = np.zeros(2)
    seg = np.empty(3, dtype=np.int64)
    log = np.empty((3 * max(depth, 1) + 3, 4), dtype=np.int64)
    nlog = np.zeros(1, dtype=np.int64)
    tabu = np.empty((2 * max(depth, 1), 2), dtype=np.int64)
    moves = 0
    gained = 0.0
    while count > 0 and moves < max_moves:
        t1 = queue[head]
        head = (head + 1) % size
        count -= 1
        queued[t1] = False
        best = eps
        kind = 0
        m1 = m2 = m3 = m4 = m5 = m6 = -1
        straight = False
        three_case = 0
        # -- 2-opt: remove (t1, t2), (t3, t4); add (t1, t3), (t2, t4) -------------------------
        for direction in range(2):
            t2 = _succ(tour, pos, t1, size) if direction == 0 else _pred(tour, pos, t1, size)
            if _fixed(t1, t2, fa, fb):
                continue
            d12 = _dist(d, t1, t2, n, big)
            for s in range(cnt[t1]):
                t3 = nbr[t1, s]
                d13 = _dist(d, t1, t3, n, big)
                if d13 >= d12 and t2 < n:  # (t1, dummy) costs 0 but is no bound: try all
                    break
                t4 = _succ(tour, pos, t3, size) if direction == 0 else _pred(tour, pos, t3, size)
                if t3 == t2 or t4 == t1 or _fixed(t3, t4, fa, fb):
                    continue
                gain = d12 - d13 + _dist(d, t3, t4, n, big) - _dist(d, t2, t4, n, big)
                if gain > best:
                    best = gain
                    kind = 1 + direction
                    m1, m2, m3, m4 = t1, t2, t3, t4
        # -- Or-opt: the segment f..l (1-3 targets, one end t1) moves between c and e ----------
        for length in range(1, 4):
            if size < length + 4:
                break
            for direction in range(2 if length > 1 else 1):
                seg[0] = t1
                ok = t1 < n
                for h in range(1, length):
                    if direction == 0:
                        seg[h] = _succ(tour, pos, seg[h - 1], size)
                    else:
                        seg[h] = _pred(tour, pos, seg[h - 1], size)
                    ok = ok and seg[h] < n
                if not ok:
                    continue
                f = seg[0] if direction == 0 else seg[length - 1]
                last = seg[length - 1] if direction == 0 else seg[0]
                other = seg[length - 1]  # the end opposite t1
                p = _pred(tour, pos, f, size)
                x = _succ(tour, pos, last, size)
                if _fixed(p, f, fa, fb) or _fixed(last, x, fa, fb):
                    continue
                saved = _dist(d, p, f, n, big) + _dist(d, last, x, n, big) - _dist(d, p, x, n, big)
                for s in range(cnt[t1]):
                    c = nbr[t1, s]
                    dtc = _dist(d, t1, c, n, big)
                    if dtc >= saved:
                        break
                    if c in (p, x):
                        continue
                    inside = False
                    for h in range(length):
                        inside = inside or seg[h] == c
                    if inside:
                        continue
                    for side in range(2):
                        e = _succ(tour, pos, c, size) if side == 0 else _pred(tour, pos, c, size)
                        if e in (p, x) or _fixed(c, e, fa, fb):
                            continue
                        inside = False
                        for h in range(length):
                            inside = inside or seg[h] == e
                        if inside:
                            continue
                        added = dtc + _dist(d, other, e, n, big) - _dist(d, c, e, n, big)
                        gain = saved - added
                        if gain > best:
                            best = gain
                            kind = 3
                            # normalise so that e = succ(c); record which end meets c
                            if side == 0:
                                m5, m6, end_c = c, e, t1
                            else:
                                m5, m6, end_c = e, c, other
                            m1, m2, m3, m4 = p, f, last, x
                            straight = end_c == f and length > 1
        # -- 3-opt, sequential (LKH's Best3OptMove): remove (t1,t2), add (t2,t3), remove (t3,t4),
        #    add (t4,t5), remove (t5,t6), add (t6,t1), each partial gain positive -------------
        if three_opt:
            for direction in range(2):
                open0[direction, 1] = 0
                t2 = _step(tour, pos, t1, size, direction == 0)
                if t2 >= n or _fixed(t1, t2, fa, fb):
                    continue
                r = _best3(
                    d, tour, pos, nbr, cnt, lens, n, fa, fb, big, t1, t2,
                    _dist(d, t1, t2, n, big), tabu, 0,
                )  # fmt: skip
                if r[1] > 0 and r[0] > best:
                    best = r[0]
                    kind = 4
                    m1, m2, m3, m4, m5, m6 = t1, t2, r[2], r[3], r[4], r[5]
                    three_case = r[1]
                g40[direction] = r[6]  # kept: the chain's first step from (t1, t2)
                open0[direction, 0], open0[direction, 1] = t2, r[7]
                open0[direction, 2], open0[direction, 3] = r[8], r[9]
                open0[direction, 4], open0[direction, 5] = r[10], r[11]
        nlog[0] = 0
        if kind == 1:
            _swap2(tour, pos, m1, m2, m3, m4, size, log, nlog)
        elif kind == 2:
            _swap2(tour, pos, m2, m1, m4, m3, size, log, nlog)
        elif kind == 4:
            _make3(tour, pos, size, three_case, m1, m2, m3, m4, m5, m6, log, nlog)
        elif kind == 3:
            p, f, last, x, c, e = m1, m2, m3, m4, m5, m6
            _swap2(tour, pos, p, f, c, e, size, log, nlog)  # p c … x l … f e
            _swap2(tour, pos, p, c, x, last, size, log, nlog)  # p x … c l … f e
            if straight:
                _swap2(tour, pos, c, last, f, e, size, log, nlog)  # p x … c f … l e
        elif depth > 1:  # -- Lin–Kernighan: a chain of 3-opt moves, undone
            for direction in range(2):  # unless it gains; its first step is the 3-opt above
                if open0[direction, 1] == 0:
                    continue
                t2 = open0[direction, 0]
                g4, case, u3, u4 = (
                    g40[direction],
                    open0[direction, 1],
                    open0[direction, 2],
                    open0[direction, 3],
                )
                u5, u6 = open0[direction, 4], open0[direction, 5]
                ntabu = 0
                for _level in range(1, depth):
                    _make3(tour, pos, size, case, t1, t2, u3, u4, u5, u6, log, nlog)
                    if ntabu + 2 <= tabu.shape[0]:
                        tabu[ntabu, 0], tabu[ntabu, 1] = t2, u3
                        tabu[ntabu + 1, 0], tabu[ntabu + 1, 1] = u4, u5
                        ntabu += 2
                    t2 = u6
                    r = _best3(
                        d, tour, pos, nbr, cnt, lens, n, fa, fb, big, t1, t2, g4, tabu, ntabu
                    )
                    if r[1] > 0 and r[0] > eps:
                        _make3(tour, pos, size, r[1], t1, t2, r[2], r[3], r[4], r[5], log, nlog)
                        best = r[0]
                        kind = 5
                        break
                    if r[7] == 0:
                        break
                    g4, case, u3, u4, u5, u6 = r[6], r[7], r[8], r[9], r[10], r[11]
                if kind == 5:
                    break
                _undo(tour, pos, size, log, nlog, 0)
        if kind == 0:
            continue
        moves += 1
        gained += best
        for k in range(nlog[0]):  # queue the end points of every changed edge
            for h in range(4):
                count = _push(queue, queued, head, count, log[k, h], n, size)
        count = _push(queue, queued, head, count, t1, n, size)
    out[0] = moves
    out[1] = gained


@njit(cache=True)
def _improve_tours(
    d, tours, nbr, cnt, lens, n, fa, fb, big, eps, max_moves, three_opt, depth, look, out
):
    for t in range(tours.shape[0]):
        _improve_tour(
            d, tours[t], nbr, cnt, lens, n, fa, fb, big, eps, max_moves, three_opt, depth,
            look[t], out[t],
        )  # fmt: skip
