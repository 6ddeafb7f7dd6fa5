"""Whole-arm checks: pairs, clearances vs surface sampling, batching, self-collision, motions."""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.collision import ArmChecker, lever_arms, motion_samples, motion_step
from swarmplan.planner.world import arm_checker, build_obstacles
from swarmplan.scene import Box, Cylinder
from tests.paper_data import TABLE2_DEG

A = Cylinder("cylinder A", np.array([0.15, 0.21]), 0.02, 0.0, 0.25)
B = Cylinder("cylinder B", np.array([0.25, 0.10]), 0.02, 0.0, 0.20)
FOLDED = np.array([0.0, 0.0, 1.57, 2.35, 1.39])  # link 5 folded back onto link 3


@pytest.fixture(scope="module")
def robot():
    from swarmplan.robot import Robot
    from tests.helpers import ROBOTS

    return Robot.from_urdf(ROBOTS / "table1_arm.urdf", ee_frame="tool")


@pytest.fixture(scope="module")
def checker(robot):
    return ArmChecker(robot, build_obstacles([A, B]), link_margin=0.0)


# --- independent reference: sample the robot's collision surfaces ------------------------------
def surface_points(geometry, n_angle=96, spacing=2.5e-4):
    """Points on a coal Cylinder or Sphere surface in its own frame."""
    if hasattr(geometry, "halfLength"):  # cylinder along z
        r, h = geometry.radius, geometry.halfLength
        a = np.linspace(0, 2 * np.pi, n_angle, endpoint=False)
        z = np.linspace(-h, h, int(np.ceil(2 * h / spacing)) + 1)
        side = np.stack(np.broadcast_arrays(r * np.cos(a)[:, None], r * np.sin(a)[:, None], z), -1)
        rr = np.linspace(0, r, 25)
        caps = [
            np.stack(
                np.broadcast_arrays(rr[:, None] * np.cos(a), rr[:, None] * np.sin(a), s * h), -1
            )
            for s in (-1, 1)
        ]
        return np.concatenate([side.reshape(-1, 3), *(c.reshape(-1, 3) for c in caps)])
    r = geometry.radius
    k = np.arange(4000) + 0.5
    phi = np.arccos(1 - 2 * k / 4000)
    theta = np.pi * (1 + 5**0.5) * k
    return r * np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], 1)


def world_surface(robot, q):
    model, gm = robot.model, robot.collision_model
    data, gd = model.createData(), pin.GeometryData(gm)
    pin.updateGeometryPlacements(model, data, gm, gd, q)
    out = []
    for obj, M in zip(gm.geometryObjects, gd.oMg, strict=True):
        pts = surface_points(obj.geometry)
        out.append((model.frames[obj.parentFrame].name, pts @ M.rotation.T + M.translation))
    return out


def cylinder_distance(points, c):
    dr = np.hypot(points[:, 0] - c.center[0], points[:, 1] - c.center[1]) - c.radius
    mid, half = 0.5 * (c.z_min + c.z_max), 0.5 * (c.z_max - c.z_min)
    dz = np.abs(points[:, 2] - mid) - half
    return np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0)


# --- pairs ---------------------------------------------------------------------------------------
def test_pairs_skip_same_and_adjacent_joints(checker, robot):
    gm = checker.geometry_model
    n_rob = checker.n_robot_geoms
    self_pairs = [p for p in gm.collisionPairs if p.second < n_rob]
    joints = [g.parentJoint for g in gm.geometryObjects]
    for p in self_pairs:
        ja, jb = joints[p.first], joints[p.second]
        assert ja != jb and abs(ja - jb) >= 2  # a serial chain: adjacent = consecutive
    # Table-1 arm: 1 geometry on joint 0, 2 on each of joints 1..5 (the tool sphere on 5).
    assert [joints[:n_rob].count(j) for j in range(6)] == [1, 2, 2, 2, 2, 2]
    assert len(self_pairs) == 1 * 2 * 4 + 2 * 2 * 3 + 2 * 2 * 2 + 2 * 2 * 1  # 32
    assert len(gm.collisionPairs) - len(self_pairs) == 11 * 2


def test_srdf_disabled_pairs_are_removed():
    from swarmplan.robot import Robot

    ur5 = Robot.load("ur5")
    checker = ArmChecker(ur5, [])
    disabled = {
        frozenset((e.get("link1"), e.get("link2")))
        for e in ET.parse(ur5.srdf_path).getroot().iter("disable_collisions")
    }
    assert disabled
    gm, frames = checker.geometry_model, ur5.model.frames
    links = [frames[g.parentFrame].name for g in gm.geometryObjects]
    checked = {frozenset((links[p.first], links[p.second])) for p in gm.collisionPairs}
    assert checked and not checked & disabled
    # This one is not adjacent, so only the SRDF removes it.
    assert frozenset(("forearm_link", "wrist_2_link")) in disabled


