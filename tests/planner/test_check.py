"""check_path: the one check of a joint-space path, against independent dense sampling.

References shared with nothing in the checker: Pinocchio's FK at 2000 points per joint-space line
(the end effector), and the coal distances of ``tests/independent`` (its own URDF parser, FK and
geometry) for the arm.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.collision import ArmChecker
from swarmplan.planner.motions.check import check_path, motion_ends
from swarmplan.planner.world import World
from tests.independent.robot_model import Kinematics
from tests.independent.robots import load_robot
from tests.independent.scene_file import read_scene
from tests.independent.world import ArmWorld

DEG = np.pi / 180
QA = np.array([0.0, 13.492, -11.141, -11.045, -49.557]) * DEG  # Table 2, target 0
# 4° of base turn (on its segment to ~0.2 mm), then the wrist goes on 12° and comes back
QB = QA + np.array([4.0, 0.0, 0.0, 0.0, 0.0]) * DEG
TAIL = np.vstack([QA, QB, QB + np.array([0.0, 0.0, 0.0, 12.0, 0.0]) * DEG, QB])
# segment 0 keeps 5 mm; segment 1 brings link 3 within 5 mm of cylinder A
THROUGH = np.array([[0, 40, 10, -20, 0], [60, 40, 10, -20, 0], [60, 20, 30, -20, 0]]) * DEG
# a free motion around cylinder A that keeps 6.55 mm (tests/planner/test_trajectory.py)
AROUND_A = (
    np.array(
        [
            [155, 1.66, -62.0, -52.66, 37.51],
            [59.8, 7.35, 71.09, 4.06, -59.09],
            [-96.14, 141.91, 62.47, 14.99, 43.41],
        ]
    )
    * DEG
)


@pytest.fixture(scope="module")
def world(paper_scene) -> World:
    return World.from_scene(paper_scene)  # link_margin 5 mm


@pytest.fixture(scope="module")
def independent(paper_scene) -> ArmWorld:
    spec = read_scene(paper_scene.path)
    kin = Kinematics(load_robot(spec.robot, spec.path.parent), [f"joint{i}" for i in range(1, 6)])
    return ArmWorld(kin, spec.obstacles)


def dense(W: np.ndarray, n: int = 2001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every joint-space line of W at n points: configurations, segment and parameter."""
    t = np.linspace(0.0, 1.0, n)
    Q = np.concatenate([a + t[:, None] * (b - a) for a, b in itertools.pairwise(W)])
    return Q, np.repeat(np.arange(len(W) - 1), n), np.tile(t, len(W) - 1)


