"""2-opt and Or-opt with neighbour lists and don't-look bits, compiled with numba.

The numpy local search (:mod:`swarmplan.tour.local_search`) evaluates every move of a tour at
once, O(n²) per applied move: exact best-improvement, fast below ~50 targets, hopeless at 1000.
This one is the classic scalable form:

* **Neighbour lists.** From a target ``t1``, only moves whose new edge joins ``t1`` to one of
  its candidates (:mod:`swarmplan.tour.neighbours`, the k nearest unblocked targets) are tried;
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
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarmplan.tour.neighbours import CandidateLists
from swarmplan.tour.problem import TourProblem


@njit(cache=True, inline="always")
def _dist(d, i, j, n, big):
    if i >= n or j >= n:
        return 0.0
    x = d[i, j]
    return x if x < big else big


@njit(cache=True, inline="always")
def _fixed(x, y, fa, fb):
    return (x == fa and y == fb) or (x == fb and y == fa)


@njit(cache=True, inline="always")
def _succ(tour, pos, c, size):
    return tour[(pos[c] + 1) % size]


@njit(cache=True, inline="always")
def _pred(tour, pos, c, size):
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
    for k in range(ntabu):
        if (tabu[k, 0] == x and tabu[k, 1] == y) or (tabu[k, 0] == y and tabu[k, 1] == x):
            return True
    return False


@njit(cache=True, inline="always")
def _step(tour, pos, c, size, forward):
    return _succ(tour, pos, c, size) if forward else _pred(tour, pos, c, size)


@njit(cache=True, inline="always")
def _between(pos, a, b, c, size, forward):
    """Whether b lies on the path a → … → c in the given direction (ends included)."""
    if not forward:
        a, c = c, a
    return (pos[b] - pos[a]) % size <= (pos[c] - pos[a]) % size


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
        lists: Candidate lists of the problem (:func:`~swarmplan.tour.neighbours.
            candidate_lists`).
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
