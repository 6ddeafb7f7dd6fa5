"""The World: built once from a scene, with what the stages need and nothing built twice."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from swarmplan.planner.world import World, joint_limits, scene_distance_matrix


@pytest.fixture(scope="module")
def world(paper_scene):
    return World.from_scene(paper_scene)


def test_the_world_holds_the_scene_in_si(world, paper_scene):
    assert world.robot is paper_scene.robot
    np.testing.assert_array_equal(world.targets, paper_scene.targets)
    np.testing.assert_array_equal(world.start, paper_scene.start)
    assert world.closed == paper_scene.tour.closed and world.first == paper_scene.tour.first
    assert world.scale == pytest.approx(1e-3)  # the paper scene is in mm
    assert world.link_margin == paper_scene.collision.link_margin
    assert len(world.obstacles) == len(paper_scene.obstacles)
    # the checker and the distance matrix share the world's obstacles: built once
    assert world.checker.obstacles is world.obstacles or tuple(world.checker.obstacles) == tuple(
        world.obstacles
    )
    np.testing.assert_array_equal(world.matrix.lengths, scene_distance_matrix(paper_scene).lengths)
    np.testing.assert_array_equal(world.limits.velocity, joint_limits(paper_scene).velocity)


def test_tour_problem_blocks_edges_both_ways(world):
    n = len(world.targets)
    problem = world.tour_problem(blocked={(0, 1)})
    assert problem.lengths[0, 1] == problem.lengths[1, 0] == np.inf
    # the rest are the segment lengths: Euclidean distances where the segment is clear
    d = np.linalg.norm(world.targets[2] - world.targets[3])
    if np.isfinite(world.matrix.lengths[2, 3]):
        assert problem.lengths[2, 3] == pytest.approx(d, rel=1e-12)
    assert problem.lengths.shape == (n, n) and world.exact_ok == (n <= 18)


def test_clearance_matches_the_checker(world):
    Q = np.array([world.start, world.start + 0.1])
    np.testing.assert_allclose(
        world.clearance(Q), world.checker.check_batch(Q).min_distance, rtol=0, atol=0
    )


def test_a_given_matrix_is_used_not_recomputed(paper_scene):
    matrix = scene_distance_matrix(paper_scene)
    lengths = np.array(matrix.lengths)
    lengths[0, 1] = 123.0
    world = World.from_scene(paper_scene, replace(matrix, lengths=lengths))
    assert world.matrix.lengths[0, 1] == 123.0
