"""Tests of the independent checker and scene generator themselves (tests/independent/).

References: Pinocchio (FK, geometry placements, self-collision pairs), brute-force tours,
coal's exact distances against the sphere-cover bounds, and hand-built plans with known faults.
"""

from __future__ import annotations

import itertools
import json
import os

import coal
import numpy as np
import pinocchio as pin
import pytest

from tests.independent.check_plan import check_plan, dense_samples
from tests.independent.held_karp import held_karp
from tests.independent.random_scenes import DH_TABLE, URDF, build_scene, generate_scene
from tests.independent.robot_model import Kinematics, load_urdf
from tests.independent.robots import example_robot_data_files, load_robot, model_from_dh
from tests.independent.scene_file import read_scene
from tests.independent.shapes import cover, exact_distance, signed_distance_to
from tests.independent.table1_ik import Table1Arm
from tests.independent.world import ArmWorld

JOINTS = ["joint1", "joint2", "joint3", "joint4", "joint5"]


def _urdf_of(name: str):
    if name == "table1":
        return load_urdf(URDF), [URDF.parent]
    urdf, srdf, packages = example_robot_data_files(name)
    return load_urdf(urdf, packages, srdf), packages


def _random_q(kin: Kinematics, rng, n: int) -> np.ndarray:
    lo = np.where(np.isfinite(kin.lower), kin.lower, -np.pi)
    hi = np.where(np.isfinite(kin.upper), kin.upper, np.pi)
    return rng.uniform(lo, hi, size=(n, len(lo)))


# ---- kinematics and geometry against Pinocchio ---------------------------------------------


@pytest.mark.parametrize("name", ["table1", "ur5", "panda"])
def test_fk_and_collision_placements_match_pinocchio(name):
    model, packages = _urdf_of(name)
    pm = pin.buildModelFromUrdf(model.source)
    gm = pin.buildGeomFromUrdf(
        pm, model.source, pin.COLLISION, package_dirs=[str(p) for p in packages]
    )
    joints = [pm.names[i] for i in range(1, pm.njoints)]  # every URDF joint moves here
    kin = Kinematics(model, joints)
    world = ArmWorld(kin, [])
    Q = _random_q(kin, np.random.default_rng(7), 40)
    T, GP = kin.link_poses(Q), world.geometry_poses(Q)
    data, gdata = pm.createData(), gm.createData()
    worst_frame = worst_geom = 0.0
    for n, q in enumerate(Q):
        pin.framesForwardKinematics(pm, data, q)
        pin.updateGeometryPlacements(pm, data, gm, gdata)
        for link in model.links:
            M = data.oMf[pm.getFrameId(link, pin.BODY)]
            mine = T[n, kin.link_index[link]]
            worst_frame = max(worst_frame, np.abs(M.homogeneous - mine).max())
        for link in {g.link for g in model.geometries}:
            theirs = [
                gdata.oMg[k].homogeneous
                for k, go in enumerate(gm.geometryObjects)
                if pm.frames[go.parentFrame].name == link
            ]
            ours = [GP[n, k] for k, g in enumerate(model.geometries) if g.link == link]
            assert len(theirs) == len(ours), link
            for a, b in zip(theirs, ours, strict=True):
                worst_geom = max(worst_geom, np.abs(a - b).max())
    assert worst_frame < 1e-12, f"{name}: link frames differ from Pinocchio by {worst_frame}"
    assert worst_geom < 1e-12, f"{name}: collision placements differ by {worst_geom}"


def test_self_collision_pairs_agree_with_pinocchio():
    """Table-1 arm: 'touching non-adjacent links' per configuration, ours vs Pinocchio's
    geometry model holding every pair of geometries on non-adjacent joints."""
    model = load_urdf(URDF)
    pm = pin.buildModelFromUrdf(str(URDF))
    gm = pin.buildGeomFromUrdf(pm, str(URDF), pin.COLLISION)
    for a, b in itertools.combinations(range(len(gm.geometryObjects)), 2):
        ja, jb = gm.geometryObjects[a].parentJoint, gm.geometryObjects[b].parentJoint
        if ja != jb and pm.parents[ja] != jb and pm.parents[jb] != ja:
            gm.addCollisionPair(pin.CollisionPair(a, b))
    data = pm.createData()
    world = ArmWorld(Kinematics(model, JOINTS), [])
    assert len(world.self_pairs) == len(gm.collisionPairs)
    # beyond the limits too (±180° on every joint): within them the arm rarely folds onto itself
    Q = np.random.default_rng(3).uniform(-np.pi, np.pi, size=(3000, 5))
    hits = np.zeros(len(Q), dtype=bool)
    check = world.check(Q, threshold=0.0)
    hits[[n for n, _ in check.self_hits]] = True
    # a fresh GeometryData per configuration: a reused one keeps coal's GJK guess from the
    # previous configuration and then misses 5 of these touches (coplanar link cylinders)
    theirs = np.array([pin.computeCollisions(pm, data, gm, gm.createData(), q, False) for q in Q])
    assert theirs.sum() > 20, "the sample should hold self-colliding configurations"
    assert np.array_equal(hits, theirs), (
        f"disagree on {np.flatnonzero(hits != theirs)[:10]} ({hits.sum()} vs {theirs.sum()})"
    )


