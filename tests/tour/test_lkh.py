"""The LKH-3 wrapper: optimal on small instances, never a blocked pair, open tours, no elkai."""

from __future__ import annotations

import itertools
import sys

import numpy as np
import pytest

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.planner.world import tour_problem
from swarmplan.tour import TourProblem, solve_exact
from swarmplan.tour.lkh import (
    BLOCKED_WEIGHT,
    LKH_WEIGHT_LIMIT,
    lkh_weights,
    reference_length,
    solve_lkh,
)

needs_elkai = pytest.mark.usefixtures("elkai")


@pytest.fixture(scope="module")
def elkai():
    return pytest.importorskip("elkai", reason="the lkh solver needs elkai (pip install elkai)")


def random_problem(seed: int) -> TourProblem:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 15))
    pairs = list(itertools.combinations(range(n), 2))
    share = rng.uniform(0.0, 0.5)
    blocked = [p for p in pairs if rng.random() < share]
    return TourProblem.from_points(
        rng.random((n, 2)), blocked=blocked, closed=bool(seed % 2), first=int(rng.integers(n))
    )


@needs_elkai
@pytest.mark.parametrize("seed", range(40))
def test_matches_held_karp_with_blocked_pairs(seed):
    problem = random_problem(seed)
    try:
        optimum = solve_exact(problem)
    except InfeasibleError:
        with pytest.raises(InfeasibleError):
            solve_lkh(problem, runs=2, seed=seed)
        return
    r = solve_lkh(problem, runs=2, seed=seed)
    assert r.solver == "lkh" and not r.optimal
    assert problem.is_tour(r.order) and r.order[0] == problem.first
    np.testing.assert_array_equal(r.order, problem.canonical(r.order))
    assert np.isfinite(problem.tour_length(r.order))  # never a blocked pair
    assert r.length == problem.tour_length(r.order)
    # Weights are whole units (≈ 1 µm): LKH's optimum is within n units of the true one.
    slack = problem.n * r.info["weight_unit_m"]
    assert optimum.length - 1e-12 <= r.length <= optimum.length + slack


@needs_elkai
def test_paper_scene_optimum(paper_scene):
    problem = tour_problem(paper_scene)
    r = solve_lkh(problem, seed=0)
    assert r.length == pytest.approx(1.9317726, abs=1e-7)
    assert r.info["weight_unit_m"] == 1e-6 and r.info["attempts"] == 1


