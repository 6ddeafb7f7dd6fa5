"""The single-configuration method on the small paper cell: tour, configurations, line motions.

References: the tour's optimum by brute force over every order of the four targets (Euclidean
segment lengths: no segment of this cell meets a cylinder), Pinocchio's own FK along every
motion's joint-space lines, and ``tests/independent`` for the clearances.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pytest

from swarmplan.planner.seeds import Seeds
from swarmplan.planner.single import plan_single
from swarmplan.planner.stages import Stages
from swarmplan.planner.world import World

NOTE = "a problem found before"


@dataclass(frozen=True)
class Single:
    scene: object
    world: World
    plan: object
    stages: Stages


@pytest.fixture(scope="module")
def single(make_small) -> Single:
    """``plan_single`` on the small cell (5 mm line steps), with a note passed in."""
    scene = make_small(method="single", spacing=5e-3)
    world = World.from_scene(scene)
    stages = Stages()
    plan = plan_single(world, scene, Seeds(run=3), stages, notes=(NOTE,))
    return Single(scene, world, plan, stages)


def segment_distance(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points P (N, 3) from the segment a-b."""
    ab = b - a
    t = np.clip((P - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
    return np.linalg.norm(P - (a + t[:, None] * ab), axis=1)


def closed_length(points: np.ndarray, order) -> float:
    closed = [*order, order[0]]
    return float(sum(np.linalg.norm(points[j] - points[i]) for i, j in itertools.pairwise(closed)))


def test_the_tour_is_the_optimum_of_the_segments(single):
    points, plan = single.world.targets, single.plan
    assert np.all(np.isfinite(single.world.matrix.lengths))  # no segment meets a cylinder
    best = min(closed_length(points, (0, *rest)) for rest in itertools.permutations([1, 2, 3]))
    assert plan.method == "single" and plan.arm_blocked == ()
    assert plan.order[0] == single.scene.tour.first and sorted(plan.order) == [0, 1, 2, 3]
    assert plan.optimal_length == pytest.approx(best, rel=1e-12)
    assert plan.segment_optimal_length == pytest.approx(best, rel=1e-12)
    assert plan.tour.length == pytest.approx(closed_length(points, plan.tour.order), rel=1e-12)
    assert plan.tour_length == pytest.approx(closed_length(points, plan.order), rel=1e-9)
    assert plan.ordering_length == plan.tour.length and plan.seed == 3
    assert set(single.stages.timings) == {"order", "exact_order", "ik", "motions"}


def test_every_target_is_reached_by_a_clear_configuration(single, ee_position, arm_world):
    plan, world = single.plan, single.world
    assert [s.index for s in plan.sequence.steps] == list(plan.order)
    Q = np.array([s.result.q for s in plan.sequence.steps])
    errors = np.linalg.norm(ee_position(world.robot, Q) - world.targets[list(plan.order)], axis=1)
    assert np.all(errors <= single.scene.ik.tolerance)
    assert plan.target_clear.all() and arm_world.configs_clear(Q, world.link_margin).all()
    independent = [arm_world.clearance(q) for q in Q]
    np.testing.assert_allclose(plan.target_clearance, independent, atol=1e-6)


def test_every_motion_is_a_checked_line_between_consecutive_stops(single, ee_position):
    plan, world = single.plan, single.world
    robot, tolerance = world.robot, single.scene.plan.line_tolerance
    order = list(plan.order)
    stops = [None, *order, order[0]]
    assert [(m.start, m.end) for m in plan.motions] == list(itertools.pairwise(stops))
    configurations = [world.start] + [s.result.q for s in plan.sequence.steps] + [None]
    configurations[-1] = configurations[1]
    start_point = ee_position(robot, world.start)[0]
    for m, qa, qb in zip(plan.motions, configurations[:-1], configurations[1:], strict=True):
        assert m.kind == "line" and m.clear and m.within_tolerance
        np.testing.assert_allclose(m.waypoints[0], qa, atol=1e-12)
        np.testing.assert_allclose(m.waypoints[-1], qb, atol=1e-12)
        a = start_point if m.start is None else world.targets[m.start]
        b = world.targets[m.end]
        assert m.ee_path_length == pytest.approx(np.linalg.norm(b - a), rel=1e-9)
        assert m.joint_path_length == pytest.approx(np.abs(np.diff(m.waypoints, axis=0)).sum())
        # the end effector along every executed joint-space line stays within the tolerance
        s = np.linspace(0.0, 1.0, 9)[:, None, None]
        dense = (m.waypoints[:-1] + s * np.diff(m.waypoints, axis=0)).reshape(-1, robot.nq)
        off = segment_distance(ee_position(robot, dense), a, b)
        assert off.max() <= m.line_error + 1e-9 and m.line_error <= tolerance


def test_the_notes_come_first_and_nothing_else_is_wrong(single):
    assert single.plan.problems == (NOTE,) and not single.plan.ok
