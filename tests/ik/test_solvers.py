"""QPSO, PSO and DLS: inside the limits, seeded, batched, sub-micrometre after refinement."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmplan.ik import (
    DLSSettings,
    IKProblem,
    PSOSettings,
    QPSOSettings,
    solve_dls,
    solve_pso,
    solve_qpso,
)
from swarmplan.robot import Robot

TOL = 1e-9  # 1e-6 mm


@pytest.fixture(scope="module")
def ur5():
    return Robot.load("ur5")


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


def _random_problems(robot, n, seed):
    rng = np.random.default_rng(seed)
    goals = rng.uniform(robot.lower, robot.upper, (n, robot.nq))
    starts = rng.uniform(robot.lower, robot.upper, (n, robot.nq))
    return [IKProblem.build(robot, robot.fk(g), s) for g, s in zip(goals, starts, strict=True)]


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    alpha=st.floats(0.2, 3.0),
    bounds=st.sampled_from(["reflect", "clip"]),
    x=st.floats(-0.5, 0.5),
    y=st.floats(-0.5, 0.5),
    z=st.floats(-0.3, 0.6),
)
def test_qpso_never_leaves_the_limits(table1_robot, seed, alpha, bounds, x, y, z):
    # A large α throws particles far out: every one must come back inside, refined or not.
    problem = IKProblem.build(table1_robot, [x, y, z], np.deg2rad([-80, 30, -30, -45, -80]))
    s = QPSOSettings(particles=12, iterations=15, alpha=alpha, bounds=bounds, patience=100)
    seen = []
    original = table1_robot.fk_batch

    def spy(Q):
        seen.append(np.array(Q))
        return original(Q)

    table1_robot.fk_batch = spy
    try:
        for refine in (False, True):
            r = solve_qpso(problem, s.with_refine(enabled=refine, restarts=2), seed)
            assert np.all(r.q >= problem.lower) and np.all(r.q <= problem.upper)
        pso = PSOSettings(particles=12, iterations=15, vmax_fraction=2.0)
        r = solve_pso(problem, replace(pso, refine=replace(pso.refine, restarts=2)), seed)
        assert np.all(r.q >= problem.lower) and np.all(r.q <= problem.upper)
    finally:
        del table1_robot.fk_batch
    visited = np.vstack(seen)
    assert np.all(visited >= problem.lower) and np.all(visited <= problem.upper)


def test_qpso_evaluates_the_swarm_with_one_fk_batch_per_iteration(table1_robot):
    problem = IKProblem.build(table1_robot, [0.3, 0.1, 0.2], np.deg2rad([0, 30, 0, 0, 0]))
    calls = []
    original = table1_robot.fk_batch

    def spy(Q):
        calls.append(len(Q))
        return original(Q)

    table1_robot.fk_batch = spy
    try:
        s = QPSOSettings(particles=40, iterations=25, patience=1000)
        r = solve_qpso(problem, s.with_refine(enabled=False), 3)
    finally:
        del table1_robot.fk_batch
    # initial swarm + one call per iteration + one for the final error
    assert r.iterations == 25 and calls[:26] == [40] * 26
    assert r.evaluations == 40 * 26


def test_qpso_is_seeded_and_its_history_never_increases(table1_robot):
    problem = IKProblem.build(
        table1_robot, [0.265, 0.052, 0.115], np.deg2rad([0, 13, -11, -11, -49])
    )
    s = QPSOSettings(particles=30, iterations=80).with_refine(enabled=False)
    a, b = solve_qpso(problem, s, 7), solve_qpso(problem, s, 7)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.history, b.history)
    assert np.all(np.diff(a.history) <= 0)
    assert a.cost == pytest.approx(a.history[-1])
    c = solve_qpso(problem, s, 8)
    assert not np.array_equal(a.q, c.q)


def test_qpso_paper_preset_alone_reaches_the_papers_precision(paper_scene):
    # The paper reports 1e-3 mm-level errors from QPSO alone (Table 3: 0.00095–0.0050 mm).
    problem = IKProblem.build(paper_scene.robot, paper_scene.targets[0], paper_scene.start)
    r = solve_qpso(problem, QPSOSettings.paper().with_refine(enabled=False), 0)
    assert r.error * 1e3 < 0.05
    assert r.iterations < 1000  # stopped by the 0.001° rule
    refined = solve_qpso(problem, QPSOSettings.paper(), 0)
    assert refined.error_before_refinement == pytest.approx(r.error)
    assert refined.error * 1e3 <= 1e-6


def test_decreasing_alpha_runs(table1_robot):
    problem = IKProblem.build(table1_robot, [0.3, 0.1, 0.2], np.deg2rad([0, 30, 0, 0, 0]))
    s = QPSOSettings(particles=20, iterations=50, alpha=1.2, alpha_end=0.4)
    r = solve_qpso(problem, s, 0)
    assert r.reached and r.error <= TOL


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_every_solver_reaches_random_reachable_targets(name, request):
    robot = request.getfixturevalue(name)
    problems = _random_problems(robot, 25, seed=11)
    solvers = [
        lambda p, k: solve_qpso(p, QPSOSettings.fast(), k),
        lambda p, k: solve_pso(p, PSOSettings.fast(), k),
        lambda p, k: solve_dls(p, DLSSettings(), k),
    ]
    for solve in solvers:
        for k, p in enumerate(problems):
            r = solve(p, k)
            assert r.reached and r.error <= TOL, (r.solver, k, r.error)
            assert robot.within_limits(r.q)
            # independent check with Pinocchio FK
            assert np.linalg.norm(robot.fk(r.q) - p.target) <= TOL


def test_movement_stage_never_moves_more_than_plain_projection(ur5):
    problems = _random_problems(ur5, 15, seed=5)
    base = QPSOSettings.fast()
    plain = base.with_refine(minimize_movement=False, from_previous=False)
    lower = 0
    for k, p in enumerate(problems):
        a, b = solve_qpso(p, base, k), solve_qpso(p, plain, k)
        assert a.reached and b.reached
        assert a.movement <= b.movement + 1e-9
        lower += a.movement < b.movement - 1e-3
    assert lower >= 10  # the polish helps on most targets


def test_polish_finds_the_least_movement_point_on_a_planar_two_link_case(table1_robot):
    # Only joint 2 can move (others weighted heavily): the target reachable by joint 2 alone
    # from the previous configuration must be reached by moving joint 2 alone.
    prev = np.deg2rad([0.0, 40.0, -20.0, 10.0, 5.0])
    q_goal = prev.copy()
    q_goal[1] = np.deg2rad(70.0)
    problem = IKProblem.build(
        table1_robot, table1_robot.fk(q_goal), prev, joint_weights=[50, 1, 50, 50, 50]
    )
    r = solve_qpso(problem, QPSOSettings.fast(), 0)
    assert r.reached
    assert np.allclose(r.q, q_goal, atol=1e-6)


def test_target_outside_the_workspace_is_unreachable_with_the_residual(table1_robot):
    # Reach from the shoulder (0, 0, 60) mm is 200 + 120 + 60 + 50 = 430 mm, straight out at
    # θ2…θ5 = 0 (inside the limits): a target 2000 mm out is 1570 mm from the workspace.
    problem = IKProblem.build(table1_robot, [2.0, 0.0, 0.06], np.deg2rad([0, 30, 0, 0, 0]))
    for r, slack_mm in (
        (solve_qpso(problem, QPSOSettings.fast(), 0), 1e-3),
        (solve_pso(problem, PSOSettings.fast(), 0), 1e-3),
        # plain DLS creeps towards the stretched (singular) arm: only close
        (solve_dls(problem, DLSSettings(restarts=5), 0), 5.0),
    ):
        assert not r.reached
        assert 1570.0 - 1e-6 <= r.error * 1e3 <= 1570.0 + slack_mm
        assert table1_robot.within_limits(r.q)


def test_target_reachable_only_outside_the_limits_is_unreachable(table1_robot):
    # Narrow joint 1 to [0°, 10°]: a target at azimuth 90° cannot be reached.
    lo, hi = table1_robot.lower, table1_robot.upper
    lo[0], hi[0] = 0.0, np.deg2rad(10.0)
    q = np.deg2rad([90.0, 40.0, -20.0, 10.0, 5.0])
    problem = IKProblem.build(
        table1_robot, table1_robot.fk(q), np.deg2rad([5, 30, 0, 0, 0]), lower=lo, upper=hi
    )
    r = solve_qpso(problem, replace(QPSOSettings.fast()).with_refine(restarts=5), 0)
    assert not r.reached and r.error > 0.01
    assert 0.0 <= r.q[0] <= np.deg2rad(10.0)


def test_clearance_callable_steers_the_solution(paper_scene):
    # Analytic "clearance": joint 4's angle [rad] must stay ≥ 0.3. The free least-movement
    # solution for target 1 has θ4 = 0, so the clearance must change the answer.
    def clearance(Q):
        return np.atleast_2d(Q)[:, 3].copy()

    free = IKProblem.build(paper_scene.robot, paper_scene.targets[0], paper_scene.start)
    guarded = IKProblem.build(
        paper_scene.robot,
        paper_scene.targets[0],
        paper_scene.start,
        clearance=clearance,
        link_margin=0.3,
    )
    r_free = solve_qpso(free, QPSOSettings.fast(), 0)
    assert abs(r_free.q[3]) < 1e-6
    moves = []
    for seed in range(3):
        r = solve_qpso(guarded, QPSOSettings.fast(), seed)
        assert r.reached and r.error <= TOL
        assert r.q[3] >= 0.3 - 1e-8
        moves.append(r.movement)
    assert min(moves) >= r_free.movement
    assert max(moves) - min(moves) < 1e-6  # the same constrained optimum from every seed