def test_dh_model_equals_the_repo_urdf():
    urdf, dh = load_urdf(URDF), model_from_dh(DH_TABLE)
    assert [g.name for g in urdf.geometries] == [g.name for g in dh.geometries]
    Q = _random_q(Kinematics(urdf, JOINTS), np.random.default_rng(1), 50)
    a = ArmWorld(Kinematics(urdf, JOINTS), []).geometry_poses(Q)
    b = ArmWorld(Kinematics(dh, JOINTS), []).geometry_poses(Q)
    assert np.abs(a - b).max() < 1e-12
    for ga, gb in zip(urdf.geometries, dh.geometries, strict=True):
        assert (ga.kind, ga.radius, ga.length) == pytest.approx((gb.kind, gb.radius, gb.length))


def test_table1_dh_fk_and_closed_form_self_motion_match_the_urdf_fk():
    arm = Table1Arm(DH_TABLE)
    kin = Kinematics(load_urdf(URDF), JOINTS)
    rng = np.random.default_rng(11)
    Q = _random_q(kin, rng, 30)
    assert np.abs(arm.fk(Q) - kin.frame_position(Q, "tool")).max() < 1e-12
    step = 1.5
    for q in Q[:10]:
        q = q.copy()
        q[3:] = (
            np.deg2rad(np.round(np.rad2deg(q[3:] - arm.lower[3:]) / step) * step) + arm.lower[3:]
        )
        p = kin.frame_position(q[None], "tool")[0]
        C = arm.self_motion(p, step)
        assert np.abs(kin.frame_position(C, "tool") - p).max() < 1e-9
        assert kin.within_limits(C).all()
        # the configuration the point came from is among the closed-form solutions
        assert np.min(np.abs(C - q).max(axis=1)) < 1e-9


# ---- small pieces ------------------------------------------------------------------------


@pytest.mark.parametrize("closed", [True, False])
def test_held_karp_equals_brute_force(closed):
    rng = np.random.default_rng(5)
    for n in (3, 5, 8):
        P = rng.uniform(0, 100, size=(n, 3))
        D = np.linalg.norm(P[:, None] - P[None], axis=-1)
        length, order = held_karp(D, closed)
        assert order[0] == 0 and sorted(order) == list(range(n))
        best = min(
            sum(D[a, b] for a, b in itertools.pairwise((0, *p, *((0,) if closed else ()))))
            for p in itertools.permutations(range(1, n))
        )
        tour = [*order, *([0] if closed else [])]
        assert length == pytest.approx(best, rel=1e-12)
        assert sum(D[a, b] for a, b in itertools.pairwise(tour)) == pytest.approx(best)


SHAPES = [
    ("cylinder", {"radius": 0.01, "length": 0.2}),
    ("sphere", {"radius": 0.02}),
    ("box", {"size": np.array([0.05, 0.02, 0.3])}),
    ("capsule", {"radius": 0.01, "length": 0.06}),
]


@pytest.mark.parametrize("kind,shape", SHAPES)
def test_sphere_covers_bound_coal_distances(kind, shape):
    """lower ≤ coal distance ≤ upper for random placements against each obstacle type."""
    from tests.independent.shapes import coal_shape
    from tests.independent.transforms import make_transform, rpy_matrix

    rng = np.random.default_rng(2)
    c = cover(kind, **shape)
    g = coal_shape(kind, **shape)
    for okind, oshape in SHAPES[:3]:
        og = coal_shape(okind, **oshape)
        for _ in range(300):
            Tg = make_transform(rpy_matrix(rng.uniform(-3, 3, 3)), rng.uniform(-0.2, 0.2, 3))
            To = make_transform(rpy_matrix(rng.uniform(-3, 3, 3)), rng.uniform(-0.2, 0.2, 3))
            centres = c.centres @ Tg[:3, :3].T + Tg[:3, 3]
            sd = signed_distance_to(centres, okind, To, **oshape)
            lower, upper = np.min(sd - c.radii), np.min(sd - c.inner)
            d = exact_distance(g, Tg, og, To)
            if d > 0:
                assert lower <= d + 1e-9 and d <= upper + 1e-9, (kind, okind, lower, d, upper)
            else:
                assert lower <= 1e-9