# --- one configuration ---------------------------------------------------------------------
def test_min_distance_matches_surface_sampling(checker, robot):
    rng = np.random.default_rng(11)
    Q = rng.uniform(robot.lower, robot.upper, (400, robot.nq))
    near = Q[np.argsort(checker.check_batch(Q).min_distance)]
    near = [q for q in near if checker.check(q).min_distance > 1e-3][:12]
    assert len(near) == 12
    for q in near:
        c = checker.check(q)
        best, best_link = np.inf, None
        for link, pts in world_surface(robot, q):
            for cyl in (A, B):
                d = float(cylinder_distance(pts, cyl).min())
                if d < best:
                    best, best_link, best_obstacle = d, link, cyl.name
        # Sampling over-estimates the distance by at most a few µm at this density.
        assert best - 2e-5 <= c.min_distance <= best + 1e-8
        assert (c.link, c.obstacle) == (best_link, best_obstacle)


def test_start_of_paper_scene(paper_scene):
    checker = arm_checker(paper_scene)
    assert checker.link_margin == pytest.approx(0.005)
    c = checker.check(paper_scene.start)
    assert c.clear and not c.self_collision and c.min_distance > 0.1


def test_link_margin(robot):
    q = np.deg2rad(TABLE2_DEG[11])  # the paper's IK answer for target 11: link 3 ~2 mm from B
    loose = ArmChecker(robot, build_obstacles([A, B]), link_margin=0.0)
    tight = ArmChecker(robot, build_obstacles([A, B]), link_margin=0.005)
    c = loose.check(q)
    assert c.clear and 0 < c.min_distance < 0.005 and c.obstacle == "cylinder B"
    assert not tight.check(q).clear
    batch = np.stack([q, q])
    assert loose.check_batch(batch).clear.all()
    assert not tight.check_batch(batch).clear.any()  # the pool's margins are set too


def test_self_collision_names_both_links(checker, robot):
    c = checker.check(FOLDED)
    assert not c.clear and c.self_collision and {c.link, c.obstacle} == {"link3", "link5"}
    assert not checker.check_batch(FOLDED[None]).clear[0]
    # Independent check: a point of link 5's cylinder lies inside link 3's cylinder.
    gm = robot.collision_model
    data, gd = robot.model.createData(), pin.GeometryData(gm)
    pin.updateGeometryPlacements(robot.model, data, gm, gd, FOLDED)
    i3, i5 = gm.getGeometryId("link3_0"), gm.getGeometryId("link5_0")
    pts = surface_points(gm.geometryObjects[i5].geometry)
    world = pts @ gd.oMg[i5].rotation.T + gd.oMg[i5].translation
    local = (world - gd.oMg[i3].translation) @ gd.oMg[i3].rotation
    g3 = gm.geometryObjects[i3].geometry
    inside = (np.hypot(local[:, 0], local[:, 1]) < g3.radius) & (
        np.abs(local[:, 2]) < g3.halfLength
    )
    assert inside.any()


def test_batch_equals_one_by_one(robot):
    checker = ArmChecker(robot, build_obstacles([A, B]), link_margin=0.005, n_threads=2)
    rng = np.random.default_rng(5)
    Q = rng.uniform(robot.lower, robot.upper, (300, robot.nq))
    batch = checker.check_batch(Q)
    single = [checker.check(q) for q in Q]
    np.testing.assert_array_equal(batch.clear, [c.clear for c in single])
    # Equal up to GJK's tolerance (its warm start depends on the previous query).
    np.testing.assert_allclose(batch.min_distance, [c.min_distance for c in single], atol=1e-8)
    assert 0 < batch.clear.sum() < len(Q)  # both outcomes occur
    assert np.isnan(checker.check_batch(Q[:3], distances=False).min_distance).all()


def test_no_obstacles(robot):
    checker = ArmChecker(robot, [])
    assert checker.check(np.zeros(5)).min_distance == np.inf
    assert checker.check_batch(np.zeros((2, 5))).clear.all()


# --- motions -------------------------------------------------------------------------------
def test_lever_arms_of_table1_arm(robot):
    # From joint k the farthest collision point is the tool sphere (radius 6 mm) at the end of
    # the stretched chain: L5 = a5 + 6, L4 = a4 + L5, ..., L1 = d1 + L2 (DH lengths, mm).
    expected = np.array([60 + 200 + 120 + 60 + 50, 200 + 120 + 60 + 50, 120 + 60 + 50, 110, 50])
    np.testing.assert_allclose(lever_arms(robot), (expected + 6) * 1e-3, atol=1e-12)


