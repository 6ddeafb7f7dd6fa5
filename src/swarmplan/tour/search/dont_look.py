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

The loop is :func:`_improve_tour`; each kind of move has its own search (:func:`_best_two_opt`,
:func:`_best_or_opt`, :func:`_best_three_opt`, :func:`_lk_chain`), which writes the best move so
far into one int64 array (``_MOVE_SIZE``) that :func:`_apply_move` applies. The helpers are
inlined into the loop (``inline="always"``): called as separate compiled functions they made
the search up to 16 % slower (1000 targets).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarmplan.tour.search.array_tour import _dist, _fixed, _pred, _step, _succ, _swap2, _undo
from swarmplan.tour.search.three_opt import _best3, _make3


@njit(cache=True)
def _push(queue, queued, head, count, c, n, size):
    """Queue target ``c`` unless it is queued already or the dummy; returns the new count."""
    if c < n and not queued[c]:
        queue[(head + count) % size] = c
        queued[c] = True
        return count + 1
    return count


_NO_MOVE = 0
_TWO_OPT_SUCC = 1  # 2-opt with t2 = succ(t1): swap2(t1, t2, t3, t4)
_TWO_OPT_PRED = 2  # 2-opt with t2 = pred(t1): the mirrored swap2(t2, t1, t4, t3)
_OR_OPT = 3
_THREE_OPT = 4
_LK_CHAIN = 5  # already applied by _lk_chain
_MOVE_SIZE = 8
"""A chosen move is an int64 array ``move`` of this size: ``move[0]`` its kind (the constants
above), ``move[1:7]`` its targets (2-opt: t1–t4; Or-opt: p, f, l, x, c, e; 3-opt: t1–t6) and
``move[7]`` the 3-opt case of :func:`~swarmplan.tour.search.three_opt._make3` or, for Or-opt,
1 when the segment goes in the same way round (three swaps instead of two)."""


@njit(cache=True, inline="always")
def _best_two_opt(d, tour, pos, nbr, cnt, n, fa, fb, big, size, t1, best, move):
    """The best 2-opt move from ``t1``: remove (t1, t2), (t3, t4); add (t1, t3), (t2, t4).

    Tries ``t2`` on both sides of ``t1`` and ``t3`` among ``t1``'s candidates, nearest first,
    while (t1, t3) is shorter than (t1, t2). Writes a move that gains more than ``best`` [m]
    into ``move`` and returns the best gain [m] (``best`` when none does).
    """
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
                move[0] = _TWO_OPT_SUCC + direction
                move[1], move[2], move[3], move[4] = t1, t2, t3, t4
    return best


@njit(cache=True, inline="always")
def _best_or_opt(d, tour, pos, nbr, cnt, n, fa, fb, big, size, t1, best, seg, move):
    """The best Or-opt move from ``t1``: a segment of 1–3 targets with ``t1`` at one end, moved.

    The segment f..l between its tour neighbours p and x goes between c (a candidate of ``t1``,
    nearer than what removing the segment saves) and its tour neighbour e, either way round.
    ``seg`` is scratch space of 3 targets. Writes a move that gains more than ``best`` [m] into
    ``move`` (normalised so that e = succ(c)) and returns the best gain [m].
    """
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
                if c in (p, x) or _in_segment(seg, length, c):
                    continue
                for side in range(2):
                    e = _succ(tour, pos, c, size) if side == 0 else _pred(tour, pos, c, size)
                    if e in (p, x) or _fixed(c, e, fa, fb) or _in_segment(seg, length, e):
                        continue
                    added = dtc + _dist(d, other, e, n, big) - _dist(d, c, e, n, big)
                    gain = saved - added
                    if gain > best:
                        best = gain
                        move[0] = _OR_OPT
                        move[1], move[2], move[3], move[4] = p, f, last, x
                        if side == 0:  # record which end meets c
                            move[5], move[6], end_c = c, e, t1
                        else:
                            move[5], move[6], end_c = e, c, other
                        move[7] = 1 if end_c == f and length > 1 else 0
    return best


