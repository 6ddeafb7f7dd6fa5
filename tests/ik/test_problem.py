"""IKProblem: the Eq. 5 cost and its variants against hand computations; input validation."""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.errors import InputError
from swarmplan.ik import IKProblem


@pytest.fixture(scope="module")
def problem(table1_robot):
    target = np.array([0.4, 0.0, 0.06])
    return IKProblem.build(table1_robot, target, np.deg2rad([-80, 30, -30, -45, -80]))


def test_eq5_cost_is_error_in_mm_plus_ten_times_radians(problem, table1_robot):
    rng = np.random.default_rng(1)
    Q = problem.sample(rng, 7)
    cost, err = problem.evaluate(Q)
    for q, c, e in zip(Q, cost, err, strict=True):
        p = table1_robot.fk(q)  # Pinocchio FK, independent of fk_batch
        e_ref = np.linalg.norm(p - problem.target)
        assert e == pytest.approx(e_ref, abs=1e-12)
        assert c == pytest.approx(e_ref * 1e3 + 10 * np.abs(q - problem.previous).sum(), rel=1e-12)


def test_cost_at_a_table2_row_matches_its_printed_error(problem):
    # Table 2 row 1 reaches target 1 with 0.0030 mm error (Table 3) from the Initial row.
    q = np.deg2rad([0.000, 13.492, -11.141, -11.045, -49.557])
    cost, err = problem.evaluate(q[None])
    assert err[0] * 1e3 == pytest.approx(0.0030, abs=0.003)
    assert cost[0] - err[0] * 1e3 == pytest.approx(10 * np.deg2rad(179.765), abs=1e-3)


def test_l2_and_joint_weights(table1_robot):
    prev = np.zeros(5) + np.deg2rad([0, 30, 0, 0, 0])
    w = np.array([1.0, 2.0, 0.0, 1.0, 3.0])
    p = IKProblem.build(
        table1_robot, [0.3, 0, 0.1], prev, movement_norm="l2", joint_weights=w, movement_weight=4
    )
    q = prev + np.array([0.1, -0.2, 0.5, 0.0, 0.05])
    d = w * np.abs(q - prev)
    assert p.movement(q[None])[0] == pytest.approx(np.sqrt((d * d).sum()))
    p1 = IKProblem.build(table1_robot, [0.3, 0, 0.1], prev, joint_weights=w)
    assert p1.movement(q[None])[0] == pytest.approx(d.sum())
    e = np.linalg.norm(table1_robot.fk(q) - [0.3, 0, 0.1])
    assert p.cost(q[None])[0] == pytest.approx(e * 1e3 + 4 * np.sqrt((d * d).sum()))


def test_clearance_penalty_with_an_analytic_clearance(table1_robot):
    # Clearance = distance of the end effector from a sphere of radius 50 mm at (300, 0, 60) mm.
    centre, radius = np.array([0.3, 0.0, 0.06]), 0.05

    def clearance(Q):
        return np.linalg.norm(table1_robot.fk_batch(Q) - centre, axis=1) - radius

    prev = np.deg2rad([0, 30, 0, 0, 0])
    p = IKProblem.build(
        table1_robot,
        [0.4, 0, 0.06],
        prev,
        clearance=clearance,
        link_margin=0.2,
        clearance_weight=100.0,
    )
    plain = IKProblem.build(table1_robot, [0.4, 0, 0.06], prev)
    Q = p.sample(np.random.default_rng(3), 50)
    d = clearance(Q)
    expected = plain.cost(Q) + 100.0 * np.maximum(0.2 - d, 0) * 1e3
    assert np.allclose(p.cost(Q), expected)
    assert np.any(d < 0.2) and np.any(d > 0.2)

    # With the margin test, the clearance is asked only for the configurations that fail it,
    # and the penalty is the same.
    asked = []

    def counted(Q):
        asked.append(len(Q))
        return clearance(Q)

    tested = IKProblem.build(
        table1_robot,
        [0.4, 0, 0.06],
        prev,
        clearance=counted,
        link_margin=0.2,
        clearance_weight=100.0,
        keeps_margin=lambda Q: clearance(Q) >= 0.2,
    )
    np.testing.assert_array_equal(tested.cost(Q), p.cost(Q))
    assert asked == [int((d < 0.2).sum())]


def test_start_outside_limits_is_a_clear_input_error(table1_robot):
    with pytest.raises(InputError, match=r"start\[4\].*outside joint 'joint5'.*limits"):
        IKProblem.build(table1_robot, [0.3, 0, 0.1], np.deg2rad([0, 30, 0, 0, -95]))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"target": [0.1, 0.2]}, "target must be 3 finite numbers"),
        ({"target": [0.1, np.nan, 0]}, "target must be 3 finite numbers"),
        ({"previous": np.zeros(4)}, "5 finite values"),
        ({"movement_norm": "l3"}, "unknown movement norm"),
        ({"joint_weights": [1, 1, 1, 1, -1]}, "joint_weights"),
        ({"tolerance": 0.0}, "tolerance must be a positive"),
    ],
)
def test_bad_inputs(table1_robot, kwargs, match):
    args = {"target": [0.3, 0, 0.1], "previous": np.deg2rad([0, 30, 0, 0, 0])}
    args.update(kwargs)
    target, previous = args.pop("target"), args.pop("previous")
    with pytest.raises(InputError, match=match):
        IKProblem.build(table1_robot, target, previous, **args)


def test_reflect_keeps_inside_and_mirrors(problem):
    lo, hi = problem.lower, problem.upper
    Q = np.vstack([hi + 0.1, lo - 0.2, hi + 100.0])
    out = problem.keep_inside(Q.copy(), "reflect")
    assert np.allclose(out[0], hi - 0.1) and np.allclose(out[1], lo + 0.2)
    assert np.all(out >= lo) and np.all(out <= hi)
    assert np.allclose(problem.keep_inside(Q.copy(), "clip")[0], hi)
