"""One seeded OMPL RRT-Connect solve (rrt_connect) and the seeds of the solves (seed_for_solve).

A toy 2-D joint space [-1, 1]²: a wall |x| < 0.1 with a gap 0.3 < y < 0.6, from (-0.8, 0) to
(0.8, 0). Paths are checked here: exact ends, inside the box, every edge valid at the
resolution's discrete steps, and through the gap (closed form).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pytest
from ompl import util as ou

from swarmplan.planner.motions.free_motion import plan_free_motion
from swarmplan.planner.motions.free_settings import FreeMotionSettings
from swarmplan.planner.motions.rrt_connect import rrt_connect, seed_for_solve

LO, HI = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
A, B = np.array([-0.8, 0.0]), np.array([0.8, 0.0])
GAP = (0.3, 0.6)
RESOLUTION = 0.005  # of the box's diagonal: steps of 0.014


def wall(q: np.ndarray) -> bool:
    return not (abs(q[0]) < 0.1 and not GAP[0] < q[1] < GAP[1])


def ring(q: np.ndarray) -> bool:
    """A closed square ring around B: B cannot be reached."""
    return not 0.1 < max(abs(q[0] - B[0]), abs(q[1] - B[1])) < 0.15


@dataclass
class Query:
    """The plain state one solve reads and updates (rrt_connect's OmplQuery)."""

    check: Callable[[np.ndarray], bool]
    settings: FreeMotionSettings = field(default_factory=FreeMotionSettings)
    lower: np.ndarray = field(default_factory=lambda: LO.copy())
    upper: np.ndarray = field(default_factory=lambda: HI.copy())
    deadline: float = math.inf
    iterations: int = 0
    error: BaseException | None = None
    calls: int = 0

    def valid(self, q: np.ndarray) -> bool:
        self.calls += 1
        return self.check(q)


def discrete_ok(path: np.ndarray, check, resolution: float = RESOLUTION) -> bool:
    """Every edge valid at steps of at most resolution × the box's diagonal (OMPL's check)."""
    step = resolution * float(np.linalg.norm(HI - LO))
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / step))
        if not all(check(a + (b - a) * (k / n)) for k in range(n + 1)):
            return False
    return True


def crossings(path: np.ndarray) -> list[float]:
    """The y of every place the path crosses x = 0."""
    out = []
    for a, b in itertools.pairwise(path):
        if (a[0] < 0) != (b[0] < 0):
            out.append(float(a[1] + (b[1] - a[1]) * (-a[0]) / (b[0] - a[0])))
    return out


@pytest.fixture(scope="module")
def solved() -> tuple[np.ndarray, Query]:
    query = Query(wall)
    return rrt_connect(A, B, RESOLUTION, seed_for_solve(5, 0), query), query


def test_the_path_goes_from_a_to_b_through_the_gap(solved):
    path, query = solved
    assert path is not None and path.shape[1] == 2 and path.dtype == np.float64
    np.testing.assert_array_equal(path[0], A)
    np.testing.assert_array_equal(path[-1], B)
    assert (path >= LO).all() and (path <= HI).all()
    assert discrete_ok(path, wall)
    assert all(GAP[0] < y < GAP[1] for y in crossings(path)) and crossings(path)
    assert 0 < query.iterations <= query.settings.max_iterations and query.error is None


def test_the_same_seed_gives_the_same_path(solved):
    path, query = solved
    again = Query(wall)
    np.testing.assert_array_equal(rrt_connect(A, B, RESOLUTION, seed_for_solve(5, 0), again), path)
    assert (again.calls, again.iterations) == (query.calls, query.iterations)
    other = rrt_connect(A, B, RESOLUTION, seed_for_solve(6, 0), Query(wall))
    assert other is not None and discrete_ok(other, wall)


def test_range_bounds_every_step():
    settings = FreeMotionSettings(range=0.05)
    path = rrt_connect(A, B, RESOLUTION, seed_for_solve(1, 0), Query(wall, settings))
    assert path is not None and discrete_ok(path, wall)
    assert np.linalg.norm(np.diff(path, axis=0), axis=1).max() <= 0.05 * (1 + 1e-9)


def test_the_iteration_budget_ends_a_solve_that_cannot_succeed():
    query = Query(ring, FreeMotionSettings(max_iterations=200))
    level = ou.getLogLevel()
    assert rrt_connect(A, B, RESOLUTION, seed_for_solve(0, 0), query) is None
    assert query.iterations == 200
    assert ou.getLogLevel() == level  # OMPL's log level restored after the quiet solve


def test_a_deadline_in_the_past_stops_before_any_iteration():
    query = Query(wall, deadline=time.perf_counter() - 1.0)
    assert rrt_connect(A, B, RESOLUTION, seed_for_solve(0, 0), query) is None
    assert query.iterations == 0


def test_an_error_in_the_state_check_ends_the_solve_and_is_kept():
    boom = RuntimeError("boom")

    def failing(q):
        if query.calls > 10:
            raise boom
        return wall(q)

    query = Query(failing)
    assert rrt_connect(A, B, RESOLUTION, seed_for_solve(0, 0), query) is None
    assert query.error is boom
    assert query.calls == 11  # no check after the failing one


def test_solve_seeds_are_deterministic_and_in_ompl_range():
    seeds = [seed_for_solve(3, k) for k in range(200)]
    assert seeds == [seed_for_solve(3, k) for k in range(200)]
    assert all(1 <= s <= 2_147_483_562 for s in seeds)
    assert len(set(seeds)) == len(seeds)
    assert seed_for_solve(4, 0) != seed_for_solve(3, 0) != seed_for_solve(0, 3)


def test_plan_free_motion_solves_with_the_seed_of_its_first_solve():
    settings = FreeMotionSettings(simplify=False)
    planned = plan_free_motion(A, B, LO, HI, wall, seed=9, settings=settings)
    raw = rrt_connect(A, B, settings.resolution, seed_for_solve(9, 0), Query(wall, settings))
    assert planned is not None and planned.ompl_solves == 1
    np.testing.assert_array_equal(planned.waypoints, raw)
