"""Configuration sets: farthest-point spreading, whole turns, least-movement solves, the sets.

References: a brute-force farthest-point loop, turns worked out by hand, Pinocchio's own FK for
every configuration said to reach a target, and ``tests/independent`` (its own URDF reader, FK
and coal geometry) for every clearance.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from swarmplan.planner.configurations import sets as sets_module
from swarmplan.planner.configurations.sets import (
    DISTINCT_RAD,
    configuration_set,
    least_movement_solutions,
    nearest_turns,
    spread,
)
from swarmplan.planner.seeds import Seeds

TWO_PI = 2 * np.pi


def gap(a: np.ndarray, b: np.ndarray) -> float:
    """The largest joint difference."""
    return float(np.max(np.abs(a - b)))


def farthest_points(Q: np.ndarray, first: int, size: int, distinct: float) -> list[int]:
    """Reference: add the row whose nearest chosen row is farthest, while it is distinct."""
    chosen = [first]
    while len(chosen) < size:
        nearest = [min(gap(q, Q[c]) for c in chosen) for q in Q]
        k = int(np.argmax(nearest))
        if nearest[k] < distinct:
            break
        chosen.append(k)
    return chosen


def test_spread_by_hand():
    Q = np.array([[0.0], [0.01], [1.0], [0.5]])
    # 1.0 is farthest from 0; then 0.5 (0.5 from both); 0.01 is within 0.05 of 0: not distinct
    np.testing.assert_array_equal(spread(Q, 0, 3), [0, 2, 3])
    np.testing.assert_array_equal(spread(Q, 0, 4), [0, 2, 3])
    np.testing.assert_array_equal(spread(Q, 0, 4, distinct=0.005), [0, 2, 3, 1])
    np.testing.assert_array_equal(spread(Q, 2, 1), [2])
    # the largest joint difference, not the Euclidean distance: (0.3, 0.3) is 0.3 from 0
    Q = np.array([[0.0, 0.0], [0.3, 0.3], [0.0, 0.4]])
    np.testing.assert_array_equal(spread(Q, 0, 2), [0, 2])


@pytest.mark.parametrize("seed", range(5))
def test_spread_is_farthest_point_sampling(seed):
    rng = np.random.default_rng(seed)
    Q = rng.uniform(-1, 1, (40, 5)) * rng.uniform(0.01, 1, 5)  # some joints barely spread
    first, size, distinct = int(rng.integers(40)), int(rng.integers(2, 30)), 0.3
    chosen = spread(Q, first, size, distinct)
    assert list(chosen) == farthest_points(Q, first, size, distinct)
    assert chosen[0] == first and len(chosen) <= size and len(set(chosen)) == len(chosen)
    for a, b in itertools.combinations(chosen, 2):
        assert gap(Q[a], Q[b]) >= distinct
    if len(chosen) < size:  # stopped early: every row is within `distinct` of a chosen one
        assert all(min(gap(q, Q[c]) for c in chosen) < distinct for q in Q)


def test_nearest_turns_by_hand():
    lower = np.array([-np.pi, 0.0, -3 * TWO_PI, -TWO_PI, -1.0])
    upper = np.array([TWO_PI, TWO_PI, 3 * TWO_PI, TWO_PI, 1.0])
    revolute = np.array([True, True, True, True, False])
    reference = np.array([0.0, 0.0, 0.0, 3.0, 0.0])
    Q = np.array([[5.0, 5.0, 2 * TWO_PI + 0.2, -3.0, 0.7]])
    before = Q.copy()
    out = nearest_turns(Q, reference, lower, upper, revolute)
    # joint 1: 5 - 2π = -1.28 is inside [-π, 2π]; joint 2: -1.28 is below 0, so 5 stays;
    # joint 3: two whole turns back to 0.2; joint 4: -3 + 2π = 3.28 is nearest 3; joint 5 slides
    np.testing.assert_allclose(out, [[5.0 - TWO_PI, 5.0, 0.2, TWO_PI - 3.0, 0.7]], atol=1e-12)
    np.testing.assert_array_equal(Q, before)  # a copy


def test_nearest_turns_keep_every_pose(small_world, ee_position):
    robot = small_world.robot
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.lower, robot.upper, (20, robot.nq))
    shifted = Q + TWO_PI * rng.integers(-2, 3, Q.shape)
    revolute = np.array([k == "revolute" for k in robot.joint_kinds])
    wide_lower, wide_upper = robot.lower - 3 * TWO_PI, robot.upper + 3 * TWO_PI
    out = nearest_turns(shifted, small_world.start, wide_lower, wide_upper, revolute)
    assert np.all(np.abs(out - small_world.start) <= np.pi + 1e-12)
    np.testing.assert_allclose(ee_position(robot, out), ee_position(robot, Q), atol=1e-12)
    # within the arm's own limits (one turn at most) nothing moves outside them
    inside = nearest_turns(Q, small_world.start, robot.lower, robot.upper, revolute)
    assert np.all((inside >= robot.lower) & (inside <= robot.upper))
    np.testing.assert_allclose(ee_position(robot, inside), ee_position(robot, Q), atol=1e-12)


@pytest.fixture(scope="module")
def target_sets(small_world, small_scene):
    """The configuration sets of targets 1 and 2 (seed tree of the plan's seed 0)."""
    return {
        i: configuration_set(small_world, small_scene.plan, small_scene.ik, Seeds(), i)
        for i in (1, 2)
    }


@pytest.mark.parametrize("index", [1, 2])
def test_a_set_reaches_its_target_with_distinct_clear_configurations(
    index, target_sets, small_world, small_scene, ee_position, arm_world
):
    s = target_sets[index]
    robot, Q = small_world.robot, s.configurations
    assert s.target == index and s.reached and s.clear
    assert 1 <= len(s) <= small_scene.plan.set_size and s.candidates >= len(s)
    errors = np.linalg.norm(ee_position(robot, Q) - small_world.targets[index], axis=1)
    assert np.all(errors <= small_scene.ik.tolerance)
    assert s.error == pytest.approx(errors.max(), abs=1e-12)
    assert np.all((robot.lower <= Q) & (robot.upper >= Q))
    for a, b in itertools.combinations(Q, 2):
        assert gap(a, b) >= DISTINCT_RAD
    # clear, and the clearances are the exact ones, by independent geometry
    margin = small_world.link_margin
    assert arm_world.configs_clear(Q, margin).all()
    independent = [arm_world.clearance(q) for q in Q]
    np.testing.assert_allclose(s.clearances, independent, atol=1e-6)
    # spreading starts at the configuration that moves least from the start
    assert np.argmin(np.abs(Q - small_world.start).sum(axis=1)) == 0


def test_a_set_is_its_seed_trees(target_sets, small_world, small_scene):
    again = configuration_set(small_world, small_scene.plan, small_scene.ik, Seeds(), 1)
    np.testing.assert_array_equal(again.configurations, target_sets[1].configurations)
    other = configuration_set(small_world, small_scene.plan, small_scene.ik, Seeds(run=1), 1)
    assert other.reached and other.clear
    assert not np.array_equal(other.configurations, target_sets[1].configurations)
    # one configuration: the first of the larger set (the same candidates, spread from it)
    one = configuration_set(
        small_world, replace(small_scene.plan, set_size=1), small_scene.ik, Seeds(), 1
    )
    np.testing.assert_array_equal(one.configurations, target_sets[1].configurations[:1])


def test_an_unreachable_target_keeps_its_closest_configuration(
    small_world, small_scene, ee_position, arm_world, monkeypatch
):
    # 2 m away, beyond the arm's reach; the QPSO solves are left out (none reaches it): the
    # projected random samples decide
    far = replace(small_world, targets=np.array([[2.0, 0.0, 0.1]]))
    monkeypatch.setattr(sets_module, "least_movement_solutions", lambda *args: [])
    s = configuration_set(far, small_scene.plan, small_scene.ik, Seeds(), 0)
    assert (s.reached, s.clear, len(s), s.candidates) == (False, False, 1, 0)
    (q,) = s.configurations
    assert s.error == pytest.approx(np.linalg.norm(ee_position(far.robot, q)[0] - [2, 0, 0.1]))
    assert s.error > 1.0  # the arm reaches well under a metre
    assert s.clearances[0] == pytest.approx(arm_world.clearance(q), abs=1e-6)


def test_least_movement_solutions_stay_where_no_movement_is_needed(
    target_sets, small_world, small_scene, ee_position
):
    index = 2
    known = target_sets[index].configurations[0]  # reaches the target: it costs nothing
    anchors = np.array([known, small_world.start])
    found = least_movement_solutions(small_world, small_scene.ik, Seeds(), index, anchors, "t")
    assert len(found) == 2
    np.testing.assert_allclose(found[0], known, atol=1e-6)
    errors = np.linalg.norm(
        ee_position(small_world.robot, found) - small_world.targets[index], axis=1
    )
    assert np.all(errors <= small_scene.ik.tolerance)
    again = least_movement_solutions(small_world, small_scene.ik, Seeds(), index, anchors, "t")
    np.testing.assert_array_equal(np.array(found), np.array(again))
