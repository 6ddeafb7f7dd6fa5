"""TourProblem: the paper scene's blocked pairs, its Table-3 tour, validation, feasibility."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.planner.world import tour_problem
from swarmplan.tour import TourProblem

PAPER_TOUR_MM = 2122.6391  # the paper's 3-group MACO tour = Table 3's order, closed


def segment_hits_vertical_cylinder(a, b, center, radius, z_min, z_max) -> bool:
    """Exact test: does segment a-b meet the solid cylinder (touching counts)?

    Independent of swarmplan's collision module: clip the segment's parameter to the slab
    z_min <= z <= z_max, then minimise the horizontal distance to the axis (a quadratic in t)
    over that interval.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    lo, hi = 0.0, 1.0
    dz = b[2] - a[2]
    if abs(dz) < 1e-15:
        if not z_min <= a[2] <= z_max:
            return False
    else:
        t0, t1 = (z_min - a[2]) / dz, (z_max - a[2]) / dz
        lo, hi = max(lo, min(t0, t1)), min(hi, max(t0, t1))
        if lo > hi:
            return False
    p = a[:2] - np.asarray(center, float)
    v = b[:2] - a[:2]
    vv = float(v @ v)
    t = lo if vv == 0 else float(np.clip(-(p @ v) / vv, lo, hi))
    q = p + t * v
    return float(q @ q) <= radius**2


def analytic_blocked(scene) -> set[tuple[int, int]]:
    pts = scene.targets
    out = set()
    for i, j in itertools.combinations(range(len(pts)), 2):
        for ob in scene.obstacles:
            if segment_hits_vertical_cylinder(
                pts[i], pts[j], ob.center, ob.radius, ob.z_min, ob.z_max
            ):
                out.add((i, j))
    return out


@pytest.fixture(scope="module")
def paper_problem(paper_scene):
    return tour_problem(paper_scene)


def test_paper_scene_blocks_exactly_the_analytic_pairs(paper_scene, paper_problem):
    expected = analytic_blocked(paper_scene)
    assert len(expected) == 18
    assert set(paper_problem.blocked) == expected
    assert paper_problem.n == 15 and paper_problem.closed and paper_problem.first == 0


def test_paper_table3_tour_is_feasible_and_measures_the_papers_length(paper_problem):
    length_mm = paper_problem.tour_length(np.arange(15)) * 1e3
    assert length_mm == pytest.approx(PAPER_TOUR_MM, abs=1e-4)


def test_lengths_are_euclidean_where_unblocked(paper_scene, paper_problem):
    p = paper_scene.targets
    d = np.linalg.norm(p[:, None] - p[None], axis=-1)
    finite = np.isfinite(paper_problem.lengths)
    np.testing.assert_allclose(paper_problem.lengths[finite], d[finite], rtol=0, atol=1e-12)


def test_tour_lengths_batch_and_open_tours():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    closed = TourProblem.from_points(pts)
    open_ = TourProblem.from_points(pts, closed=False)
    orders = np.array([[0, 1, 2, 3], [0, 2, 1, 3]])
    np.testing.assert_allclose(closed.tour_lengths(orders), [4.0, 2 + 2 * np.sqrt(2)])
    np.testing.assert_allclose(open_.tour_lengths(orders), [3.0, 1 + 2 * np.sqrt(2)])
    blocked = TourProblem.from_points(pts, blocked=[(0, 1)])
    assert blocked.tour_length([0, 1, 2, 3]) == np.inf
    assert blocked.blocked == [(0, 1)]


@pytest.mark.parametrize(
    ("matrix", "kwargs", "words"),
    [
        (np.zeros((2, 3)), {}, "square"),
        (np.array([[0, 1], [2, 0]], float), {}, "symmetric"),
        (np.array([[0, -1], [-1, 0]], float), {}, "non-negative"),
        (np.array([[0, np.nan], [np.nan, 0]]), {}, "non-negative"),
        (np.array([[0, np.inf], [1, 0]]), {}, "symmetric"),
        (np.zeros((3, 3)), {"first": 3}, "first target"),
    ],
)
def test_bad_matrices_raise_input_errors(matrix, kwargs, words):
    with pytest.raises(InputError, match=words):
        TourProblem(matrix, **kwargs)


def test_problem_is_immutable():
    p = TourProblem(np.ones((3, 3)))
    with pytest.raises(ValueError):
        p.lengths[0, 1] = 5.0
    assert p.lengths[0, 0] == 0.0  # the diagonal is ignored


def test_target_with_too_few_neighbours_is_named():
    pts = np.random.default_rng(0).random((6, 2))
    blocked = [(3, j) for j in range(6) if j not in (3, 5)]  # target 3 keeps only target 5
    closed = TourProblem.from_points(pts, blocked=blocked)
    with pytest.raises(InfeasibleError, match=r"target 3 \(index 3\) has 1 unblocked neighbour"):
        closed.check_feasible()
    TourProblem.from_points(pts, blocked=blocked, closed=False).check_feasible()  # open: fine


def test_disconnected_targets_are_named():
    pts = np.random.default_rng(1).random((6, 2))
    blocked = [(i, j) for i in range(3) for j in range(3, 6)]
    with pytest.raises(InfeasibleError, match=r"targets \[3, 4, 5\] cannot be reached"):
        TourProblem.from_points(pts, blocked=blocked).check_feasible()


def test_canonical_rotates_and_orients_closed_tours():
    p = TourProblem(np.ones((5, 5)), first=2)
    np.testing.assert_array_equal(p.canonical([4, 0, 2, 3, 1]), [2, 0, 4, 1, 3])
    np.testing.assert_array_equal(p.canonical([2, 1, 4, 0, 3]), [2, 1, 4, 0, 3])
    q = TourProblem(np.ones((5, 5)), first=2, closed=False)
    np.testing.assert_array_equal(q.canonical([2, 4, 0, 3, 1]), [2, 4, 0, 3, 1])
