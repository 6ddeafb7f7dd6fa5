"""The plan's result types: ``Plan.tour_length``, ``ok``, ``reversed`` and each ``Motion``.

References: hand-made motions with known lengths, the Euclidean lengths of the targets'
segments, Pinocchio's own FK along the free motions, and ``tests/independent`` clearances at the
waypoints.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from swarmplan.planner.result import MOTION_KINDS, Motion


def motion(start, end, kind, ee_path_length, nq=5) -> Motion:
    W = np.zeros((2, nq))
    W[1, 0] = 0.25
    return Motion(
        start=start,
        end=end,
        kind=kind,
        waypoints=W,
        clear=True,
        min_clearance=0.1,
        clearance_bound=0.05,
        collision=None,
        line_error=float("nan") if kind == "free" else 1e-4,
        within_tolerance=True,
        ee_path_length=ee_path_length,
        joint_path_length=0.25,
    )


def test_tour_length_counts_the_motions_between_targets_only(planned):
    motions = (
        motion(None, 0, "free", 5.0),  # from the start: not part of the tour
        motion(0, 0, "reconfigure", 0.0),
        motion(0, 1, "line", 0.3),
        motion(1, 2, "free", 0.45),
        motion(2, 0, "line", 0.2),
        motion(2, None, "free", 7.0),  # back to the start: not part of the tour either
    )
    assert replace(planned.plan, motions=motions).tour_length == pytest.approx(0.95)
    assert replace(planned.plan, motions=()).tour_length == 0.0


def test_the_small_cells_tour_length_is_its_segments(planned, small_scene):
    p = planned.plan
    closed = [*p.order, p.order[0]]
    segments = sum(
        np.linalg.norm(small_scene.targets[j] - small_scene.targets[i])
        for i, j in itertools.pairwise(closed)
    )
    assert p.tour_length == pytest.approx(segments, rel=1e-9)  # every edge a line


def test_ok_is_no_problems(planned):
    assert planned.plan.ok and planned.plan.problems == ()
    assert not replace(planned.plan, problems=("target 2 is unreachable",)).ok


def test_reversed_compares_the_order_with_the_solvers(planned):
    p = planned.plan
    forward = tuple(int(t) for t in p.tour.order)
    assert p.reversed == (p.order != forward)
    backward = (forward[0], *forward[:0:-1])
    assert not replace(p, order=forward).reversed
    assert replace(p, order=backward).reversed


def test_every_motion_is_what_its_record_says(planned, small_scene, ee_position, arm_world):
    p = planned.plan
    robot = small_scene.robot
    margin = small_scene.collision.link_margin
    previous_end = small_scene.start
    for m in p.motions:
        assert m.kind in MOTION_KINDS and m.clear and m.collision is None
        np.testing.assert_allclose(m.waypoints[0], previous_end, atol=1e-12)  # one chain
        previous_end = m.waypoints[-1]
        assert m.joint_path_length == pytest.approx(np.abs(np.diff(m.waypoints, axis=0)).sum())
        # the clearance bound holds at every point, so at the waypoints, by independent geometry
        assert margin <= m.clearance_bound <= m.min_clearance + 1e-12
        check = arm_world.check(m.waypoints, m.clearance_bound - 1e-9)
        assert not check.below and not check.self_hits
        if m.kind == "free":
            assert np.isnan(m.line_error) and m.within_tolerance
            # the end effector's path: a fine chord sum by Pinocchio's FK
            s = np.linspace(0.0, 1.0, 201)[:, None, None]
            dense = (m.waypoints[:-1] + s * np.diff(m.waypoints, axis=0)).transpose(1, 0, 2)
            P = ee_position(robot, dense.reshape(-1, robot.nq)).reshape(len(dense), -1, 3)
            length = float(np.linalg.norm(np.diff(P, axis=1), axis=2).sum())
            assert m.ee_path_length == pytest.approx(length, rel=1e-2)
        elif m.kind == "line":
            a, b = small_scene.targets[m.start], small_scene.targets[m.end]
            assert m.ee_path_length == pytest.approx(np.linalg.norm(b - a), rel=1e-12)
            assert m.within_tolerance and m.line_error <= small_scene.plan.line_tolerance
        else:
            assert m.start == m.end and m.ee_path_length == 0.0
            assert m.line_error <= small_scene.plan.line_tolerance
