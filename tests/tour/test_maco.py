"""ACS/MACO: valid vectorised construction, reproducibility, the paper's rules, presets."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.planner.world import tour_problem
from swarmplan.tour import MacoSettings, TourProblem, solve_exact, solve_maco
from swarmplan.tour.colony.dense_colony import _construct
from swarmplan.tour.colony.maco import _exchange
from swarmplan.tour.colony.pheromone import _merge


@pytest.fixture(scope="module")
def paper_problem(paper_scene):
    return tour_problem(paper_scene)


@pytest.fixture(scope="module")
def paper_optimum(paper_problem):
    return solve_exact(paper_problem).length


def test_construction_gives_permutations_avoiding_blocked_pairs(paper_problem):
    s = MacoSettings.preset("paper")
    n = paper_problem.n
    tau = np.full((1, n, n), 1.0)
    finite = paper_problem.finite
    with np.errstate(divide="ignore"):
        log_eta = np.where(finite, -np.log(np.where(finite, paper_problem.lengths, 1.0)), -np.inf)
    orders = _construct(
        np.random.default_rng(0), tau, log_eta, finite, 0, np.zeros(120, int), 0.5, 0.5, s, 1.0
    )
    assert orders.shape == (120, n)
    assert (np.sort(orders, axis=1) == np.arange(n)).all() and (orders[:, 0] == 0).all()
    lengths = paper_problem.tour_lengths(orders)
    feasible = np.isfinite(lengths)
    assert feasible.mean() > 0.3
    # An ant only crosses a blocked pair when it was stuck (no unblocked target left).
    for order in orders[~feasible]:
        visited = {int(order[0])}
        for a, b in itertools.pairwise(order):
            if not finite[a, b]:
                assert not any(finite[a, k] for k in range(n) if k not in visited)
            visited.add(int(b))


def test_runs_are_reproducible_from_the_seed(paper_problem):
    s = MacoSettings.preset("paper", groups=3, iterations=30)
    a, b = solve_maco(paper_problem, s, seed=7), solve_maco(paper_problem, s, seed=7)
    np.testing.assert_array_equal(a.order, b.order)
    np.testing.assert_array_equal(a.history, b.history)
    c = solve_maco(paper_problem, s, seed=8)
    assert not np.array_equal(a.history, c.history)


@pytest.mark.parametrize("groups", [1, 2, 3])
def test_paper_preset_result_is_consistent(paper_problem, paper_optimum, groups):
    r = solve_maco(paper_problem, MacoSettings.preset("paper", groups=groups, iterations=60), 1)
    assert paper_problem.is_tour(r.order) and r.order[0] == 0
    assert r.length == pytest.approx(paper_problem.tour_length(r.order), rel=1e-12)
    assert r.length >= paper_optimum * (1 - 1e-12)
    assert len(r.history) == 60 and np.all(np.diff(r.history) <= 0)
    assert r.history[-1] == r.length
    assert r.history[r.best_iteration - 1] == r.length
    assert r.best_iteration == 1 or r.history[r.best_iteration - 2] > r.length
    assert r.info["ants"] == 120 and r.info["groups"] == groups and r.info["rho"] == 0.4


@pytest.mark.slow  # about 5 s (fast-tier durations, 2026-12-21)
def test_tuned_preset_finds_the_paper_optimum(paper_problem, paper_optimum):
    # Measured: 100 of 100 seeds reach the optimum, all within 50 iterations (docs/ordering.md).
    for seed in range(6):
        r = solve_maco(paper_problem, MacoSettings.preset("tuned"), seed=seed)
        assert r.length == pytest.approx(paper_optimum, rel=1e-9)
        assert r.iterations <= 200


def test_tuned_preset_on_a_harder_scene():
    from swarmplan.scene import load_scene
    from tests.helpers import SCENES

    problem = tour_problem(load_scene(SCENES / "pillars24.toml"))
    best_known = 2.8309229594098837  # LKH-3 (5 x 20 runs) and long MACO runs agree [m]
    r = solve_maco(problem, MacoSettings.preset("tuned", iterations=60), seed=3)
    assert problem.is_tour(r.order)
    assert best_known * (1 - 1e-9) <= r.length <= best_known * 1.005


def test_geometric_merge_keeps_only_common_edges():
    a = np.zeros((3, 3))
    b = np.zeros((3, 3))
    a[0, 1] = a[1, 2] = 4.0
    b[0, 1] = b[0, 2] = 1.0
    geometric = _merge(np.stack([a, b]), "geometric")
    assert geometric[0, 1] == pytest.approx(2.0) and geometric[1, 2] == 0 and geometric[0, 2] == 0
    arithmetic = _merge(np.stack([a, b]), "arithmetic")
    assert arithmetic[1, 2] == 2.0 and arithmetic[0, 2] == 0.5
    np.testing.assert_array_equal(_merge(a[None], "geometric"), a)


def test_exchanges_never_lengthen_a_group_best(paper_problem):
    rng = np.random.default_rng(0)
    orders = np.array([[0, *rng.permutation(np.arange(1, 15))] for _ in range(3)])
    for mode in ("swap", "adopt"):
        o, lengths = orders.copy(), paper_problem.tour_lengths(orders)
        before = lengths.copy()
        for _ in range(20):
            _exchange(paper_problem, rng, mode, o, lengths)
        assert (lengths <= before).all() and (o[:, 0] == 0).all()
        np.testing.assert_allclose(paper_problem.tour_lengths(o), lengths)
        assert all(paper_problem.is_tour(t) for t in o)


VARIANTS = [
    {"pheromone": p, "merge": m, "deposit": d, "exchange": e, "evaporate": v, "elite": el}
    for p, m, d, e, v, el in [
        ("shared", "geometric", "best", "swap", "all", "iteration"),
        ("per_group", "geometric", "ants", "adopt", "deposited", "best_so_far"),
        ("shared", "arithmetic", "ants", "none", "all", "iteration"),
        ("per_group", "arithmetic", "best", "swap", "all", "iteration"),
    ]
]


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_interpretation_runs(paper_problem, paper_optimum, variant):
    s = MacoSettings.preset("paper", groups=3, ants=30, iterations=25, **variant)
    r = solve_maco(paper_problem, s, seed=0)
    assert paper_problem.is_tour(r.order) and r.length >= paper_optimum * (1 - 1e-12)


def test_acs_options_run(paper_problem):
    s = MacoSettings(ants=12, iterations=20, q0=0.9, xi=0.1, zeta=1.0, beta=2.0)
    r = solve_maco(paper_problem, s, seed=0)
    assert paper_problem.is_tour(r.order)


def test_sparse_graph_where_most_ants_get_stuck():
    # Only a ring (plus two chords) is unblocked: random ants get stuck almost always, yet
    # the unique ring tour must be found and stuck ants never reported.
    n = 12
    angle = 2 * np.pi * np.arange(n) / n
    pts = np.c_[np.cos(angle), np.sin(angle)]
    ring = {tuple(sorted((k, (k + 1) % n))) for k in range(n)} | {(0, 6), (3, 9)}
    blocked = [(i, j) for i, j in itertools.combinations(range(n), 2) if (i, j) not in ring]
    problem = TourProblem.from_points(pts, blocked=blocked)
    r = solve_maco(problem, MacoSettings.preset("paper", iterations=40, ants=60), seed=0)
    assert r.length == pytest.approx(n * 2 * np.sin(np.pi / n))


def test_no_feasible_ant_raises():
    pts = np.random.default_rng(2).random((6, 2))
    allowed = {(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (2, 3)}
    blocked = [(i, j) for i, j in itertools.combinations(range(6), 2) if (i, j) not in allowed]
    problem = TourProblem.from_points(pts, blocked=blocked)
    with pytest.raises(InfeasibleError, match="no ant found a collision-free tour in 5"):
        solve_maco(problem, MacoSettings(ants=6, iterations=5), seed=0)


def test_star_graph_is_rejected_before_running():
    pts = np.random.default_rng(0).random((5, 2))
    blocked = [(i, j) for i, j in itertools.combinations(range(1, 5), 2)]
    with pytest.raises(InfeasibleError, match="unblocked neighbour"):
        solve_maco(TourProblem.from_points(pts, blocked=blocked), MacoSettings(iterations=2))


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"ants": 10, "groups": 3}, "split evenly"),
        ({"groups": 0}, "groups"),
        ({"rho": 0.0}, "rho"),
        ({"iterations": 0}, "iterations"),
        ({"pheromone": "mixed"}, "pheromone"),
        ({"q0": 1.5}, "q0"),
        ({"patience": 0}, "patience"),
    ],
)
def test_bad_settings(kwargs, words):
    with pytest.raises(InputError, match=words):
        MacoSettings(**kwargs)


def test_presets():
    paper = MacoSettings.preset("paper", groups=3)
    assert (paper.ants, paper.iterations, paper.rho, paper.zeta, paper.beta) == (
        120,
        1000,
        0.4,
        None,
        None,
    )
    assert MacoSettings.preset("paper", groups=7).ants == 126  # rounded up to split evenly
    tuned = MacoSettings.preset("tuned")
    assert tuned.iterations <= 200 and tuned.local_search
    with pytest.raises(InputError, match="unknown preset"):
        MacoSettings.preset("fast")


def test_tiny_problems():
    for n in (1, 2, 3):
        p = TourProblem.from_points(np.random.default_rng(n).random((n, 2)))
        r = solve_maco(p, MacoSettings(ants=4, iterations=3), seed=0)
        assert p.is_tour(r.order)
        assert r.length == pytest.approx(solve_exact(p).length)