@njit(cache=True, inline="always")
def _in_segment(seg, length, c):
    """Whether ``c`` is one of the ``length`` targets of ``seg``."""
    inside = False
    for h in range(length):
        inside = inside or seg[h] == c
    return inside


@njit(cache=True, inline="always")
def _best_three_opt(
    d, tour, pos, nbr, cnt, lens, n, fa, fb, big, size, t1, best, tabu, open0, g40, move
):
    """The best sequential 3-opt move from ``t1`` (LKH's ``Best3OptMove``, both sides).

    Removes (t1, t2), adds (t2, t3), removes (t3, t4), adds (t4, t5), removes (t5, t6), adds
    (t6, t1), each partial gain positive. Writes a move that gains more than ``best`` [m] into
    ``move`` and returns the best gain [m]. Per side, the best move that could still be
    continued goes to ``open0`` (t2, its case and t3–t6; case 0: none) and its gain before
    closing to ``g40`` [m]: the first step of a Lin–Kernighan chain (:func:`_lk_chain`).
    """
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
            move[0] = _THREE_OPT
            move[1], move[2], move[3], move[4], move[5], move[6] = t1, t2, r[2], r[3], r[4], r[5]
            move[7] = r[1]
        g40[direction] = r[6]  # kept: the chain's first step from (t1, t2)
        open0[direction, 0], open0[direction, 1] = t2, r[7]
        open0[direction, 2], open0[direction, 3] = r[8], r[9]
        open0[direction, 4], open0[direction, 5] = r[10], r[11]
    return best


@njit(cache=True, inline="always")
def _apply_move(tour, pos, size, move, log, nlog):
    """Apply the 2-opt, Or-opt or 3-opt ``move`` as logged swaps (``log``, ``nlog``)."""
    kind = move[0]
    if kind == _TWO_OPT_SUCC:
        _swap2(tour, pos, move[1], move[2], move[3], move[4], size, log, nlog)
    elif kind == _TWO_OPT_PRED:
        _swap2(tour, pos, move[2], move[1], move[4], move[3], size, log, nlog)
    elif kind == _THREE_OPT:
        _make3(
            tour, pos, size, move[7], move[1], move[2], move[3], move[4], move[5], move[6],
            log, nlog,
        )  # fmt: skip
    elif kind == _OR_OPT:
        p, f, last, x, c, e = move[1], move[2], move[3], move[4], move[5], move[6]
        _swap2(tour, pos, p, f, c, e, size, log, nlog)  # p c … x l … f e
        _swap2(tour, pos, p, c, x, last, size, log, nlog)  # p x … c l … f e
        if move[7]:
            _swap2(tour, pos, c, last, f, e, size, log, nlog)  # p x … c f … l e


