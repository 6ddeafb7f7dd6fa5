"""MACO's candidate-list path: lists, compiled construction and local search, results at scale."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from swarmplan.errors import InfeasibleError
from swarmplan.planner.world import tour_problem
from swarmplan.scene import load_scene
from swarmplan.tour import (
    MacoSettings,
    TourProblem,
    nearest_neighbour,
    solve_exact,
    solve_maco,
    solve_two_opt,
)
from swarmplan.tour.colony.candidate_acs import construct, edge_slots
from swarmplan.tour.colony.dense_colony import _DenseColony
from swarmplan.tour.colony.maco import REFERENCE_MIN_N, _colony
from swarmplan.tour.search.neighbour_search import changed_targets, neighbour_two_opt, search_scale
from swarmplan.tour.search.neighbours import candidate_lists
from tests.helpers import SCENES

BEST_KNOWN = {"pillars24": 2.8309229594098837, "forest30": 2.911932240396004}
"""Best known tours [m]: LKH-3 (5 seeds x 20 runs) and 5 long MACO runs agree on them."""


def candidate_settings(**overrides) -> MacoSettings:
    """The tuned preset forced onto the candidate-list path, whatever the size."""
    return replace(MacoSettings.preset("tuned"), candidates_min_n=0, **overrides)


@pytest.fixture(scope="module")
def scenes():
    return {n: tour_problem(load_scene(SCENES / f"{n}.toml")) for n in BEST_KNOWN}


@pytest.fixture(scope="module")
def paper_problem(paper_scene):
    return tour_problem(paper_scene)


def random_problem(seed: int, n: int, share: float = 0.2, closed: bool = True) -> TourProblem:
    rng = np.random.default_rng(seed)
    blocked = [p for p in itertools.combinations(range(n), 2) if rng.random() < share]
    first = int(rng.integers(n))
    return TourProblem.from_points(rng.random((n, 2)), blocked=blocked, closed=closed, first=first)


# -- candidate lists -----------------------------------------------------------------------------
def test_candidate_lists_are_the_nearest_unblocked():
    p = random_problem(0, 40, share=0.3)
    cl = candidate_lists(p, 8)
    d = p.lengths
    for a in range(p.n):
        row = cl.neighbours[a, : cl.count[a]]
        free = [j for j in np.argsort(d[a], kind="stable") if j != a and np.isfinite(d[a, j])]
        assert list(row) == free[:8]
        np.testing.assert_array_equal(cl.lengths[a, : cl.count[a]], d[a, row])
        for s, c in enumerate(row):
            r = cl.reverse[a, s]
            assert (r >= 0) == (a in cl.neighbours[c]) and (r < 0 or cl.neighbours[c, r] == a)
    # A target with fewer unblocked neighbours than k: padded with -1.
    star = TourProblem.from_points(
        np.random.default_rng(1).random((6, 2)), blocked=[(0, j) for j in range(2, 6)]
    )
    cl = candidate_lists(star, 4)
    assert cl.count[0] == 1 and list(cl.neighbours[0]) == [1, -1, -1, -1]
    assert candidate_lists(star, 50).k == 5


def test_edge_slots():
    p = random_problem(2, 30)
    cl = candidate_lists(p, 5)
    a, b = np.arange(30), np.roll(np.arange(30), -1)
    s_ab, s_ba = edge_slots(cl, a, b)
    for x, y, s1, s2 in zip(a, b, s_ab, s_ba, strict=True):
        assert (s1 >= 0) == (y in cl.neighbours[x]) and (s1 < 0 or cl.neighbours[x, s1] == y)
        assert (s2 >= 0) == (x in cl.neighbours[y]) and (s2 < 0 or cl.neighbours[y, s2] == x)


# -- compiled construction -----------------------------------------------------------------------
def test_construction_gives_permutations_on_candidates(paper_problem):
    p = paper_problem
    cl = candidate_lists(p, 6)
    m = 64
    rng = np.random.default_rng(0)
    tau = np.full((1, *cl.neighbours.shape), 1.0)
    with np.errstate(divide="ignore"):
        eta = np.exp(2.0 * -np.log(cl.lengths))
    orders = construct(
        p.lengths, cl, tau, eta, np.zeros(m, int), 0, 1.0, 0.0, 0.1, 0.5,
        rng.random((p.n, m)), rng.random((p.n, m)),
    )  # fmt: skip
    assert orders.shape == (m, p.n) and (orders[:, 0] == 0).all()
    assert (np.sort(orders, axis=1) == np.arange(p.n)).all()
    finite = p.finite
    for order in orders:  # a blocked pair only when stuck; a non-candidate only when all visited
        visited = {int(order[0])}
        for a, b in itertools.pairwise(order):
            free = [c for c in cl.neighbours[a, : cl.count[a]] if c not in visited]
            if not finite[a, b]:
                assert not any(finite[a, k] for k in range(p.n) if k not in visited)
            elif free:
                assert b in free
            else:
                rest = [k for k in range(p.n) if k not in visited and finite[a, k]]
                assert p.lengths[a, b] == min(p.lengths[a, k] for k in rest)
            visited.add(int(b))
    assert (tau <= 1.0).all() and (tau < 1.0).any()  # the local update moved towards tau0


def test_greedy_ants_follow_the_heaviest_candidate():
    p = random_problem(3, 20, share=0.0)
    cl = candidate_lists(p, 19)
    tau = np.ones((1, *cl.neighbours.shape))
    eta = 1.0 / cl.lengths
    rng = np.random.default_rng(0)
    orders = construct(
        p.lengths, cl, tau, eta, np.zeros(3, int), p.first, 1.0, 1.0, 0.0, 1.0,
        rng.random((20, 3)), rng.random((20, 3)),
    )  # fmt: skip
    for order in orders:  # q0 = 1, uniform trail: the nearest-neighbour tour
        np.testing.assert_array_equal(order, nearest_neighbour(p))


# -- compiled local search -----------------------------------------------------------------------
def big_length(p: TourProblem, order) -> float:
    big, _ = search_scale(p)
    d = np.where(np.isfinite(p.lengths), p.lengths, big)
    o = np.asarray(order)
    total = d[o[:-1], o[1:]].sum()
    return float(total + (d[o[-1], o[0]] if p.closed else 0.0))


def two_opt_best(p: TourProblem, order) -> float:
    o = [int(k) for k in order]
    n = len(o)
    return min(
        p.tour_length(o[:i] + o[i:j][::-1] + o[j:])
        for i in range(1, n)
        for j in range(i + 1, n + 1)
    )


@pytest.mark.parametrize(("three_opt", "depth"), [(False, 1), (True, 1), (True, 5)])
def test_search_keeps_tours_valid_and_its_gains_exact(three_opt, depth):
    not_optimal = 0
    for seed in range(120):
        p = random_problem(seed, int(np.random.default_rng(seed).integers(4, 30)), 0.2, seed % 2)
        cl = candidate_lists(p, p.n - 1)
        rng = np.random.default_rng(seed)
        others = [k for k in range(p.n) if k != p.first]
        starts = np.array([[p.first, *rng.permutation(others)] for _ in range(3)])
        gains = np.zeros(3)
        out, _ = neighbour_two_opt(p, starts, cl, three_opt=three_opt, depth=depth, gains=gains)
        for start, tour, gain in zip(starts, out, gains, strict=True):
            assert p.is_tour(tour)
            # The predicted gains of all applied moves add up to the real change.
            assert big_length(p, start) - big_length(p, tour) == pytest.approx(gain, abs=1e-9)
            if np.isfinite(p.tour_length(start)):
                assert np.isfinite(p.tour_length(tour))  # a feasible tour stays feasible
            if np.isfinite(p.tour_length(tour)):
                not_optimal += two_opt_best(p, tour) < p.tour_length(tour) - 1e-9
    # Don't-look bits may miss a move now and then (measured: at most 1 of 360).
    assert not_optimal <= 6


def test_search_repairs_and_open_tours_keep_their_first():
    # Points on a line, a blocked pair in the start tour; open from target 3.
    pts = np.c_[np.arange(10.0), np.zeros(10)]
    p = TourProblem.from_points(pts, blocked=[(3, 4)], closed=False, first=3)
    cl = candidate_lists(p, 9)
    start = np.array([3, 4, 5, 6, 7, 8, 9, 2, 1, 0])
    assert not np.isfinite(p.tour_length(start))
    tour, moves = neighbour_two_opt(p, start, cl, three_opt=True, depth=5)
    assert tour[0] == 3 and p.is_tour(tour) and moves > 0
    assert p.tour_length(tour) == pytest.approx(solve_exact(p).length)


def test_reference_limits_the_first_queue():
    p = random_problem(4, 60, share=0.0)
    cl = candidate_lists(p, 10)
    best, _ = neighbour_two_opt(p, nearest_neighbour(p), cl, three_opt=True)
    changed = best.copy()
    changed[[10, 11]] = changed[[11, 10]]
    mask = changed_targets(changed[None], best, True)[0]
    assert set(np.nonzero(mask)[0]) == {int(k) for k in best[9:13]}
    again, moves = neighbour_two_opt(p, best, cl, three_opt=True, reference=best)
    np.testing.assert_array_equal(again, best)
    assert moves == 0
    fixed, _ = neighbour_two_opt(p, changed, cl, three_opt=True, reference=best)
    assert p.tour_length(fixed) <= p.tour_length(best) + 1e-12


# -- MACO on the candidate path ------------------------------------------------------------------
def test_small_scenes_use_the_numpy_path(paper_problem):
    assert isinstance(_colony(paper_problem, MacoSettings.preset("tuned")), _DenseColony)
    assert not isinstance(_colony(paper_problem, candidate_settings()), _DenseColony)
    big = random_problem(5, 60)
    assert not isinstance(_colony(big, MacoSettings.preset("tuned")), _DenseColony)
    assert isinstance(_colony(big, MacoSettings.preset("paper")), _DenseColony)


def test_candidate_path_reaches_the_paper_optimum(paper_problem):
    # Measured: 100 of 100 seeds (scripts/bench_order.py --reliability --candidates).
    optimum = solve_exact(paper_problem).length
    for seed in range(20):
        r = solve_maco(paper_problem, candidate_settings(), seed=seed)
        assert r.length == pytest.approx(optimum, rel=1e-9)
        assert paper_problem.is_tour(r.order) and r.order[0] == 0


@pytest.mark.parametrize("name", sorted(BEST_KNOWN))
def test_candidate_path_reaches_the_best_known_tours(scenes, name):
    # Measured: 100 of 100 seeds on both scenes.
    problem = scenes[name]
    for seed in range(8):
        r = solve_maco(problem, candidate_settings(), seed=seed)
        assert r.length == pytest.approx(BEST_KNOWN[name], rel=1e-9)
        assert problem.is_tour(r.order) and np.isfinite(problem.tour_length(r.order))


def test_candidate_path_is_reproducible_and_consistent():
    p = random_problem(6, 120, share=0.3)
    s = candidate_settings(iterations=40)
    a, b = solve_maco(p, s, seed=3), solve_maco(p, s, seed=3)
    np.testing.assert_array_equal(a.order, b.order)
    np.testing.assert_array_equal(a.history, b.history)
    assert a.length == pytest.approx(p.tour_length(a.order), rel=1e-12)
    assert np.isfinite(p.tour_length(a.order)) and p.is_tour(a.order)
    assert np.all(np.diff(a.history) <= 0) and a.history[a.best_iteration - 1] == a.length


@pytest.mark.parametrize("closed", [True, False])
def test_candidate_path_beats_two_opt_at_scale(closed):
    p = random_problem(7, REFERENCE_MIN_N + 50, share=0.25, closed=closed)  # searches from changes
    r = solve_maco(p, MacoSettings.preset("tuned", iterations=60), seed=0)
    assert p.is_tour(r.order) and r.order[0] == p.first
    assert np.isfinite(p.tour_length(r.order))
    assert r.length < 0.99 * solve_two_opt(p).length


def test_candidate_path_close_to_lkh():
    pytest.importorskip("elkai", reason="the LKH reference needs elkai")
    from swarmplan.tour import solve_lkh

    p = random_problem(8, 150, share=0.2)
    r = solve_maco(p, MacoSettings.preset("tuned"), seed=0)
    assert r.length <= 1.005 * solve_lkh(p, seed=0).length  # measured: within 0.2 %


VARIANTS = [
    {"groups": 3, "ants": 9, "pheromone": "per_group", "deposit": "ants", "exchange": "swap"},
    {"groups": 2, "ants": 8, "merge": "arithmetic", "exchange": "adopt", "evaporate": "all"},
    {"elite": "iteration", "q0": 0.0, "xi": 0.0, "zeta": None, "beta": None},
    {"local_search": False},
    {"three_opt": False, "lk_depth": 1},
]


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_option_runs_on_the_candidate_path(variant):
    p = random_problem(9, 70, share=0.2)
    r = solve_maco(p, candidate_settings(iterations=15, patience=None, **variant), seed=1)
    assert p.is_tour(r.order) and np.isfinite(r.length) and len(r.history) == 15


def test_candidate_path_never_returns_a_blocked_pair():
    # Two triangles joined by one edge: every closed tour needs a blocked pair.
    pts = np.random.default_rng(2).random((6, 2))
    allowed = {(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (2, 3)}
    blocked = [q for q in itertools.combinations(range(6), 2) if q not in allowed]
    p = TourProblem.from_points(pts, blocked=blocked)
    with pytest.raises(InfeasibleError, match="no ant found a collision-free tour"):
        solve_maco(p, candidate_settings(iterations=5), seed=0)
    # A sparse ring: almost every ant is stuck, yet the ring is found and nothing else returned.
    n = 60
    angle = 2 * np.pi * np.arange(n) / n
    ring = {tuple(sorted((k, (k + 1) % n))) for k in range(n)} | {(0, 30), (15, 45)}
    blocked = [q for q in itertools.combinations(range(n), 2) if q not in ring]
    p = TourProblem.from_points(np.c_[np.cos(angle), np.sin(angle)], blocked=blocked)
    r = solve_maco(p, candidate_settings(iterations=30), seed=0)
    assert r.length == pytest.approx(n * 2 * np.sin(np.pi / n))