def deviations(robot, Q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pinocchio FK: the end effector's distance from segment a-b at every configuration [m]."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee_frame)
    out = np.empty(len(Q))
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        p = data.oMf[fid].translation
        s = np.clip(np.dot(p - a, b - a) / max(np.dot(b - a, b - a), 1e-300), 0.0, 1.0)
        out[k] = np.linalg.norm(p - (a + s * (b - a)))
    return out


def clearance(independent: ArmWorld, Q: np.ndarray) -> float:
    """Independent: the smallest link–obstacle distance over Q, in chunks [m]."""
    return min(independent.check(Q[i : i + 500], 0.0).min_distance for i in range(0, len(Q), 500))


def test_a_line_that_stays_on_its_segment_is_bounded_everywhere(world, independent):
    robot = world.robot
    W = np.vstack([QA, QA + np.array([0.05, 0.0, 0.0, 0.0, 0.0]) * DEG])  # ~0.35 mm of travel
    a, b = robot.fk(W[0]), robot.fk(W[1])
    check = check_path(world.checker, W, "line", a, b, 1e-3)
    Q, _, _ = dense(W)
    truth = deviations(robot, Q, a, b).max()
    assert check.clear and check.within and check.segment == -1
    assert truth <= check.line_error < 1e-3  # a proven bound, not a sample
    assert check.line_error == pytest.approx(check.ee.deviation_bound)
    c = clearance(independent, Q)
    assert c == pytest.approx(0.0698, abs=1e-4)  # far from both cylinders
    assert check.clearance_bound <= c + 1e-9 and check.min_clearance == pytest.approx(c, abs=5e-5)


def test_a_line_that_leaves_its_segment_names_where(world):
    robot = world.robot
    a, b = robot.fk(QA), robot.fk(QB)
    check = check_path(world.checker, TAIL, "line", a, b, 1e-3)
    Q, seg, t = dense(TAIL)
    dev = deviations(robot, Q, a, b)
    assert check.arm_clear and not check.within and not check.clear
    assert check.line_error == pytest.approx(dev.max(), rel=1e-3)  # 20.9 mm
    assert dev.max() == pytest.approx(0.0209, abs=1e-4)
    first = int(np.flatnonzero(dev > 1e-3)[0])  # where it really leaves the tolerance
    assert check.segment == seg[first] == 1
    t_found = check.ee.first_violation[1]  # the first sample past it: within one sample step
    assert t[first] - 1e-3 <= t_found <= t[first] + 0.02


def test_the_fast_arm_check_decides_as_the_exact_one(world):
    robot = world.robot
    for W in (TAIL, THROUGH, AROUND_A):
        a, b = robot.fk(W[0]), robot.fk(W[-1])
        exact = check_path(world.checker, W, "line", a, b, 1e-3)
        fast = check_path(world.checker, W, "line", a, b, 1e-3, fast=True)
        assert (fast.arm_clear, fast.segment, fast.within) == (
            exact.arm_clear,
            exact.segment,
            exact.within,
        )
        assert np.isnan(fast.min_clearance) and fast.first_collision is None
        # what the fast check proves is the margin itself
        assert fast.clearance_bound == (world.link_margin if fast.arm_clear else -np.inf)
        assert not fast.arm_clear or exact.clearance_bound >= world.link_margin


def test_a_collision_is_the_arm_s_and_stops_the_check_when_asked(world, independent):
    robot = world.robot
    a, b = robot.fk(THROUGH[0]), robot.fk(THROUGH[-1])
    full = check_path(world.checker, THROUGH, "line", a, b, 1e-3)
    Q, seg, t = dense(THROUGH)
    ok = independent.configs_clear(Q, world.link_margin)
    first = int(np.flatnonzero(~ok)[0])  # where it really comes within link_margin
    assert ok[seg == 0].all() and seg[first] == 1
    c = full.first_collision
    assert not full.arm_clear and (c.segment, c.link, c.obstacle) == (1, "link3", "cylinder A")
    assert t[first] - 1e-3 <= c.t <= t[first] + 0.02  # the first sample past it
    assert full.segment == 1 and full.clearance_bound == -np.inf
    assert full.ee is not None  # measured though the arm failed: 62.7 mm off its chord
    assert full.line_error == pytest.approx(deviations(robot, Q, a, b).max(), rel=1e-3)
    lazy = check_path(world.checker, THROUGH, "line", a, b, 1e-3, stop_at_arm=True)
    assert lazy.ee is None and not lazy.within and np.isnan(lazy.line_error)
    assert (lazy.arm_clear, lazy.segment, lazy.min_clearance) == (False, 1, full.min_clearance)


def test_a_free_motion_claims_nothing_about_the_end_effector(world, independent):
    check = check_path(world.checker, AROUND_A, "free")
    assert check.clear and check.within and check.ee is None and np.isnan(check.line_error)
    c = clearance(independent, dense(AROUND_A)[0])
    assert c == pytest.approx(6.55e-3, abs=5e-5)
    assert world.link_margin <= check.clearance_bound <= c + 1e-9
    through = check_path(world.checker, THROUGH, "free")
    assert through.within and not through.clear


def test_the_margin_is_the_checker_s(world):
    """The same path with a checker widened past its clearance (6.55 mm) is not clear."""
    base = world.checker
    wide = ArmChecker(base.robot, base.obstacles, 7e-3, n_threads=base.n_threads)
    narrow = check_path(base, AROUND_A, "free")
    widened = check_path(wide, AROUND_A, "free")
    assert narrow.arm_clear and not widened.arm_clear
    assert widened.clearance_bound < 7e-3 and widened.first_collision.obstacle == "cylinder A"
    assert narrow.min_clearance <= widened.min_clearance < 7e-3  # where it came within 7 mm


def test_a_reconfiguration_stays_at_its_target(world):
    robot = world.robot
    a = robot.fk(QA)
    for turn, within in ((0.5, True), (3.0, False)):  # the last joint: ~0.44 mm, ~2.6 mm
        W = np.vstack([QA, QA + np.array([0.0, 0.0, 0.0, 0.0, turn]) * DEG])
        check = check_path(world.checker, W, "reconfigure", a, a + 1.0, 1e-3)  # b is ignored
        same = check_path(world.checker, W, "line", a, a, 1e-3)
        truth = deviations(robot, dense(W)[0], a, a).max()
        assert check.within is within and check.line_error == same.line_error
        if within:
            assert truth <= check.line_error < 1e-3
        else:
            assert check.line_error == pytest.approx(truth, rel=1e-3)
            assert truth == pytest.approx(2.62e-3, abs=1e-5)


def test_motion_ends_by_kind(world, paper_scene):
    robot, targets = world.robot, world.targets
    W = np.vstack([QA, QB])
    assert motion_ends(world, "free", 0, 1, W) == (None, None)
    a, b = motion_ends(world, "line", 3, 4, W)
    assert np.array_equal(a, targets[3]) and np.array_equal(b, targets[4])
    a, b = motion_ends(world, "line", None, None, W)
    assert np.array_equal(a, robot.fk(QA)) and np.array_equal(b, robot.fk(QB))
    a, b = motion_ends(world, "reconfigure", 2, 2, W)
    assert np.array_equal(a, targets[2]) and b is a
    assert np.allclose(targets[0], np.array([400, 0, 60]) * 1e-3)


def test_a_zero_tolerance_is_refused(world):
    with pytest.raises(ValueError, match="tolerance must be positive"):
        check_path(world.checker, TAIL, "line", world.targets[0], world.targets[1], 0.0)
