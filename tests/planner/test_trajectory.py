"""The trajectory stage: smooth paths re-checked as executed, fallbacks, dwells, the cycle.

Independent references: coal distances of ``tests/independent`` (its own URDF parser, FK and
geometry) along the timed paths, and sums and positions recomputed from the timed motions.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np
import pytest

from swarmplan.planner.motions.assemble import checked_motion
from swarmplan.planner.timing.methods import time_parametrize
from swarmplan.planner.timing.timed_plan import chord_allowance, time_plan
from swarmplan.planner.world import World, joint_limits
from swarmplan.scene import Scene, load_scene
from tests.helpers import SCENES
from tests.independent.robot_model import Kinematics
from tests.independent.robots import load_robot
from tests.independent.scene_file import read_scene
from tests.independent.world import ArmWorld

DEG = np.pi / 180
# A free motion of the paper arm around cylinder A (found by a seeded random search): its
# polyline keeps 6.55 mm (independent dense sampling), but a blend of its corner with a 0.3 rad
# budget sweeps link 4 into the cylinder's 1 mm margin.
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


@dataclass(frozen=True)
class Cell:
    scene: Scene
    world: World


def context(**plan_settings) -> Cell:
    scene = load_scene(SCENES / "paper.toml")
    scene = replace(
        scene,
        collision=replace(scene.collision, link_margin=1e-3),
        plan=replace(scene.plan, **plan_settings),
    )
    return Cell(scene, World.from_scene(scene))


@pytest.fixture(scope="module")
def world() -> ArmWorld:
    spec = read_scene(SCENES / "paper.toml")
    kin = Kinematics(load_robot(spec.robot, spec.path.parent), [f"joint{i}" for i in range(1, 6)])
    return ArmWorld(kin, spec.obstacles)


def _min_distance(world: ArmWorld, Q: np.ndarray) -> float:
    """Independent: the smallest link–obstacle distance over configurations Q, in chunks [m]."""
    return min(world.check(Q[i : i + 500], 0.0).min_distance for i in range(0, len(Q), 500))


def min_clearance_of_polyline(world: ArmWorld, waypoints: np.ndarray, n: int = 4000) -> float:
    """Independent: the smallest link–obstacle distance along a joint-space polyline [m]."""
    return _min_distance(
        world, np.concatenate([np.linspace(a, b, n) for a, b in itertools.pairwise(waypoints)])
    )


def min_clearance(world: ArmWorld, timed, n: int = 4001) -> float:
    """Independent: the smallest link–obstacle distance along a timed path, n samples [m]."""
    return _min_distance(world, timed.sample(np.linspace(0.0, timed.duration_s, n))[0])


def test_a_blend_that_cuts_into_a_cylinder_is_rejected(world):
    ctx = context(timing_deviation=0.3)
    limits = joint_limits(ctx.scene)
    motion = checked_motion(ctx.world, ctx.scene.plan.line_tolerance, None, None, "free", AROUND_A)
    # the checker's bound is a lower bound of the independent clearance, and not a loose one
    polyline = min_clearance_of_polyline(world, AROUND_A)
    assert polyline == pytest.approx(6.55e-3, abs=5e-5)
    assert motion.clear and polyline - 1.5e-3 <= motion.clearance_bound <= polyline + 1e-9
    (timing,) = time_plan(ctx.world, ctx.scene.plan, (motion,)).motions
    # the 0.3 rad blend was tried and rejected, with the reason
    (rejected,) = timing.rejected
    assert (rejected.method, rejected.budget_rad) == ("toppra-blend", 0.3)
    assert "link4" in rejected.reason and "cylinder A" in rejected.reason
    bad = time_parametrize(AROUND_A, limits, method="toppra-blend", max_deviation=0.3)
    assert bad.duration_s == pytest.approx(rejected.duration_s)
    assert min_clearance(world, bad) < 1e-3  # it does come within link_margin (0.13 mm)
    # the blend with a tenth of the budget passes, and keeps link_margin (independently)
    assert (timing.method, timing.timed.max_deviation_rad) == ("toppra-blend", pytest.approx(0.03))
    assert timing.checked_samples > 0
    independent = min_clearance(world, timing.timed)
    assert 1e-3 <= timing.clearance_bound <= independent + 1e-9
    # still faster than stopping at the corner
    exact = time_parametrize(AROUND_A, limits, method="polyline-rest")
    assert timing.duration_s < exact.duration_s


def test_polyline_rest_when_asked_or_when_the_motion_is_not_clear():
    ctx = context(timing="polyline-rest")
    motion = checked_motion(ctx.world, ctx.scene.plan.line_tolerance, None, None, "free", AROUND_A)
    (timing,) = time_plan(ctx.world, ctx.scene.plan, (motion,)).motions
    assert timing.method == "polyline-rest" and timing.rejected == ()
    assert timing.clearance_bound == motion.clearance_bound
    # a motion through the cylinder: executed exactly as checked, never smoothed
    ctx = context()
    through = np.array([[60, 20, 30, -20, 0], [60, 60, -30, -10, 0], [40, 60, -30, -10, 0]]) * DEG
    motion = checked_motion(ctx.world, ctx.scene.plan.line_tolerance, None, None, "free", through)
    assert not motion.clear
    (timing,) = time_plan(ctx.world, ctx.scene.plan, (motion,)).motions
    assert timing.method == "polyline-rest"


def test_cycle_dwells_once_at_each_target_and_chains_the_motions():
    ctx = context(dwell=1.5, timing_deviation=0.01)
    scene = ctx.scene
    limits = joint_limits(scene)
    rng = np.random.default_rng(4)
    q = [scene.start, *rng.uniform(scene.robot.lower, scene.robot.upper, (2, 5))]
    legs = [  # start → 0 → 1 → 0 (closed tour's return) → reconfigure at 0
        (None, 0, [q[0], 0.5 * (q[0] + q[1]) + 0.1, q[1]]),
        (0, 1, [q[1], q[2]]),
        (1, 0, [q[2], 0.5 * (q[1] + q[2]) - 0.1, q[1]]),
        (0, 0, [q[1], q[1] + 0.05]),
    ]
    motions = tuple(
        checked_motion(ctx.world, ctx.scene.plan.line_tolerance, a, b, "free", np.array(W))
        for a, b, W in legs
    )
    trajectory = time_plan(ctx.world, ctx.scene.plan, motions)
    dwells = [m.dwell_s for m in trajectory.motions]
    assert dwells == [1.5, 1.5, 0.0, 0.0]  # targets 0 and 1, once each
    durations = [m.duration_s for m in trajectory.motions]
    assert trajectory.cycle_time_s == pytest.approx(sum(durations) + 3.0, rel=1e-12)
    starts = np.cumsum([0.0, *(d + w for d, w in zip(durations, dwells, strict=True))])[:-1]
    assert [m.start_s for m in trajectory.motions] == pytest.approx(starts.tolist())
    # at every motion's start and end (and through the dwell) the arm is at its waypoint, at rest
    for motion, timing in zip(motions, trajectory.motions, strict=True):
        W = motion.waypoints
        t = np.array([timing.start_s, timing.end_s, timing.end_s + timing.dwell_s])
        q_at, qd_at, _, index = trajectory.sample(t)
        np.testing.assert_allclose(q_at[1:], [W[-1], W[-1]], atol=1e-12)
        np.testing.assert_allclose(q_at[0], W[0], atol=1e-9)
        assert np.abs(qd_at[1:]).max() < 1e-9  # (start + duration rounds: 1e-15 rad/s)
    # uniform samples: every period, to just past the cycle, the final configuration at rest
    t, q_all, qd, qdd, index = trajectory.sample_uniform(100.0)
    assert np.allclose(np.diff(t), 0.01) and t[0] == 0.0
    assert trajectory.cycle_time_s <= t[-1] < trajectory.cycle_time_s + 0.01
    np.testing.assert_array_equal(q_all[-1], motions[-1].waypoints[-1])
    assert (np.abs(qd) <= limits.velocity * (1 + 1e-9)).all()
    assert (np.abs(qdd) <= limits.acceleration * (1 + 1e-9)).all()
    assert index.tolist() == sorted(index.tolist())


def test_allowance_is_a_tenth_of_the_finer_check():
    ctx = context()  # link margin 1 mm → step 0.5 mm; line tolerance 1 mm
    assert chord_allowance(ctx.world.link_margin, ctx.scene.plan.line_tolerance) == pytest.approx(
        5e-5
    )


def test_joint_limits_along_smooth_paths(world):
    # joint 5 rises to its 80° limit and stays there: the blend keeps it (it lies in the convex
    # hull of the waypoints), the natural spline overshoots to 81.2° and is rejected
    W = (
        np.array(
            [
                [-80, 30, -30, -45, 40],
                [-60, 40, -20, -30, 80],
                [-40, 50, -10, -20, 80],
                [-20, 60, 0, -10, 80],
            ]
        )
        * DEG
    )
    kin = world.kin  # limits read from the URDF by the independent model
    for timing, method in (("auto", "toppra-blend"), ("toppra-spline", "polyline-rest")):
        ctx = context(timing=timing)
        limits = joint_limits(ctx.scene)
        motion = checked_motion(ctx.world, ctx.scene.plan.line_tolerance, None, None, "free", W)
        assert motion.clear
        (chosen,) = time_plan(ctx.world, ctx.scene.plan, (motion,)).motions
        assert chosen.method == method
        Q = chosen.timed.sample(np.linspace(0, chosen.duration_s, 20_001))[0]
        assert kin.within_limits(Q, tol=1e-12).all()
        assert np.rad2deg(Q[:, 4].max()) == pytest.approx(80.0, abs=1e-9)
    (rejected,) = chosen.rejected
    assert rejected.reason == "leaves joint joint5's position limits"
    spline = time_parametrize(W, limits, method="toppra-spline")
    Q = spline.sample(np.linspace(0, spline.duration_s, 20_001))[0]
    assert np.rad2deg(Q[:, 4].max()) == pytest.approx(81.18, abs=0.01)
    assert not kin.within_limits(Q).all()