def test_mesh_cover_bounds_coal_distance():
    model, _ = _urdf_of("ur5")
    g = next(g for g in model.geometries if g.link == "upper_arm_link")
    c = cover("mesh", vertices=g.vertices, faces=g.faces)
    from tests.independent.shapes import coal_shape
    from tests.independent.transforms import make_transform

    mesh = coal_shape("mesh", vertices=g.vertices, faces=g.faces)
    post = coal.Cylinder(0.04, 0.25)
    rng = np.random.default_rng(4)
    for _ in range(200):
        To = make_transform(None, rng.uniform(-0.4, 0.6, 3))
        lower = np.min(
            signed_distance_to(c.centres, "cylinder", To, radius=0.04, length=0.25) - c.radii
        )
        d = exact_distance(mesh, np.eye(4), post, To)
        assert lower <= max(d, 0.0) + 1e-9


def test_dense_samples_bound_the_point_motion():
    kin = Kinematics(load_urdf(URDF), JOINTS)
    W = np.deg2rad([[179, 60, -30, -30, 0], [-179, 60, -30, -30, 0], [-170, 70, -20, 0, 10]])
    Q, line, t = dense_samples(W, kin.levers(), 1e-4)
    assert np.allclose(Q[0], W[0]) and np.allclose(Q[-1], W[-1])
    assert line[-1] == 1 and t[-1] == pytest.approx(1.0)
    T = kin.link_poses(Q)
    # every link origin and the tool move at most 0.1 mm between two samples
    assert np.max(np.linalg.norm(np.diff(T[:, :, :3, 3], axis=0), axis=-1)) <= 1e-4
    # the base turn goes the long way, through 0 deg
    assert np.min(np.abs(Q[:, 0])) < 1e-3


@pytest.mark.parametrize("margin_above_min", [0.0, 0.004])
def test_lipschitz_pass_equals_the_exhaustive_one(margin_above_min):
    """``ArmWorld.check(..., step=)`` (rows skipped by Lipschitz bounds) gives the same rows
    below the threshold, the same minimum and where it is, as the pass that computes every
    pair the sphere bounds leave: the UR5's meshes sweeping past a post."""
    from tests.independent.scene_file import Obstacle
    from tests.independent.transforms import make_transform

    model, _ = _urdf_of("ur5")
    joints = [j.name for j in model.ordered_joints() if j.type != "fixed"]
    kin = Kinematics(model, joints)
    post = Obstacle("post", "cylinder", make_transform(None, [0.52, 0.1, 0.3]), 0.05, 0.6)
    world = ArmWorld(kin, [post])
    W = np.deg2rad(
        [[0, -90, 60, -60, -90, 0], [60, -70, 80, -90, -90, 30], [100, -60, 40, 0, 0, 0]]
    )
    step = 2e-3  # coarse rows keep the exhaustive pass short; the bound is scale-free
    Q, _, _ = dense_samples(W, kin.levers(), step)
    exhaustive = world.check(Q, threshold=-np.inf, known_min=np.inf)
    # the arm passes ~10 mm from the post: distances stay positive, so rows get skipped
    assert 0.005 < exhaustive.min_distance < 0.02 and len(Q) > 300
    threshold = exhaustive.min_distance + margin_above_min
    full = world.check(Q, threshold)
    fast = world.check(Q, threshold, step=step)
    assert len(full.below) == len(fast.below) > (0 if margin_above_min else -1)
    assert sorted(full.below) == fast.below
    assert fast.min_distance == full.min_distance == exhaustive.min_distance
    assert fast.min_at == full.min_at
    # with a minimum already known from earlier rows, only smaller ones need be exact
    known = exhaustive.min_distance + 0.01
    assert world.check(Q, -1.0, known, step=step).min_distance == exhaustive.min_distance


# ---- hand-built plans --------------------------------------------------------------------

WRIST = np.deg2rad([-30.0, -30.0])


