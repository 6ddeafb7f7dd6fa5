"""Tracking a straight end-effector line: on the line, continuous, ending in the planned config."""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.planner.motions.line_tracking import track_line
from swarmplan.robot import Robot
from tests.helpers import ROBOTS


def _nearby_pair(robot: Robot, rng: np.random.Generator, spread: float):
    span = robot.upper - robot.lower
    lo, hi = robot.lower + 0.1 * span, robot.upper - 0.1 * span
    q_a = rng.uniform(lo, hi)
    q_b = np.clip(q_a + rng.uniform(-spread, spread, robot.nq), lo, hi)
    return q_a, q_b


@pytest.mark.parametrize("spec", ["table1", "ur5", "panda"])
def test_waypoints_follow_the_line_and_end_in_the_planned_configuration(spec):
    robot = Robot.from_urdf(ROBOTS / "table1_arm.urdf") if spec == "table1" else Robot.load(spec)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q_a, q_b = _nearby_pair(robot, rng, 0.3)
        p_a, p_b = robot.fk(q_a), robot.fk(q_b)
        tracked = track_line(robot, q_a, q_b, p_a, p_b, spacing=1e-3)
        W = tracked.waypoints
        assert np.array_equal(W[0], q_a) and np.array_equal(W[-1], q_b)
        assert tracked.joint_space_tail == 0
        P = robot.fk_batch(W)
        # every waypoint on the segment (independent check: distance to the infinite line)
        d = p_b - p_a
        u = d / np.linalg.norm(d)
        off = (P - p_a) - np.outer((P - p_a) @ u, u)
        assert np.max(np.linalg.norm(off, axis=1)) < 1e-9
        s = (P - p_a) @ u
        assert s.min() > -1e-9 and s.max() < np.linalg.norm(d) + 1e-9
        # end-effector steps at most the spacing (1 mm), joints continuous
        steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
        assert steps.max() <= 1e-3 + 1e-9
        assert np.max(np.abs(np.diff(W, axis=0))) < 0.05
        assert tracked.max_line_error < 1e-5
        assert np.all(robot.lower - 1e-12 <= W) and np.all(robot.upper + 1e-12 >= W)


def test_degenerate_line_is_a_self_motion():
    robot = Robot.from_urdf(ROBOTS / "table1_arm.urdf")
    q_a = np.deg2rad([10, 40, -20, -30, -20])
    q_b = q_a.copy()
    tracked = track_line(robot, q_a, q_b, robot.fk(q_a), robot.fk(q_b))
    assert len(tracked.waypoints) == 2 and tracked.max_line_error < 1e-12
