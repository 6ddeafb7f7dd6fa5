"""Selection: the least-movement choice of configurations against brute force, and greedy.

The edge book is a hand-made stand-in with the interface ``select``/``greedy`` use (the sets, the
start, each edge's kind, line bounds, and the line / free / reconfigure motions), whose motions
exist or not by table. The reference enumerates every choice of configurations (arrival and
departure at every target, and a closed tour's return) and prices it as the module docstring
says: Σ_j |Δq_j| over the counted joins, plus ``FREE_ON_LINE_RAD`` for a free motion on a line
edge.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

from swarmplan.planner.selection import FREE_ON_LINE_RAD, START, Selection, greedy, select


@dataclass(frozen=True)
class StubMotion:
    waypoints: np.ndarray

    @property
    def joint_path_length(self) -> float:
        # a motion's joint path is longer than the movement between its ends: make it differ
        return 1.5 * float(np.abs(self.waypoints[-1] - self.waypoints[0]).sum())

    def reversed(self) -> StubMotion:
        return StubMotion(self.waypoints[::-1].copy())


class StubBook:
    """Configurations per target, each edge's kind, and which motions exist (by table)."""

    def __init__(self, start, sets, kinds, line_ok, line_bound, free_ok, start_ok, reconf_ok):
        self.world = SimpleNamespace(start=np.asarray(start, dtype=float))
        self.sets = {t: SimpleNamespace(configurations=np.asarray(Q)) for t, Q in sets.items()}
        self.kinds = kinds  # (i, j) with i < j -> "line" | "free" | "blocked"
        self.line_ok = line_ok  # (i, j) -> bool (|S_i|, |S_j|)
        self.line_bound = line_bound  # (i, j) -> bool (|S_i|, |S_j|): a candidate line exists
        self.free_ok = free_ok  # (i, j) -> bool (|S_i|, |S_j|)
        self.start_ok = start_ok  # t -> bool (|S_t|,): a free motion from the start
        self.reconf_ok = reconf_ok  # t -> bool (|S_t|, |S_t|)
        self.queries: list[tuple] = []
        self.shortened: list[tuple] = []

    def q(self, t, c):
        return self.world.start if t == START else self.sets[t].configurations[c]

    def _pair(self, i, j, a, b):
        return ((i, j), (a, b)) if i < j else ((j, i), (b, a))

    def judge(self, i, j):
        return SimpleNamespace(kind=self.kinds[(min(i, j), max(i, j))])

    def line_bounds(self, i, j):
        key = (min(i, j), max(i, j))
        n, m = len(self.sets[key[0]].configurations), len(self.sets[key[1]].configurations)
        bounds = np.full((n, m), np.inf)
        if self.kinds[key] == "line":
            bounds[self.line_bound[key]] = 0.0
        return bounds if i < j else bounds.T

    def _motion(self, i, a, j, b):
        return StubMotion(np.array([self.q(i, a), self.q(j, b)]))

    def line_motion(self, i, j, a, b):
        self.queries.append(("line", i, j, a, b))
        key, pair = self._pair(i, j, a, b)
        ok = self.kinds[key] == "line" and self.line_bound[key][pair] and self.line_ok[key][pair]
        return self._motion(i, a, j, b) if ok else None

    def free_motion(self, i, j, a, b, shortened=True):
        # the search asks whether a join exists; the chosen legs ask for their shortened path
        (self.shortened if shortened else self.queries).append(("free", i, j, a, b))
        if i == START:
            return self._motion(START, 0, j, b) if self.start_ok[j][b] else None
        key, pair = self._pair(i, j, a, b)
        return self._motion(i, a, j, b) if self.free_ok[key][pair] else None

    def reconfigure_motion(self, t, a, b):
        self.queries.append(("reconfigure", t, a, b))
        return self._motion(t, a, t, b) if self.reconf_ok[t][a, b] else None