def _line_waypoints(arm: Table1Arm, qa: np.ndarray, pb: np.ndarray, spacing_m=1e-3):
    """Waypoints along the straight end-effector segment from FK(qa) to pb, wrist fixed,
    in qa's closed-form branch (qa must have the fixed wrist)."""
    pa = arm.fk(qa[None])[0]
    branch = int(np.argmin([np.abs(b - qa).max() for b in arm.solve(pa, *WRIST[:, None])]))
    n = max(1, int(np.ceil(np.linalg.norm(pb - pa) / spacing_m)))
    out = []
    for s in np.linspace(0, 1, n + 1):
        out.append(arm.solve(pa + s * (pb - pa), *WRIST[:, None])[branch][0])
    return np.array(out)


def _write_case(tmp_path, motions, targets_q, obstacles, start=None, closed=False, extra=None):
    """A scene and a plan.json of the Table-1 arm; motions: (from, to, waypoints_deg, fields)."""
    kin = Kinematics(load_urdf(URDF), JOINTS)
    targets_q = np.asarray(targets_q, dtype=float)
    P = kin.frame_position(np.deg2rad(targets_q), "tool") * 1e3
    start = targets_q[0] if start is None else np.asarray(start, dtype=float)
    obstacle_text = "".join(
        f'\n[[obstacles]]\nname = "{o["name"]}"\ntype = "cylinder"\ncenter = {o["center"]}\n'
        f"radius = {o['radius']}\nz = {o['z']}\n"
        for o in obstacles
    )
    points = ",\n".join(f"  {[float(v) for v in p]}" for p in P)
    scene = tmp_path / "scene.toml"
    scene.write_text(
        f'name = "case"\nunits = "mm"\n[robot]\nurdf = "{URDF}"\nee_frame = "tool"\n'
        f"start = {[float(v) for v in start]}\nlocked = {{}}\n{obstacle_text}\n"
        f"[targets]\npoints = [\n{points}\n]\n[tour]\nclosed = {str(closed).lower()}\nfirst = 0\n"
        "[collision]\nmargin = 0\nlink_margin = 1\n"
    )
    order = list(range(len(P)))
    legs = [*order, *([0] if closed else [])]
    length = float(sum(np.linalg.norm(P[b] - P[a]) for a, b in itertools.pairwise(legs)))
    plan = {
        "schema": 1,
        "scene": "case",
        "scene_file": os.path.relpath(scene, tmp_path / "out"),
        "unit": "mm",
        "robot": {"source": str(URDF), "joints": JOINTS, "ee_frame": "tool"},
        "link_margin": 1.0,
        "start_deg": [float(v) for v in start],
        "tour": {"order": order, "length": length, "closed": closed},
        "targets": [
            {"index": i, "position": P[i].tolist(), "q_deg": targets_q[i].tolist()} for i in order
        ],
        "motions": [
            {"from": a, "to": b, "waypoints_deg": np.asarray(w).tolist(), **f}
            for a, b, w, f in motions
        ],
        **(extra or {}),
    }
    (tmp_path / "out").mkdir(exist_ok=True)
    path = tmp_path / "out" / "plan.json"
    path.write_text(json.dumps(plan))
    return path


FAR = {"name": "far post", "center": [-300, -300], "radius": 20, "z": [0, 200]}


@pytest.fixture
def line_case():
    """Target 0 → target 1 along a straight segment in front of the arm, wrist fixed."""
    arm = Table1Arm(DH_TABLE)
    qa = np.deg2rad([10.0, 40.0, 20.0, -30.0, -30.0])
    pb = arm.fk(np.deg2rad([[40.0, 50.0, 10.0, -30.0, -30.0]]))[0]
    W = np.rad2deg(_line_waypoints(arm, qa, pb))
    return arm, W


def _checks(report) -> set[str]:
    return {f.check for f in report.failures}


def test_a_correct_line_plan_passes(tmp_path, line_case):
    _, W = line_case
    motions = [("start", 0, [W[0], W[0]], {}), (0, 1, W, {})]
    report = check_plan(_write_case(tmp_path, motions, [W[0], W[-1]], [FAR]))
    assert report.ok, report.summary()
    assert report.max_line_error < 0.1  # mm: the chords of 1 mm waypoints bow 0.04 mm here
    assert 150 < report.min_clearance < 1000


