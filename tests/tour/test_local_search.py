"""2-opt/Or-opt: results are true local optima of both neighbourhoods; nearest neighbour."""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.errors import InfeasibleError
from swarmplan.tour import TourProblem, nearest_neighbour, solve_exact, solve_two_opt, two_opt
from swarmplan.tour.search.local_search import two_opt_batch


def best_neighbour(problem: TourProblem, order) -> float:
    """Shortest tour one 2-opt or Or-opt move away (brute-force enumeration)."""
    o = [int(k) for k in order]
    n = len(o)
    best = np.inf
    for i in range(1, n):
        for j in range(i + 1, n + 1):
            best = min(best, problem.tour_length(o[:i] + o[i:j][::-1] + o[j:]))
    for length in (1, 2, 3):
        for i in range(1, n - length + 1):
            segment, rest = o[i : i + length], o[:i] + o[i + length :]
            for k in range(1, len(rest) + 1):
                for s in (segment, segment[::-1]):
                    best = min(best, problem.tour_length(rest[:k] + s + rest[k:]))
    return best


@pytest.mark.parametrize("seed", range(12))
def test_batch_results_are_local_optima(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 13))
    first = int(rng.integers(n))
    problem = TourProblem.from_points(rng.random((n, 2)), closed=bool(seed % 2), first=first)
    others = [k for k in range(n) if k != first]
    starts = np.array([[first, *rng.permutation(others)] for _ in range(4)])
    improved, moves = two_opt_batch(problem, starts)
    for start, tour, m in zip(starts, improved, moves, strict=True):
        assert problem.is_tour(tour)
        length = problem.tour_length(tour)
        assert length <= problem.tour_length(start) + 1e-12
        assert best_neighbour(problem, tour) >= length - 1e-12
        assert (m == 0) == np.array_equal(start, tour)


def test_single_and_batch_agree():
    rng = np.random.default_rng(3)
    problem = TourProblem.from_points(rng.random((20, 2)))
    starts = np.array([[0, *rng.permutation(np.arange(1, 20))] for _ in range(3)])
    batch, _ = two_opt_batch(problem, starts)
    for start, tour in zip(starts, batch, strict=True):
        single, _ = two_opt(problem, start)
        np.testing.assert_array_equal(single, tour)


def test_nearest_neighbour_is_greedy():
    pts = np.array([[0, 0], [10, 0], [1, 0], [3, 0]], float)
    np.testing.assert_array_equal(nearest_neighbour(TourProblem.from_points(pts)), [0, 2, 3, 1])


def test_local_search_repairs_a_blocked_greedy_tour():
    # Points on a line: greedy from 0 goes 0-1-2-3-4, whose closing pair 4-0 is blocked, as are
    # all long jumps except those of the tour 0-1-3-4-2-0.
    pts = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]], float)
    allowed = {(0, 1), (1, 3), (3, 4), (2, 4), (0, 2), (1, 2), (2, 3)}
    blocked = [(i, j) for i in range(5) for j in range(i + 1, 5) if (i, j) not in allowed]
    problem = TourProblem.from_points(pts, blocked=blocked)
    assert not np.isfinite(problem.tour_length(nearest_neighbour(problem)))
    result = solve_two_opt(problem)
    assert np.isfinite(result.length)
    assert result.length == pytest.approx(solve_exact(problem).length)


def test_two_opt_raises_when_it_cannot_repair():
    pts = np.random.default_rng(2).random((6, 2))
    allowed = {(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (2, 3)}
    blocked = [(i, j) for i in range(6) for j in range(i + 1, 6) if (i, j) not in allowed]
    with pytest.raises(InfeasibleError, match="2-opt found no collision-free tour"):
        solve_two_opt(TourProblem.from_points(pts, blocked=blocked))


def test_hundred_targets_improves_on_nearest_neighbour():
    problem = TourProblem.from_points(np.random.default_rng(7).random((100, 2)))
    result = solve_two_opt(problem)
    assert result.length < 0.95 * result.info["initial_length"]
    assert problem.is_tour(result.order)