def random_book(rng: np.random.Generator, n: int, nq: int = 3, p_ok: float = 0.85) -> StubBook:
    sizes = rng.integers(2, 4, n)
    sets = {t: rng.uniform(-2, 2, (int(sizes[t]), nq)) for t in range(n)}
    kinds, line_ok, line_bound, free_ok = {}, {}, {}, {}
    for i, j in itertools.combinations(range(n), 2):
        shape = (sizes[i], sizes[j])
        kinds[(i, j)] = str(
            rng.choice(["line", "line", "free", "blocked"], p=[0.35, 0.35, 0.25, 0.05])
        )
        line_bound[(i, j)] = rng.random(shape) < 0.8
        line_ok[(i, j)] = rng.random(shape) < p_ok
        free_ok[(i, j)] = rng.random(shape) < p_ok
    start_ok = {t: rng.random(sizes[t]) < p_ok for t in range(n)}
    reconf_ok = {}
    for t in range(n):
        ok = rng.random((sizes[t], sizes[t])) < p_ok
        reconf_ok[t] = ok | ok.T  # a self-motion runs both ways
    start = rng.uniform(-2, 2, nq)
    return StubBook(start, sets, kinds, line_ok, line_bound, free_ok, start_ok, reconf_ok)


def join(book: StubBook, u: tuple[int, int], v: tuple[int, int]) -> tuple[str, float] | None:
    """Reference: the kind and extra cost of joining stop ``u`` to ``v``, or None (no motion)."""
    (i, a), (j, b) = u, v
    if i == START:
        return ("free", 0.0) if book.start_ok[j][b] else None
    if j == START:
        return ("free", 0.0) if book.start_ok[i][a] else None
    if i == j:
        if a == b:
            return ("stay", 0.0)
        return ("reconfigure", 0.0) if book.reconf_ok[i][a, b] else None
    key, pair = book._pair(i, j, a, b)
    kind = book.kinds[key]
    if kind == "line":
        if book.line_bound[key][pair] and book.line_ok[key][pair]:
            return ("line", 0.0)
        return ("free", FREE_ON_LINE_RAD) if book.free_ok[key][pair] else None
    if kind == "free":
        return ("free", 0.0) if book.free_ok[key][pair] else None
    return None


def stops(order, arrivals, departures, closing, closed, back):
    out = [(START, 0)]
    for t, a, d in zip(order, arrivals, departures, strict=True):
        out += [(t, a), (t, d)]
    if closed and len(order) > 1:
        out += [(order[0], closing), (order[0], departures[0])]
    if back:
        out.append((START, 0))
    return out


def price(book, path, n, count):
    """Reference: (total with extras, counted movement, kinds) of a path of stops, or None."""
    total = movement = 0.0
    kinds = []
    for k, (u, v) in enumerate(itertools.pairwise(path)):
        found = join(book, u, v)
        if found is None:
            return None
        kind, extra = found
        counted = count == "all" or k < 2 * n
        move = float(np.abs(book.q(*u) - book.q(*v)).sum()) if counted else 0.0
        total += move + extra
        movement += move
        kinds.append(kind)
    return total, movement, kinds


def brute_force(book, order, closed, back, count):
    """Every choice of configurations, priced; the cheapest (or None when none is feasible)."""
    n = len(order)
    choices = [range(len(book.sets[t].configurations)) for t in order]
    closings = choices[0] if closed and n > 1 else [None]
    best = None
    for arrivals in itertools.product(*choices):
        for departures in itertools.product(*choices):
            for closing in closings:
                path = stops(order, arrivals, departures, closing, closed, back)
                priced = price(book, path, n, count)
                if priced is not None and (best is None or priced[0] < best[0]):
                    best = (*priced, arrivals, departures, path)
    return best


def total_of(selection: Selection, book: StubBook) -> float:
    """A selection's total with the extra cost of its free motions on line edges."""
    extra = sum(
        FREE_ON_LINE_RAD
        for leg in selection.legs
        if leg.kind == "free"
        and START not in (leg.start, leg.end)
        and book.kinds[(min(leg.start, leg.end), max(leg.start, leg.end))] == "line"
    )
    return selection.movement + extra


CASES = [
    (seed, n, closed, back, count)
    for seed, (n, closed, back, count) in enumerate(
        itertools.product([2, 3], [True, False], [False, True], ["visits", "all"])
    )
]