def test_a_colliding_plan_is_rejected(tmp_path, line_case):
    _, W = line_case
    kin = Kinematics(load_urdf(URDF), JOINTS)
    mid = np.deg2rad(W[len(W) // 2])
    elbow = kin.frame_position(mid[None], "link3")[0] * 1e3  # joint 3, end of link 2
    post = {"name": "post", "center": elbow[:2].round(3).tolist(), "radius": 15, "z": [0, 400]}
    motions = [("start", 0, [W[0], W[0]], {}), (0, 1, W, {})]
    report = check_plan(_write_case(tmp_path, motions, [W[0], W[-1]], [post]))
    hits = [f for f in report.failures if f.check == "clearance" and f.motion == 1]
    assert hits, report.summary()
    assert hits[0].value < -10  # the 10 mm link passes through the 15 mm post's axis
    assert report.min_clearance == pytest.approx(hits[0].value)
    assert "post" in hits[0].message


def test_a_358_degree_base_turn_through_an_obstacle_is_rejected(tmp_path):
    """+179° → −179° on joint 1 is a 358° line through 0°, where a post stands."""
    qa, qb = [179.0, 60.0, -30.0, -30.0, 0.0], [-179.0, 60.0, -30.0, -30.0, 0.0]
    post = {"name": "post", "center": [250, 0], "radius": 20, "z": [0, 300]}
    motions = [("start", 0, [qa, qa], {}), (0, 1, [qa, qb], {"kind": "free"})]
    report = check_plan(_write_case(tmp_path, motions, [qa, qb], [post]))
    hits = [f for f in report.failures if f.check == "clearance"]
    assert [f.motion for f in hits] == [1], report.summary()
    assert 0.4 < hits[0].at[1] < 0.6  # the arm faces the post half-way (joint 1 near 0°)
    # the same motion without the post is clear: the long way round is what collides
    report = check_plan(_write_case(tmp_path, motions, [qa, qb], [FAR]))
    assert "clearance" not in _checks(report), report.summary()
    # and as a line motion the end effector leaves its 11 mm segment by its whole reach
    motions[1] = (0, 1, [qa, qb], {})
    report = check_plan(_write_case(tmp_path, motions, [qa, qb], [FAR]))
    line = [f for f in report.failures if f.check == "line"]
    assert line and line[0].value > 500, report.summary()


@pytest.mark.slow
def test_line_tolerance_violations_are_caught(tmp_path, line_case):
    arm, W = line_case
    coarse = [W[0], W[-1]]  # one joint-space line between the two ends: it bows off the segment
    motions = [("start", 0, [W[0], W[0]], {}), (0, 1, coarse, {})]
    report = check_plan(_write_case(tmp_path, motions, [W[0], W[-1]], [FAR]))
    line = [f for f in report.failures if f.check == "line"]
    assert [f.motion for f in line] == [1], report.summary()
    # independent number: the bow of the joint-space line, with the DH FK on 20001 points
    s = np.linspace(0, 1, 20001)[:, None]
    P = arm.fk(np.deg2rad(coarse[0] + s * (coarse[1] - coarse[0]))) * 1e3
    a, b = P[0], P[-1]
    u = (b - a) / np.linalg.norm(b - a)
    bow = np.max(np.linalg.norm((P - a) - np.outer((P - a) @ u, u), axis=1))
    assert bow > 1.0
    assert line[0].value == pytest.approx(bow, abs=1e-3)
    # a tolerance above the bow accepts it; 'free' has no end-effector constraint
    for fields in ({"line_tolerance": bow + 0.01}, {"kind": "free"}):
        motions[1] = (0, 1, coarse, fields)
        report = check_plan(_write_case(tmp_path, motions, [W[0], W[-1]], [FAR]))
        assert "line" not in _checks(report), report.summary()


def test_reconfigure_stays_at_its_target(tmp_path, line_case):
    """Arrive at target 1, then switch IK branch there in one joint-space line: the end
    effector leaves the point on the way (the last motion at a target ends at its q_deg)."""
    arm, W = line_case
    q = np.deg2rad(W[-1])
    p = arm.fk(q[None])[0]
    other = next(b for b in arm.solve(p, *WRIST[:, None]) if np.abs(b[0] - q).max() > 1e-3)[0]
    jump = [W[-1], np.rad2deg(other)]
    motions = [("start", 0, [W[0], W[0]], {}), (0, 1, W, {}), (1, 1, jump, {"kind": "reconfigure"})]
    report = check_plan(_write_case(tmp_path, motions, [W[0], np.rad2deg(other)], [FAR]))
    assert _checks(report) == {"line"}, report.summary()
    assert report.failures[0].motion == 2 and "target by" in report.failures[0].message
    assert report.failures[0].value > 1.0


@pytest.mark.slow
def test_continuity_reach_limits_and_tour_length_faults(tmp_path, line_case):
    _, W = line_case
    good = [("start", 0, [W[0], W[0]], {}), (0, 1, W, {})]
    targets = [W[0], W[-1]]

    def faults(motions=good, targets=targets, edit=None):
        path = _write_case(tmp_path, motions, targets, [FAR])
        if edit:
            plan = json.loads(path.read_text())
            edit(plan)
            path.write_text(json.dumps(plan))
        report = check_plan(path)
        return _checks(report), report

    assert faults()[0] == set()
    # the second motion does not start where the first ended
    found, report = faults([good[0], (0, 1, W[5:], {})])
    assert found == {"continuity"}, report.summary()
    # a target configuration 0.01 deg off on joint 1 misses its point (and the motion's end)
    found, report = faults(
        edit=lambda plan: plan["targets"][1]["q_deg"].__setitem__(0, W[-1][0] + 0.01)
    )
    assert found == {"reach", "continuity"}, report.summary()
    # a waypoint below joint 2's lower limit (0 deg)
    low = W.copy()
    low[len(W) // 2, 1] = -1.0
    found, report = faults([good[0], (0, 1, low, {})])
    assert "limits" in found, report.summary()
    # a tour length that is not the segment length
    found, report = faults(
        edit=lambda plan: plan["tour"].__setitem__("length", plan["tour"]["length"] * 1.001)
    )
    assert found == {"tour"}, report.summary()
    # per-motion ee_path_length: cross-checked against the segment, summed into tour.length
    ends = Kinematics(load_urdf(URDF), JOINTS).frame_position(np.deg2rad([W[0], W[-1]]), "tool")
    seg = float(np.linalg.norm(ends[1] - ends[0]) * 1e3)
    found, report = faults([good[0], (0, 1, W, {"ee_path_length": seg})])
    assert found == set(), report.summary()
    found, report = faults([good[0], (0, 1, W, {"ee_path_length": seg + 1.0})])
    assert found == {"tour"} and len(report.failures) == 2, report.summary()
    # a motion that goes somewhere else than the tour says
    found, report = faults([good[0], (0, 0, [W[0], W[0]], {}), (0, 1, W, {})])
    assert found == set(), report.summary()  # a zero-length stay at target 0 is harmless
    found, report = faults([good[0], ("start", 1, W, {})])
    assert "continuity" in found, report.summary()  # from 'start' again
    back = (1, 0, W[::-1], {})
    found, report = faults([*good, back])
    assert found == {"structure", "tour"}, report.summary()  # an open tour that returns


# ---- the generator -----------------------------------------------------------------------


@pytest.mark.slow
def test_generated_scenes_are_deterministic_and_as_specified(tmp_path):
    a = generate_scene(3, tmp_path / "a").read_text()
    b = generate_scene(3, tmp_path / "b").read_text()
    assert a == b
    for seed in (0, 1, 2):
        s = build_scene(seed)
        spec = read_scene(generate_scene(seed, tmp_path / "c"))
        P = spec.targets
        assert 6 <= len(P) <= 9 and spec.unit == "mm" and spec.link_margin == 1
        assert np.all(P[:, 2] >= 20)
        D = np.linalg.norm(P[:, None] - P[None], axis=-1) + np.eye(len(P)) * 1e9
        assert D.min() >= 40
        assert 2 <= len(spec.obstacles) <= 4
        edges = set(itertools.pairwise([*s["order"], s["order"][0]]))
        for c, o in zip(s["cylinders"], spec.obstacles, strict=True):
            assert c.edge in edges and 10 <= c.radius <= 25 and 100 <= c.height <= 300
            assert o.pose[2, 3] == pytest.approx(c.height / 2e3)  # stands on z = 0
            sd = signed_distance_to(P * 1e-3, "cylinder", o.pose, radius=o.radius, length=o.length)
            assert sd.min() >= 5e-3
        # the recorded configurations reach their targets and are clear by 3 mm
        robot = load_robot(spec.robot, spec.path.parent)
        world = ArmWorld(Kinematics(robot, JOINTS), spec.obstacles)
        Q = np.deg2rad(s["configs"])
        assert np.abs(world.kin.frame_position(Q, "tool") * 1e3 - P).max() < 1e-6
        assert world.configs_clear(Q, 3e-3).all()
        assert min(s["clearances"]) >= 3.0 and s["start_clearance"] >= 3.0
        assert f"# target {len(P) - 1}: q = " in spec.path.read_text()
