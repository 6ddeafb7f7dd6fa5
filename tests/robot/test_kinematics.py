"""FK of the Table-1 arm against the paper, and fk_batch against Pinocchio's own FK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.errors import FrameError, RobotError
from swarmplan.robot import Robot
from swarmplan.robot.dh import DHJoint, DHTable, dh_matrix, load_dh_table, urdf_string
from tests.helpers import ROBOTS
from tests.paper_data import TABLE2_DEG, TABLE3_ACTUAL_MM, TABLE3_ERR_MM, TABLE3_TARGET_MM


def test_table2_rows_reach_table3_actual_positions(table1_robot):
    for q_deg, actual, target, err in zip(
        TABLE2_DEG, TABLE3_ACTUAL_MM, TABLE3_TARGET_MM, TABLE3_ERR_MM, strict=True
    ):
        p_mm = table1_robot.fk(np.deg2rad(q_deg)) * 1e3
        assert np.max(np.abs(p_mm - actual)) < 0.005
        # The paper's Err column is the distance to the target, rounded angles and all.
        assert abs(np.linalg.norm(p_mm - target) - err) < 0.005


def test_point_3_typo_is_corrected():
    # Table 3 prints y = 149.0007 for point 3, which would be a 1 mm error; FK says 150.0007.
    robot = Robot.from_urdf(ROBOTS / "table1_arm.urdf")
    y_mm = robot.fk(np.deg2rad(TABLE2_DEG[2]))[1] * 1e3
    assert abs(y_mm - 150.0007) < 0.005


def test_generated_urdf_matches_dh_product():
    table = load_dh_table(ROBOTS / "table1_arm.toml")
    robot = Robot.from_dh(ROBOTS / "table1_arm.toml")
    rng = np.random.default_rng(1)
    for q in rng.uniform(robot.lower, robot.upper, (200, robot.nq)):
        placement = robot.placement(q)
        T = table.transforms(q)[-1]
        assert np.allclose(placement.translation, T[:3, 3], atol=1e-12)
        assert np.allclose(placement.rotation, T[:3, :3], atol=1e-12)


def test_committed_urdf_is_up_to_date():
    table = load_dh_table(ROBOTS / "table1_arm.toml")
    committed = (ROBOTS / "table1_arm.urdf").read_text(encoding="utf-8")
    assert urdf_string(table) == committed, (
        "robots/table1_arm.urdf is stale: run "
        "`swarmplan urdf robots/table1_arm.toml -o robots/table1_arm.urdf`"
    )


def test_generator_works_for_any_dh_table():
    rng = np.random.default_rng(7)
    for trial in range(5):
        n = int(rng.integers(2, 8))
        joints = tuple(
            DHJoint(
                d=float(rng.uniform(-0.3, 0.3)),
                a=float(rng.uniform(-0.3, 0.3)),
                alpha=float(rng.choice([0.0, np.pi / 2, -np.pi / 2, rng.uniform(-3, 3)])),
                offset=float(rng.uniform(-1, 1)),
                lower=-2.5,
                upper=2.5,
                name=f"j{i}",
            )
            for i in range(n)
        )
        table = DHTable(name=f"random{trial}", joints=joints, link_radius=0.01)
        xml = urdf_string(table)
        model = pin.buildModelFromXML(xml)
        data = model.createData()
        fid = model.getFrameId("tool")
        for q in rng.uniform(-2.5, 2.5, (20, n)):
            pin.framesForwardKinematics(model, data, q)
            T = np.eye(4)
            for joint, theta in zip(joints, q, strict=True):
                T = T @ dh_matrix(theta + joint.offset, joint.d, joint.a, joint.alpha)
            assert np.allclose(data.oMf[fid].homogeneous, T, atol=1e-12)


def _pinocchio_positions(robot: Robot, Q: np.ndarray) -> np.ndarray:
    model, data = robot.model, robot.model.createData()
    out = np.empty((len(Q), 3))
    for k, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        out[k] = pin.updateFramePlacement(model, data, robot.ee_frame_id).translation
    return out


@pytest.mark.parametrize("spec", ["table1", "ur5", "panda"])
def test_fk_batch_equals_pinocchio(spec):
    robot = Robot.from_urdf(ROBOTS / "table1_arm.urdf") if spec == "table1" else Robot.load(spec)
    rng = np.random.default_rng(42)
    Q = rng.uniform(robot.lower, robot.upper, (1000, robot.nq))
    assert np.max(np.abs(robot.fk_batch(Q) - _pinocchio_positions(robot, Q))) < 1e-12


@pytest.mark.parametrize("spec", ["table1", "ur5", "panda"])
def test_compiled_fk_point_equals_pinocchio(spec):
    from swarmplan.robot.kernels import fk_point

    robot = Robot.from_urdf(ROBOTS / "table1_arm.urdf") if spec == "table1" else Robot.load(spec)
    arrays = robot.chain_arrays
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.lower, robot.upper, (200, robot.nq))
    out = np.empty((len(Q), 3))
    for k, q in enumerate(Q):
        fk_point(q, arrays.revolute, arrays.index, arrays.affine, arrays.tip, out[k])
    assert np.max(np.abs(out - _pinocchio_positions(robot, Q))) < 1e-12


def test_fk_batch_handles_prismatic_and_unaligned_axes():
    # Panda's fingers are prismatic (one along an unaligned axis); keep them by choosing a
    # finger frame as the end effector.
    robot = Robot.load("panda", ee_frame="panda_leftfinger")
    assert "prismatic" in robot.joint_kinds
    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.lower, robot.upper, (300, robot.nq))
    assert np.max(np.abs(robot.fk_batch(Q) - _pinocchio_positions(robot, Q))) < 1e-12


@pytest.mark.slow  # about 5 s (fast-tier durations, 2026-12-21)
def test_panda_fingers_are_locked_out_of_the_arm():
    robot = Robot.load("panda")
    assert robot.nq == 7
    assert set(robot.locked) == {"panda_finger_joint1", "panda_finger_joint2"}
    locked = Robot.load("panda", locked={"panda_joint7": 0.5})
    assert locked.nq == 6 and "panda_joint7" not in locked.joint_names


def test_jacobian_matches_finite_differences(table1_robot):
    rng = np.random.default_rng(5)
    q = rng.uniform(table1_robot.lower, table1_robot.upper)
    J = table1_robot.jacobian(q)
    h = 1e-7
    fd = np.column_stack(
        [(table1_robot.fk(q + h * e) - table1_robot.fk(q - h * e)) / (2 * h) for e in np.eye(5)]
    )
    assert np.allclose(J, fd, atol=1e-7)


def test_unknown_frame_lists_valid_frames():
    with pytest.raises(FrameError) as info:
        Robot.load("ur5", ee_frame="tool9")
    assert "tool0" in str(info.value) and "tool9" in str(info.value)


def test_unknown_robot_name_suggests():
    with pytest.raises(RobotError, match="did you mean 'panda'"):
        Robot.load("pand")


def test_unknown_locked_joint():
    with pytest.raises(RobotError, match="unknown joint 'elbow'"):
        Robot.load("ur5", locked={"elbow": 0.0})