@pytest.mark.parametrize(("seed", "n", "closed", "back", "count"), CASES)
def test_select_is_the_least_movement_choice_of_all(seed, n, closed, back, count):
    book = random_book(np.random.default_rng(seed), n)
    order = [int(t) for t in np.random.default_rng(100 + seed).permutation(n)]
    rounds = []
    chosen = select(book, order, closed, back, count, rounds.append)
    reference = brute_force(book, order, closed, back, count)
    assert rounds == list(range(1, len(rounds) + 1)) and rounds
    if reference is None:
        assert chosen is None
        return
    total, movement, _, arrivals, departures, _ = reference
    assert chosen is not None
    assert total_of(chosen, book) == pytest.approx(total, abs=1e-9)
    assert chosen.movement == pytest.approx(movement, abs=1e-9)
    assert chosen.order == tuple(order)
    assert chosen.configs == arrivals and chosen.departures == departures  # a unique optimum
    # its own path, priced by the reference's rules, costs the least, with the legs' kinds
    closing = None
    if closed and n > 1:  # the return's arrival at the first target
        (back_leg,) = [g for g in chosen.legs if (g.start, g.end) == (order[-1], order[0])]
        closing = back_leg.end_config
    path = stops(order, chosen.configs, chosen.departures, closing, closed, back)
    priced_total, _, kinds = price(book, path, n, count)
    assert priced_total == pytest.approx(total, abs=1e-9)
    assert [leg.kind for leg in chosen.legs] == [k for k in kinds if k != "stay"]


@pytest.mark.parametrize("seed", range(6))
def test_legs_are_the_motions_of_the_chosen_path(seed):
    rng = np.random.default_rng(1000 + seed)
    book = random_book(rng, 3, p_ok=0.9)
    order = [0, 2, 1]
    chosen = select(book, order, True, True, "visits")
    if chosen is None:
        assert brute_force(book, order, True, True, "visits") is None
        return
    # the legs chain from the start through every target back to the start; a stay is no leg
    q = book.world.start
    for leg in chosen.legs:
        np.testing.assert_array_equal(leg.motion.waypoints[0], q)
        q = leg.motion.waypoints[-1]
        np.testing.assert_array_equal(q, book.q(leg.end, max(leg.end_config, 0)))
        assert leg.kind in ("line", "free", "reconfigure")
        assert (leg.kind == "reconfigure") == (leg.start == leg.end != START)
        assert join(book, (leg.start, max(leg.start_config, 0)), (leg.end, max(leg.end_config, 0)))
    np.testing.assert_array_equal(q, book.world.start)
    visited = [leg.end for leg in chosen.legs if leg.kind != "reconfigure"]
    assert visited == [*order, order[0], START]
    assert chosen.joint_path == pytest.approx(
        sum(leg.motion.joint_path_length for leg in chosen.legs)
    )
    # a leg arriving at a target reaches its chosen arrival; one leaving it, its departure
    for k, t in enumerate(order):
        arrive = next(leg for leg in chosen.legs if leg.end == t and leg.kind != "reconfigure")
        leave = next(leg for leg in chosen.legs if leg.start == t and leg.kind != "reconfigure")
        assert arrive.end_config == chosen.configs[k] and leave.start_config == chosen.departures[k]
    # only the chosen free legs are shortened (the search only asked whether joins exist)
    expected = set()
    for leg in chosen.legs:
        if leg.kind == "free":
            if START in (leg.start, leg.end):
                t, c = (
                    (leg.end, leg.end_config)
                    if leg.start == START
                    else (leg.start, leg.start_config)
                )
                expected.add(("free", START, t, 0, c))
            else:
                expected.add(("free", leg.start, leg.end, leg.start_config, leg.end_config))
    assert set(book.shortened) == expected


def three_in_a_row() -> StubBook:
    """Two targets on one joint: the start at 0, target 0 at {1, 3}, target 1 at {2, 10}."""
    sets = {0: np.array([[1.0], [3.0]]), 1: np.array([[2.0], [10.0]])}
    every = np.ones((2, 2), dtype=bool)
    return StubBook(
        [0.0],
        sets,
        {(0, 1): "line"},
        {(0, 1): every.copy()},
        {(0, 1): every.copy()},
        {(0, 1): every.copy()},
        {0: np.ones(2, dtype=bool), 1: np.ones(2, dtype=bool)},
        {0: every.copy(), 1: every.copy()},
    )


