"""A motion is checked by its kind as it is executed: regressions for the false claims of issue 10.

Two motions exited 0 before (issue 10): a line whose two consecutive waypoints turn the base from
+180° to −180° (the joint-space line between them is a full turn, the end effector leaves its
segment by ~180 mm), and lines that went on in joint space after reaching their end (a
"joint-space tail"). Both must be reported as motions that leave their segment, with the size
measured independently here (Pinocchio FK on the executed joint-space lines).
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.planner.motions.assemble import checked_motion
from swarmplan.planner.report.problems import motion_problem
from swarmplan.planner.world import World


@pytest.fixture(scope="module")
def world(paper_scene):
    return World.from_scene(paper_scene)


def executed_deviation(robot, W: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance of the end effector from segment a-b along the joint-space lines of W
    (Pinocchio's FK at 2000 points per line; shares nothing with the checker)."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee_frame)
    worst = 0.0
    for qa, qb in itertools.pairwise(W):
        for t in np.linspace(0.0, 1.0, 2001):
            pin.framesForwardKinematics(model, data, qa + t * (qb - qa))
            p = data.oMf[fid].translation
            s = np.clip(np.dot(p - a, b - a) / max(np.dot(b - a, b - a), 1e-300), 0.0, 1.0)
            worst = max(worst, float(np.linalg.norm(p - (a + s * (b - a)))))
    return worst


def test_a_wrap_between_two_waypoints_is_a_full_turn_not_a_step(world, paper_scene):
    robot = world.robot
    q = np.deg2rad([179.0, 60.0, 0.0, -20.0, -40.0])  # high: the full turn clears the cylinders
    q_wrapped = q.copy()
    q_wrapped[0] = np.deg2rad(-179.0)  # 2° away as an angle, 358° away as a joint value
    W = np.vstack([q, q_wrapped])
    a, b = robot.fk(q), robot.fk(q_wrapped)
    assert np.linalg.norm(b - a) < 0.02  # the two ends are close ...
    m = checked_motion(world, paper_scene.plan.line_tolerance, None, None, "line", W)
    truth = executed_deviation(robot, W, a, b)
    assert truth > 0.1  # ... but the executed joint-space line sweeps the base a full turn
    assert not m.within_tolerance and not m.clear and m.collision is None
    assert m.line_error == pytest.approx(truth, rel=0.02)
    problem = motion_problem(paper_scene, m, world.link_margin, paper_scene.plan.line_tolerance)
    assert "leaves its segment by" in problem and "line_tolerance" in problem


def test_a_joint_space_tail_after_the_end_is_not_a_line(world, paper_scene):
    robot = world.robot
    qa = np.deg2rad([0.0, 13.492, -11.141, -11.045, -49.557])  # Table 2, target 0
    qb = qa + np.deg2rad([4.0, 0.0, 0.0, 0.0, 0.0])
    tail = qb + np.deg2rad([0.0, 0.0, 0.0, 12.0, 0.0])  # wrist moves on, then comes back
    W = np.vstack([qa, qb, tail, qb])
    a, b = robot.fk(qa), robot.fk(qb)
    m = checked_motion(world, paper_scene.plan.line_tolerance, None, None, "line", W)
    truth = executed_deviation(robot, W, a, b)
    assert truth > 0.01
    assert not m.within_tolerance and not m.clear
    assert m.line_error == pytest.approx(truth, rel=0.02)
    # the same waypoints as a free motion are fine (nothing is claimed about the end effector)
    free = checked_motion(world, paper_scene.plan.line_tolerance, None, None, "free", W)
    assert free.within_tolerance and free.clear
    assert free.ee_path_length > np.linalg.norm(b - a)


def test_a_motion_that_follows_its_segment_passes(world, paper_scene):
    robot = world.robot
    qa = np.deg2rad([0.0, 13.492, -11.141, -11.045, -49.557])
    W = np.vstack([qa, qa + np.deg2rad([0.05, 0.0, 0.0, 0.0, 0.0])])  # a tiny turn: ~0.35 mm
    m = checked_motion(world, paper_scene.plan.line_tolerance, None, None, "line", W)
    assert m.clear and m.within_tolerance
    truth = executed_deviation(robot, W, robot.fk(W[0]), robot.fk(W[1]))
    assert truth <= m.line_error < paper_scene.plan.line_tolerance  # line_error: a proven bound