@njit(cache=True, inline="always")
def _lk_chain(
    d, tour, pos, nbr, cnt, lens, n, fa, fb, big, size, t1, eps, depth, tabu, open0, g40,
    best, move, log, nlog,
):  # fmt: skip
    """A Lin–Kernighan chain of up to ``depth`` 3-opt moves from ``t1``, kept only if it gains.

    Its first step is the continuable 3-opt move of :func:`_best_three_opt` (``open0``, ``g40``)
    on each side in turn; each further step is the best 3-opt move from the chain's open end,
    never removing an edge the chain added (``tabu``). When a step closes with a gain above
    ``eps`` [m] the chain stays applied, ``move[0]`` becomes ``_LK_CHAIN`` and the gain [m] is
    returned; otherwise the chain is undone and ``best`` returned.
    """
    for direction in range(2):
        if open0[direction, 1] == 0:
            continue
        first = open0[direction]  # the chain's first step: t2, case, t3–t6
        t2, case, g4 = first[0], first[1], g40[direction]
        u3, u4, u5, u6 = first[2], first[3], first[4], first[5]
        ntabu = 0
        for _level in range(1, depth):
            _make3(tour, pos, size, case, t1, t2, u3, u4, u5, u6, log, nlog)
            if ntabu + 2 <= tabu.shape[0]:
                tabu[ntabu, 0], tabu[ntabu, 1] = t2, u3
                tabu[ntabu + 1, 0], tabu[ntabu + 1, 1] = u4, u5
                ntabu += 2
            t2 = u6
            r = _best3(d, tour, pos, nbr, cnt, lens, n, fa, fb, big, t1, t2, g4, tabu, ntabu)
            if r[1] > 0 and r[0] > eps:
                _make3(tour, pos, size, r[1], t1, t2, r[2], r[3], r[4], r[5], log, nlog)
                move[0] = _LK_CHAIN
                return r[0]
            if r[7] == 0:
                break
            g4, case, u3, u4, u5, u6 = r[6], r[7], r[8], r[9], r[10], r[11]
        _undo(tour, pos, size, log, nlog, 0)
    return best


@njit(cache=True)
def _improve_tour(
    d, tour, nbr, cnt, lens, n, fa, fb, big, eps, max_moves, three_opt, depth, look, out
):
    """Improve one cyclic tour in place; ``out`` gets (moves applied, their summed gain [m]).

    Only targets with ``look[c]`` are queued at first. From each target taken from the queue
    the best 2-opt, Or-opt and (with ``three_opt``) 3-opt move that gains more than ``eps`` [m]
    is applied, else, with ``depth`` > 1, a Lin–Kernighan chain is tried; after a change the
    end points of every changed edge and the target are queued again.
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
    move = np.zeros(_MOVE_SIZE, dtype=np.int64)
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
        move[0] = _NO_MOVE
        best = _best_two_opt(d, tour, pos, nbr, cnt, n, fa, fb, big, size, t1, eps, move)
        best = _best_or_opt(d, tour, pos, nbr, cnt, n, fa, fb, big, size, t1, best, seg, move)
        if three_opt:
            best = _best_three_opt(
                d, tour, pos, nbr, cnt, lens, n, fa, fb, big, size, t1, best, tabu, open0, g40,
                move,
            )  # fmt: skip
        nlog[0] = 0
        if move[0] != _NO_MOVE:
            _apply_move(tour, pos, size, move, log, nlog)
        elif depth > 1:
            best = _lk_chain(
                d, tour, pos, nbr, cnt, lens, n, fa, fb, big, size, t1, eps, depth, tabu, open0,
                g40, best, move, log, nlog,
            )  # fmt: skip
        if move[0] == _NO_MOVE:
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
    """:func:`_improve_tour` on each row of ``tours`` (m, size) with its ``look`` and ``out`` rows.

    Args:
        d: The problem's lengths (n, n) [m], ``inf`` when blocked.
        tours: Cyclic tours, int64 (m, size), size n or n + 1 (the dummy); improved in place.
        nbr: Candidate lists (n, k), int64.
        cnt: Valid entries of each list (n,).
        lens: The candidates' pair lengths (n, k) [m].
        n: Number of targets (index n is the open tour's dummy).
        fa: One end of the fixed edge (−1: none).
        fb: Its other end.
        big: The search's length of a blocked pair [m].
        eps: The smallest gain a move must exceed [m].
        max_moves: Cap on the moves per tour.
        three_opt: Also try sequential 3-opt moves.
        depth: Longest Lin–Kernighan chain of 3-opt moves (<= 1: none).
        look: (m, n) booleans: the targets queued at first.
        out: (m, 2) floats: receives each tour's moves and summed gain [m].
    """
    for t in range(tours.shape[0]):
        _improve_tour(
            d, tours[t], nbr, cnt, lens, n, fa, fb, big, eps, max_moves, three_opt, depth,
            look[t], out[t],
        )  # fmt: skip