def test_an_open_tour_by_hand():
    book = three_in_a_row()
    chosen = select(book, [0, 1], False, False)
    # 0 -> 1 -> 2: |1 - 0| + |2 - 1| = 2, staying at each target
    assert (chosen.configs, chosen.departures, chosen.movement) == ((0, 0), (0, 0), 2.0)
    assert [leg.kind for leg in chosen.legs] == ["free", "line"]
    assert chosen.joint_path == pytest.approx(1.5 * 2.0)
    # no line 1 -> 2 and no self-motion at target 0: 0 -> 3 -> 2 (4) beats a free motion
    # 1 -> 2 (2, plus the extra cost of a free motion on a line edge)
    book.line_ok[(0, 1)][0, 0] = False
    book.reconf_ok[0][:] = False
    chosen = select(book, [0, 1], False, False)
    assert (chosen.configs, chosen.departures, chosen.movement) == ((1, 0), (1, 0), 4.0)
    assert [leg.kind for leg in chosen.legs] == ["free", "line"]
    # with no line at all, the free motion 1 -> 2 is the cheapest
    book.line_ok[(0, 1)][:] = False
    chosen = select(book, [0, 1], False, False)
    assert (chosen.configs, chosen.movement) == ((0, 0), 2.0)
    assert [leg.kind for leg in chosen.legs] == ["free", "free"]
    # with a self-motion at target 0 (1 -> 3) and a line 3 -> 2 again: 1 + 2 + 1 = 4 < 2 + 4π;
    # 0 -> 3 -> 2 is as short (4), so the path may do either; both end at 3 and move 4
    book.line_ok[(0, 1)][1, 0] = True
    book.reconf_ok[0][:] = True
    chosen = select(book, [0, 1], False, False)
    assert chosen.departures == (1, 0) and chosen.movement == pytest.approx(4.0)
    assert [leg.kind for leg in chosen.legs][-1] == "line"


def test_a_closed_tour_reconfigures_at_its_first_target_when_it_must():
    # one joint; the start at 0, target 0 at {1, 5}, target 1 at {2}, target 2 at {3}; the
    # return 2 -> 0 reaches only target 0's configuration 5
    sets = {0: np.array([[1.0], [5.0]]), 1: np.array([[2.0]]), 2: np.array([[3.0]])}
    kinds = {(0, 1): "line", (1, 2): "line", (0, 2): "line"}
    ok = {key: np.ones((len(sets[key[0]]), len(sets[key[1]])), dtype=bool) for key in kinds}
    ok[(0, 2)] = np.array([[False], [True]])
    every = {key: np.ones_like(v) for key, v in ok.items()}
    book = StubBook(
        [0.0],
        sets,
        kinds,
        {k: v.copy() for k, v in ok.items()},
        every,
        {k: v.copy() for k, v in ok.items()},
        {t: np.ones(len(Q), dtype=bool) for t, Q in sets.items()},
        {t: np.ones((len(Q), len(Q)), dtype=bool) for t, Q in sets.items()},
    )
    chosen = select(book, [0, 1, 2], True, False)
    # visits: 0 -> 1 -> 2 -> 3 moves 3; the return to 5 and the self-motion 5 -> 1 cost nothing
    assert (chosen.configs, chosen.departures, chosen.movement) == ((0, 0, 0), (0, 0, 0), 3.0)
    assert [leg.kind for leg in chosen.legs] == ["free", "line", "line", "line", "reconfigure"]
    last = chosen.legs[-1]
    assert (last.start, last.end, last.start_config, last.end_config) == (0, 0, 1, 0)
    # counting every motion, the return (2 + 4) makes visiting at 5 as dear: 3 + 6 = 9 vs
    # 5 + 3 + 1 + 2 (3 -> 5, then staying) = 11
    assert select(book, [0, 1, 2], True, False, "all").movement == pytest.approx(9.0)
    # without the self-motion, target 0 is visited at 5: 5 + 3 + 1 = 9
    book.reconf_ok[0][:] = False
    chosen = select(book, [0, 1, 2], True, False)
    assert (chosen.configs, chosen.movement) == ((1, 0, 0), 9.0)
    assert "reconfigure" not in [leg.kind for leg in chosen.legs]
    # and with no return at all there is no plan
    book.line_ok[(0, 2)][:] = book.free_ok[(0, 2)][:] = False
    assert select(book, [0, 1, 2], True, False) is None
    assert brute_force(book, [0, 1, 2], True, False, "visits") is None


