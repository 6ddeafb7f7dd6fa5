"""Held–Karp against brute force, the paper scene's optimum, and its limits."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.planner.world import tour_problem
from swarmplan.tour import MAX_EXACT_NODES, TourProblem, solve_exact, solve_two_opt

PAPER_OPTIMUM_MM = 1931.7726  # proven by Held–Karp; the paper's own best is 2122.6391 mm


def brute_force(problem: TourProblem) -> float:
    first = problem.first
    others = [k for k in range(problem.n) if k != first]
    return min(
        (problem.tour_length([first, *perm]) for perm in itertools.permutations(others)),
        default=0.0,
    )


def random_problem(rng, n, closed, first, n_blocked):
    p = TourProblem.from_points(rng.random((n, 3)), closed=closed, first=first)
    d = p.lengths.copy()
    for _ in range(n_blocked if n >= 2 else 0):
        i, j = rng.choice(n, 2, replace=False)
        d[i, j] = d[j, i] = np.inf
    return TourProblem(d, closed=closed, first=first)


@pytest.mark.parametrize("seed", range(24))
def test_held_karp_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 10))
    closed = bool(seed % 2)
    problem = random_problem(rng, n, closed, int(rng.integers(n)), int(rng.integers(0, 2 * n)))
    expected = brute_force(problem)
    if not np.isfinite(expected):
        with pytest.raises(InfeasibleError):
            solve_exact(problem)
        return
    result = solve_exact(problem)
    assert result.optimal and problem.is_tour(result.order)
    assert result.length == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert problem.tour_length(result.order) == pytest.approx(result.length, rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(4, 9),
    closed=st.booleans(),
    seed=st.integers(0, 10_000),
)
def test_exact_is_a_lower_bound_of_two_opt(n, closed, seed):
    problem = TourProblem.from_points(np.random.default_rng(seed).random((n, 2)), closed=closed)
    assert solve_exact(problem).length <= solve_two_opt(problem).length * (1 + 1e-12)


def test_paper_scene_optimum(paper_scene):
    problem = tour_problem(paper_scene)
    result = solve_exact(problem)
    assert result.length * 1e3 == pytest.approx(PAPER_OPTIMUM_MM, abs=1e-4)
    assert result.length <= problem.tour_length(np.arange(15))  # beats the paper's own tour
    assert result.order[0] == 0 and problem.is_tour(result.order)
    assert not any(
        (a, b) in problem.blocked or (b, a) in problem.blocked
        for a, b in zip(result.order, np.roll(result.order, -1), strict=True)
    )


def test_too_many_targets_is_a_clear_input_error():
    problem = TourProblem.from_points(np.random.default_rng(0).random((MAX_EXACT_NODES + 1, 2)))
    with pytest.raises(InputError, match=f"at most {MAX_EXACT_NODES} targets"):
        solve_exact(problem)


def test_largest_exact_instance_runs():
    problem = TourProblem.from_points(np.random.default_rng(5).random((MAX_EXACT_NODES, 2)))
    result = solve_exact(problem)
    assert result.length <= solve_two_opt(problem).length * (1 + 1e-12)


def test_infeasible_instance_passing_degree_checks_is_proven_infeasible():
    # Two triangles joined by a single pair: connected, every degree >= 2, yet no closed tour.
    pts = np.random.default_rng(2).random((6, 2))
    allowed = {(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (2, 3)}
    blocked = [(i, j) for i, j in itertools.combinations(range(6), 2) if (i, j) not in allowed]
    problem = TourProblem.from_points(pts, blocked=blocked)
    problem.check_feasible()
    with pytest.raises(InfeasibleError, match="no collision-free tour exists"):
        solve_exact(problem)
    open_problem = TourProblem.from_points(pts, blocked=blocked, closed=False, first=0)
    assert np.isfinite(solve_exact(open_problem).length)  # an open path exists
