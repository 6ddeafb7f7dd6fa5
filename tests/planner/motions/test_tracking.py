"""The compiled lane tracking against the same algorithm written here in numpy and Pinocchio.

:func:`track_lanes` takes finite-difference Jacobians of its own compiled FK; the reference below
takes Pinocchio's FK and analytic Jacobian, and solves the damped normal equations with
``numpy.linalg.solve``. Each lane: a damped-least-squares step to the next point with a null-space
drift towards ``s + f_k (e − s)`` (capped per joint), a second step without drift, the joints
clipped to their limits; after the last rung, once no lane moves more than ``snap``, the rest
repeat the last nodes.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.planner.motions.tracking import track_lanes

Q0_DEG = np.array([0.000, 13.492, -11.141, -11.045, -49.557])  # Table 2, target 0
MAX_JOINT_STEP, DAMPING, SNAP = 0.03, 1e-6, 1e-6


class Arm:
    """Pinocchio's FK and position Jacobian of the end effector."""

    def __init__(self, robot):
        self.model = robot.model
        self.data = robot.model.createData()
        self.fid = robot.model.getFrameId(robot.ee_frame)

    def fk(self, q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.fid].translation.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.LOCAL_WORLD_ALIGNED)
        return J[:3].copy()

    def project(self, q: np.ndarray, p: np.ndarray) -> np.ndarray:
        for _ in range(50):
            e = p - self.fk(q)
            if np.linalg.norm(e) < 1e-13:
                break
            q = q + np.linalg.pinv(self.jacobian(q)) @ e
        return q


def dls(arm: Arm, q, p, z, lower, upper) -> np.ndarray:
    """One damped-least-squares step of q to p; with z, z moves the arm in the null space."""
    J = arm.jacobian(q)
    e = p - arm.fk(q) - (J @ z if z is not None else 0.0)
    dq = J.T @ np.linalg.solve(J @ J.T + DAMPING**2 * np.eye(3), e)
    return np.clip(q + dq + (z if z is not None else 0.0), lower, upper)


def reference_lanes(arm: Arm, S, E, points, rungs, lower, upper) -> np.ndarray:
    L, nq = S.shape
    nodes = np.empty((len(points), L, nq))
    Q = S.copy()
    nodes[0] = Q
    for k in range(1, len(points)):
        f = min(k / rungs, 1.0)
        moved = 0.0
        for lane in range(L):
            q = Q[lane].copy()
            z = S[lane] + f * (E[lane] - S[lane]) - q
            z *= min(1.0, MAX_JOINT_STEP / max(np.abs(z).max(), 1e-300))
            new = dls(arm, dls(arm, q, points[k], z, lower, upper), points[k], None, lower, upper)
            moved = max(moved, float(np.abs(new - q).max()))
            Q[lane] = new
        nodes[k] = Q
        if k > rungs and moved < SNAP:
            nodes[k + 1 :] = Q
            break
    return nodes


@pytest.fixture(scope="module")
def lanes(paper_scene):
    """Arm, lane starts and ends (every start × every end), and the segment's end points."""
    arm = Arm(paper_scene.robot)
    qa = np.deg2rad(Q0_DEG)
    qb = qa + np.deg2rad([2.0, 3.0, -2.0, 0.0, 0.0])
    p_a, p_b = arm.fk(qa), arm.fk(qb)
    starts = np.array([qa, arm.project(qa + np.deg2rad([0, 4, -6, 5, 0]), p_a)])
    ends = np.array([qb, arm.project(qb + np.deg2rad([0, -4, 6, -5, 0]), p_b)])
    S, E = np.repeat(starts, 2, axis=0), np.tile(ends, (2, 1))
    return arm, S, E, p_a, p_b


def points_of(p_a, p_b, rungs: int, settle: int) -> np.ndarray:
    line = [p_a + (k / rungs) * (p_b - p_a) for k in range(rungs + 1)]
    return np.array(line + [p_b] * settle)


def compiled(robot, S, E, points, rungs, lower, upper) -> np.ndarray:
    chain = robot.chain_arrays
    return track_lanes(
        np.ascontiguousarray(S),
        np.ascontiguousarray(E),
        np.ascontiguousarray(points),
        rungs,
        MAX_JOINT_STEP,
        DAMPING,
        SNAP,
        lower,
        upper,
        chain.revolute,
        chain.index,
        chain.affine,
        chain.tip,
    )


@pytest.mark.parametrize("rungs, settle", [(20, 30), (4, 40)], ids=["1mm", "5mm-settling"])
@pytest.mark.parametrize("capped", [False, True], ids=["arm-limits", "joint2-capped"])
def test_compiled_lanes_equal_the_numpy_recomputation(paper_scene, lanes, rungs, settle, capped):
    robot = paper_scene.robot
    arm, S, E, p_a, p_b = lanes
    lower, upper = robot.lower.copy(), robot.upper.copy()
    if capped:  # joint 2 may rise 0.5° of the 3° the lanes drift: the clip is exercised
        upper[1] = S[:, 1].max() + np.deg2rad(0.5)
    points = points_of(p_a, p_b, rungs, settle)
    nodes = compiled(robot, S, E, points, rungs, lower, upper)
    expected = reference_lanes(arm, S, E, points, rungs, lower, upper)
    assert nodes.shape == (len(points), len(S), robot.nq)
    np.testing.assert_array_equal(nodes[0], S)
    np.testing.assert_allclose(nodes, expected, rtol=0, atol=1e-8)
    assert (nodes >= lower).all() and (nodes <= upper).all()
    if capped:
        assert np.isclose(nodes[..., 1], upper[1], rtol=0, atol=1e-12).any()


@pytest.mark.parametrize("rungs, settle", [(20, 30), (4, 40)], ids=["1mm", "5mm-settling"])
def test_lanes_follow_the_points_and_end_in_their_end_configurations(
    paper_scene, lanes, rungs, settle
):
    robot = paper_scene.robot
    arm, S, E, p_a, p_b = lanes
    points = points_of(p_a, p_b, rungs, settle)
    nodes = compiled(robot, S, E, points, rungs, robot.lower, robot.upper)
    P = np.array([[arm.fk(q) for q in layer] for layer in nodes])
    assert np.linalg.norm(P - points[:, None], axis=2).max() < 1e-7  # Pinocchio FK
    np.testing.assert_allclose(nodes[-1], E, rtol=0, atol=1e-9)
    if rungs == 4:  # 5 mm rungs: the lanes are still drifting at p_b after the last one
        assert np.abs(nodes[rungs] - E).max() > MAX_JOINT_STEP
    # the null-space drift is capped: no joint moves much more than max_joint_step per point
    assert np.abs(np.diff(nodes, axis=0)).max() <= 1.5 * MAX_JOINT_STEP