def test_no_plan_when_the_start_reaches_no_configuration():
    book = three_in_a_row()
    book.start_ok[0][:] = False
    assert select(book, [0, 1], False, False) is None
    assert greedy(book, [0, 1], False, False) is None
    # the other order starts at target 1, which the start does reach
    assert select(book, [1, 0], False, False) is not None


def greedy_reference(book: StubBook, order, closed, back, count):
    """From the start, the cheapest join (as assumed before checking) that has a motion."""
    n = len(order)
    layers = [START]
    for t in order:
        layers += [t, t]
    repeat = None
    if closed and n > 1:
        layers += [order[0], order[0]]
        repeat = len(layers) - 1
    if back:
        layers.append(START)
    path = [0]
    for k, (i, j) in enumerate(itertools.pairwise(layers)):
        size = 1 if j == START else len(book.sets[j].configurations)
        candidates = [path[2]] if k + 1 == repeat else range(size)
        assumed = []
        for b in candidates:
            counted = count == "all" or k < 2 * n
            move = float(np.abs(book.q(i, path[-1]) - book.q(j, b)).sum()) if counted else 0.0
            extra = 0.0
            if START not in (i, j) and i != j:
                key, pair = book._pair(i, j, path[-1], b)
                if book.kinds[key] == "blocked":
                    continue
                if book.kinds[key] == "line" and not book.line_bound[key][pair]:
                    extra = FREE_ON_LINE_RAD
            assumed.append((move + extra, b))
        for _, b in sorted(assumed, key=lambda x: x[0]):
            if join(book, (i, path[-1]), (j, b)) is not None:
                path.append(b)
                break
        else:
            return None
    return path


@pytest.mark.parametrize("seed", range(8))
def test_greedy_takes_the_cheapest_next_join_and_select_is_no_worse(seed):
    rng = np.random.default_rng(2000 + seed)
    book = random_book(rng, 3, p_ok=0.85)
    order, closed = [0, 1, 2], bool(seed % 2)
    baseline = greedy(book, order, closed, False)
    path = greedy_reference(book, order, closed, False, "visits")
    if path is None:
        assert baseline is None
        return
    assert baseline is not None
    n = len(order)
    assert baseline.configs == tuple(path[1 : 1 + 2 * n : 2])
    assert baseline.departures == tuple(path[2 : 2 + 2 * n : 2])
    closing = path[2 * n + 1] if closed else None
    visited = stops(order, baseline.configs, baseline.departures, closing, closed, False)
    priced = price(book, visited, n, "visits")
    assert baseline.movement == pytest.approx(priced[1])
    best = select(book, order, closed, False)
    assert best is not None and total_of(best, book) <= total_of(baseline, book) + 1e-9


def test_the_search_checks_only_the_joins_it_uses():
    # every motion exists: the first shortest path is feasible, and only its joins are checked
    book = random_book(np.random.default_rng(5), 3, p_ok=1.0)
    book.kinds = dict.fromkeys(book.kinds, "line")
    book.line_bound = {key: np.ones_like(v) for key, v in book.line_bound.items()}
    rounds = []
    chosen = select(book, [0, 1, 2], False, False, "visits", rounds.append)
    assert rounds == [1, 2]  # one search, its joins checked; the second finds them all checked
    asked = [(q[0], q[1], q[1] if q[0] == "reconfigure" else q[2]) for q in book.queries]
    legs = [(leg.kind, leg.start, leg.end) for leg in chosen.legs]
    assert asked == legs
    # against every join of the layers (start, then arrival and departure at each target)
    sizes = [len(book.sets[t].configurations) for t in (0, 1, 2)]
    joins = sizes[0] + sum(k * (k - 1) for k in sizes) + sizes[0] * sizes[1] + sizes[1] * sizes[2]
    assert len(book.queries) <= 3 < joins