def geometry_points(robot, Q):
    """World positions (K, P, 3) of the AABB corners and centres of every collision geometry."""
    model, gm = robot.model, robot.collision_model
    data, gd = model.createData(), pin.GeometryData(gm)
    local = []
    for obj in gm.geometryObjects:
        g = obj.geometry.clone()
        g.computeLocalAABB()
        lo, hi = g.aabb_local.min_, g.aabb_local.max_
        corners = np.array(
            [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        local.append(np.vstack([corners, 0.5 * (lo + hi)]))
    out = np.empty((len(Q), sum(len(p) for p in local), 3))
    for k, q in enumerate(Q):
        pin.updateGeometryPlacements(model, data, gm, gd, q)
        out[k] = np.vstack(
            [p @ M.rotation.T + M.translation for p, M in zip(local, gd.oMg, strict=True)]
        )
    return out


@pytest.mark.slow
@pytest.mark.parametrize("link_margin", [0.0, 0.005])
def test_samples_keep_every_point_within_step(robot, link_margin):
    rng = np.random.default_rng(int(link_margin * 1e4))
    W = rng.uniform(robot.lower, robot.upper, (3, robot.nq))
    step = motion_step(link_margin)
    Q, seg, t = motion_samples(W, lever_arms(robot), step)
    assert np.all(np.diff(seg) >= 0) and t[0] == 0 and np.allclose(Q[-1], W[-1])
    # Path length of each point between consecutive samples, measured on a 6x finer grid.
    sub = 6
    fine = np.vstack(
        [
            (
                Q[:-1, None] + (Q[1:] - Q[:-1])[:, None] * (np.arange(sub) / sub)[None, :, None]
            ).reshape(-1, robot.nq),
            Q[-1:],
        ]
    )
    P = geometry_points(robot, fine)
    hops = np.linalg.norm(np.diff(P, axis=0), axis=2)  # (K*sub, points)
    per_interval = hops.reshape(len(Q) - 1, sub, -1).sum(axis=1)
    assert per_interval.max() <= step
    assert per_interval.max() > 0.3 * step  # the bound is not absurdly loose


def test_thin_plate_is_not_tunnelled(robot):
    # A 1 mm plate across the path of the stretched arm swinging about joint 1.
    plate = Box("plate", np.array([0.35, 0.0, 0.06]), np.array([0.05, 0.001, 0.05]), np.zeros(3))
    checker = ArmChecker(robot, build_obstacles([plate]), link_margin=0.0)
    qa, qb = np.array([-0.31, 0, 0, 0, 0.0]), np.array([0.29, 0, 0, 0, 0.0])
    assert checker.check_batch(np.linspace(qa, qb, 4)).clear.all()  # coarse sampling misses
    m = checker.motion_clear(np.stack([qa, qb]))
    assert not m.clear and m.first_collision is not None
    hit = m.first_collision
    assert hit.segment == 0 and hit.obstacle == "plate" and not hit.self_collision
    # Contact begins when a link (radius 10 mm) reaches the plate: |θ| ≈ 10.5 mm / 0.38 m.
    theta = qa[0] + hit.t * (qb[0] - qa[0])
    assert -0.04 < theta < 0.0
    assert m.min_clearance < 0 and m.step == 1e-3


def test_first_collision_names_the_segment(robot):
    plate = Box("plate", np.array([0.35, 0.0, 0.06]), np.array([0.05, 0.001, 0.05]), np.zeros(3))
    checker = ArmChecker(robot, build_obstacles([plate]), link_margin=0.004)
    W = np.array([[-0.6, 0.3, 0, 0, 0], [-0.3, 0.0, 0, 0, 0], [0.3, 0.0, 0, 0, 0]])
    m = checker.motion_clear(W)
    assert not m.clear and m.first_collision.segment == 1 and 0 < m.first_collision.t < 1
    assert m.step == pytest.approx(0.002)
    clear = checker.motion_clear(W[:2])
    assert clear.clear and clear.first_collision is None
    ends = checker.check_batch(W[:2]).min_distance
    assert clear.min_clearance <= ends.min() + 1e-12
    # The proven bound (interval bounds on lower bounds or exact clearances, bisected where
    # weak) keeps link_margin and is at most the samples' (exact) minimum.
    assert checker.link_margin <= clear.clearance_bound <= clear.min_clearance


def test_proven_clearance_bound_holds_at_any_density(robot):
    """Sampled 200x more densely (independent of the interval bounds), no point of a clear
    motion is closer than its proven bound; a motion grazing the margin is bisected, not
    accepted on its samples."""
    plate = Box("plate", np.array([0.35, 0.0, 0.06]), np.array([0.05, 0.001, 0.05]), np.zeros(3))
    for margin in (0.0, 0.004):
        checker = ArmChecker(robot, build_obstacles([plate]), link_margin=margin)
        W = np.array([[-0.6, 0.3, 0, 0, 0], [-0.3, 0.0, 0, 0, 0], [-0.12, 0.0, 0.2, 0, 0]])
        m = checker.motion_clear(W)
        assert m.clear and m.clearance_bound >= margin
        dense = np.vstack([np.linspace(a, b, 4001) for a, b in itertools.pairwise(W)])
        d = checker.check_batch(dense).min_distance
        assert d.min() >= m.clearance_bound - 1e-12


def test_paper_motion_through_table2(paper_scene):
    """The paper's IK answers, visited in Table 3's order: the whole arm is checked densely."""
    checker = arm_checker(paper_scene)
    W = np.vstack([paper_scene.start, np.deg2rad(TABLE2_DEG)])
    m = checker.motion_clear(W)
    assert m.samples > 1000 and m.step == pytest.approx(0.0025)
    # The paper never checks its links: with 10 mm links its own answers reach the cylinders.
    assert not m.clear and m.first_collision.obstacle in ("cylinder A", "cylinder B")


@pytest.mark.slow
def test_coarse_to_fine_check_is_sound_and_complete(robot):
    """``motion_is_clear`` (inflated booleans, coarse to fine) on seeded random motions through
    clutter: whatever it proves clear keeps the margin at 10x denser samples (exact distances),
    and every motion the exact check proves clear it proves too."""
    shapes = [
        Box("wall", np.array([0.15, 0.0, 0.15]), np.array([0.02, 0.4, 0.3]), np.zeros(3)),
        Cylinder("post", np.array([0.15, -0.2]), 0.05, 0.0, 0.3),
    ]
    margin = 0.004
    checker = ArmChecker(robot, build_obstacles(shapes), link_margin=margin)
    rng = np.random.default_rng(11)
    verdicts = []
    for _ in range(30):
        W = rng.uniform(robot.lower, robot.upper, size=(1, robot.nq))
        W = np.vstack([W, W + rng.normal(0.0, 0.5, size=(2, robot.nq)).cumsum(axis=0)])
        W = np.clip(W, robot.lower, robot.upper)
        fast, segment = checker.motion_is_clear(W)
        exact = checker.motion_clear(W).clear
        if exact:
            assert fast
        if not fast:  # the segment it names fails on its own
            assert 0 <= segment < len(W) - 1
            assert not checker.motion_clear(W[segment : segment + 2]).clear
        if fast:
            Q, _, _ = motion_samples(W, checker.lever_arms, motion_step(margin) / 10)
            check = checker.check_batch(Q)
            assert check.clear.all() and check.min_distance.min() >= margin - 1e-9
        verdicts.append(fast)
    assert 5 <= sum(verdicts) <= 25  # both verdicts are exercised


def test_a_motion_whose_samples_would_not_fit_in_memory_is_refused_before_they_are_made():
    # a 6-joint arm with 1 km lever arms turning each joint once, at the 0.05 mm step: 7.5e8
    # samples (192 GB); a metre-sized arm's motion fits
    from swarmplan.collision.motion import MIN_STEP
    from swarmplan.errors import InputError

    W = np.array([np.zeros(6), np.full(6, 2 * np.pi)])
    with pytest.raises(InputError, match=r"collision\.link_margin: checking a motion that sweeps"):
        motion_samples(W, np.full(6, 1000.0), MIN_STEP)
    Q, _, _ = motion_samples(W, np.full(6, 0.5), MIN_STEP)
    assert len(Q) == int(np.ceil(6 * 0.5 * 2 * np.pi / MIN_STEP)) + 1


def test_the_checks_are_counted(checker):
    from swarmplan.collision import queries

    rng = np.random.default_rng(5)
    lo, hi = checker.robot.lower, checker.robot.upper
    pairs = len(checker._distance_model.collisionPairs)
    before = queries.COUNT.copy()
    checker.check_batch(rng.uniform(lo, hi, (3, len(lo))))  # a small batch: every pair computed
    assert queries.since(before) == queries.QueryCount(3, 3 * pairs)
    before = queries.COUNT.copy()
    Q = rng.uniform(lo, hi, (200, len(lo)))
    checker.check_batch(Q, distances=False)
    checker.is_clear(Q[0])
    assert queries.since(before) == queries.QueryCount(201, 0)
    before = queries.COUNT.copy()
    checker.check_batch(Q)  # bounds skip most pairs: between one and all of them per config
    made = queries.since(before)
    assert made.configurations == 200 and 200 <= made.distances < 200 * pairs