def two_triangles(closed: bool, first: int = 0) -> TourProblem:
    # Triangles 0-1-2 and 3-4-5 joined by the single edge 2-3: connected, every target has two
    # unblocked neighbours, yet every closed tour needs a blocked pair.
    pts = np.random.default_rng(2).random((6, 2))
    allowed = {(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (2, 3)}
    blocked = [p for p in itertools.combinations(range(6), 2) if p not in allowed]
    return TourProblem.from_points(pts, blocked=blocked, closed=closed, first=first)


@needs_elkai
def test_tours_that_need_a_blocked_pair_raise():
    problem = two_triangles(closed=True)
    with pytest.raises(InfeasibleError, match="LKH found no collision-free tour"):
        solve_lkh(problem)
    assert reference_length(problem) is None
    # Open from target 0 it exists (0-1-2-3-4-5); from target 2 it does not.
    r = solve_lkh(two_triangles(closed=False, first=0))
    np.testing.assert_array_equal(r.order, [0, 1, 2, 3, 4, 5][:2] + list(r.order[2:]))
    assert r.length == pytest.approx(solve_exact(two_triangles(closed=False)).length)
    with pytest.raises(InfeasibleError):
        solve_lkh(two_triangles(closed=False, first=2))


@needs_elkai
def test_open_tour_uses_the_dummy_node():
    # Points on a line, open from the left end: the optimum walks straight along it.
    pts = np.c_[np.arange(12.0), np.zeros(12)]
    perm = np.random.default_rng(0).permutation(12)
    problem = TourProblem.from_points(pts[perm], closed=False, first=int(np.argmin(perm)))
    r = solve_lkh(problem)
    np.testing.assert_array_equal(perm[r.order], np.arange(12))
    assert r.length == pytest.approx(11.0)


@needs_elkai
def test_reproducible_and_large_scale_units():
    rng = np.random.default_rng(3)
    pts = rng.random((60, 2)) * 50.0  # 50 m: micrometres would exceed the weight ceiling
    problem = TourProblem.from_points(pts, blocked=[(0, 1), (2, 3)])
    a, b = solve_lkh(problem, runs=1, seed=5), solve_lkh(problem, runs=1, seed=5)
    np.testing.assert_array_equal(a.order, b.order)
    assert a.info["weight_unit_m"] > 1e-6
    weights, unit = lkh_weights(problem)
    assert weights.max() == BLOCKED_WEIGHT <= LKH_WEIGHT_LIMIT
    assert weights[problem.finite].max() * unit == pytest.approx(
        problem.lengths[problem.finite].max()
    )


def test_weights_of_an_open_tour():
    problem = TourProblem.from_points(
        0.5 * np.random.default_rng(0).random((5, 2)), closed=False, first=3
    )
    w, unit = lkh_weights(problem)
    assert w.shape == (6, 6) and unit == 1e-6
    assert w[5, 3] == w[3, 5] == 0 and all(w[5, k] == BLOCKED_WEIGHT for k in (0, 1, 2, 4))
    np.testing.assert_array_equal(w, w.T)


@needs_elkai
def test_tiny_problems():
    for n, closed in [(1, True), (2, True), (3, True), (2, False), (3, False), (4, False)]:
        p = TourProblem.from_points(np.random.default_rng(n).random((n, 2)), closed=closed)
        r = solve_lkh(p)
        assert p.is_tour(r.order) and r.length == pytest.approx(solve_exact(p).length)


def test_without_elkai_one_line_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "elkai", None)  # import elkai → ImportError
    problem = TourProblem.from_points(np.random.default_rng(0).random((8, 2)))
    with pytest.raises(InputError, match=r"pip install 'swarmplan\[lkh\]'") as err:
        solve_lkh(problem)
    assert "\n" not in str(err.value)
    assert reference_length(problem) is None


@pytest.mark.parametrize(("kwargs", "words"), [({"runs": 0}, "runs"), ({"seed": -1}, "seed")])
def test_bad_arguments(kwargs, words):
    problem = TourProblem.from_points(np.random.default_rng(0).random((8, 2)))
    with pytest.raises(InputError, match=words):
        solve_lkh(problem, **kwargs)


@needs_elkai
def test_order_reports_the_lkh_reference_beyond_the_exact_solver(capsys):
    """forest30 has 30 targets: ``order --json`` carries LKH's length and the gap to it, equal to
    a separate LKH solve of the same problem."""
    import json

    from swarmplan.cli import main
    from swarmplan.scene import load_scene
    from tests.helpers import SCENES

    scene_file = SCENES / "forest30.toml"
    assert main(["order", str(scene_file), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "optimal_length" not in out and out["reference_solver"] == "lkh"
    lkh = solve_lkh(tour_problem(load_scene(scene_file)), runs=10, seed=0).length * 1e3
    assert out["reference_length"] == pytest.approx(lkh, rel=1e-12)
    assert out["reference_gap"] == pytest.approx(out["length"] / lkh - 1, abs=1e-12)
    assert main(["order", str(scene_file), "--solver", "lkh", "--json"]) == 0
    own = json.loads(capsys.readouterr().out)
    assert own["solver"] == "lkh" and own["length"] == pytest.approx(lkh, rel=1e-12)
    assert "reference_length" not in own


def test_order_without_elkai_says_how_to_get_a_reference(monkeypatch, capsys):
    import json

    from swarmplan.cli import main
    from tests.helpers import SCENES

    monkeypatch.setitem(sys.modules, "elkai", None)
    assert main(["order", str(SCENES / "forest30.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reference_length"] is None and out["reference_gap"] is None
    assert main(["order", str(SCENES / "forest30.toml")]) == 0
    assert "pip install 'swarmplan[lkh]'" in capsys.readouterr().out
