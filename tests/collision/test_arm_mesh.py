"""Whole-arm checks of mesh robots (UR5, Panda): convex hulls are conservative and batched = single.

References: the robot's own BVH meshes (``convex_hulls=False``), scipy's qhull (through trimesh)
for the hull vertices, and a point–polytope distance solved with SLSQP on the hull's facet
inequalities.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
import trimesh
from scipy.optimize import minimize

from swarmplan.collision import ArmChecker
from swarmplan.collision.arm import PARALLEL_MIN_BATCH, convex_hull
from swarmplan.planner.world import arm_checker, build_obstacles
from swarmplan.robot import Robot
from swarmplan.scene import Box, Cylinder, Mesh, Sphere, load_scene
from tests.helpers import ROBOTS, SCENES

SCENE_FILES = {"ur5": "ur5_cell.toml", "panda": "panda_shelf.toml"}
N_RANDOM = 200  # mesh checks cost ~1-2 ms each
N_NEAR = 100


@pytest.fixture(scope="module", params=sorted(SCENE_FILES))
def cell(request):
    """(scene, hull checker, mesh checker, random configurations) of one mesh robot."""
    scene = load_scene(SCENES / SCENE_FILES[request.param])
    obstacles = build_obstacles(scene.obstacles, scene.path)
    margin = scene.collision.link_margin
    hulls = ArmChecker(scene.robot, obstacles, margin)
    meshes = ArmChecker(scene.robot, obstacles, margin, convex_hulls=False)
    robot = scene.robot
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.lower, robot.upper, (N_RANDOM, robot.nq))
    # plus configurations close to the obstacles, where the hull–mesh gap matters
    pool = rng.uniform(robot.lower, robot.upper, (4000, robot.nq))
    d = hulls.check_batch(pool).min_distance
    near = pool[(d > 0) & (d < 0.03)][:N_NEAR]
    return scene, hulls, meshes, np.concatenate([Q, near])


def mesh_objects(robot):
    return [
        g
        for g in robot.collision_model.geometryObjects
        if isinstance(g.geometry, coal.BVHModelBase)
    ]


def test_hulls_replace_meshes_on_a_copy(cell):
    scene, hulls, meshes, _ = cell
    robot = scene.robot
    kinds = [type(g.geometry) for g in robot.collision_model.geometryObjects]
    assert mesh_objects(robot), "the robot has mesh collision geometry"
    for g in robot.collision_model.geometryObjects:  # robot untouched
        assert type(g.geometry) is kinds[robot.collision_model.getGeometryId(g.name)]
    for mine, theirs in zip(
        hulls.geometry_model.geometryObjects, robot.collision_model.geometryObjects, strict=False
    ):
        if isinstance(theirs.geometry, coal.BVHModelBase):
            assert isinstance(mine.geometry, coal.ConvexBase)
            assert not isinstance(mine.geometry, coal.BVHModelBase)
        else:
            assert type(mine.geometry) is type(theirs.geometry)
    assert all(
        isinstance(g.geometry, coal.BVHModelBase) == isinstance(r.geometry, coal.BVHModelBase)
        for g, r in zip(
            meshes.geometry_model.geometryObjects,
            robot.collision_model.geometryObjects,
            strict=False,
        )
    )
    assert hulls.collision_pairs == meshes.collision_pairs


def test_hull_vertices_are_qhulls_and_contain_the_mesh(cell):
    scene = cell[0]
    for g in mesh_objects(scene.robot):
        V = np.asarray(g.geometry.vertices())
        hull = convex_hull(g.geometry)
        P = np.asarray(hull.points())
        reference = trimesh.Trimesh(V).convex_hull  # scipy qhull
        assert len(P) == len(reference.vertices)
        # same vertex set (each coal hull vertex is a reference hull vertex)
        gap = np.min(np.linalg.norm(P[:, None] - reference.vertices[None], axis=2), axis=1)
        assert gap.max() < 1e-12
        # every mesh vertex is inside the hull (facet inequalities n·x <= n·v0)
        n = reference.face_normals
        b = np.einsum("ij,ij->i", n, reference.triangles[:, 0])
        assert np.max(V @ n.T - b) < 1e-9


def point_hull_distance(P: np.ndarray, x: np.ndarray) -> float:
    """Distance from a point outside to the convex hull of points P, by SLSQP on the facets."""
    hull = trimesh.Trimesh(P).convex_hull
    n = hull.face_normals
    b = np.einsum("ij,ij->i", n, hull.triangles[:, 0])
    res = minimize(
        lambda y: np.sum((y - x) ** 2),
        P.mean(0),
        jac=lambda y: 2 * (y - x),
        constraints=[{"type": "ineq", "fun": lambda y: b - n @ y, "jac": lambda y: -n}],
        method="SLSQP",
        options={"ftol": 1e-16, "maxiter": 500},
    )
    assert res.success
    return float(np.linalg.norm(res.x - x))


def test_hull_distance_matches_a_point_polytope_reference():
    scene = load_scene(SCENES / "ur5_cell.toml")
    g = next(o for o in mesh_objects(scene.robot) if o.name.startswith("upper_arm"))
    hull = convex_hull(g.geometry)
    P = np.asarray(hull.points())
    rng = np.random.default_rng(3)
    centre = P.mean(0)
    radius = 0.01
    sphere = coal.Sphere(radius)
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-12
    for _ in range(6):
        u = rng.normal(size=3)
        x = centre + (0.25 + 0.2 * rng.random()) * u / np.linalg.norm(u)
        result = coal.DistanceResult()
        coal.distance(
            hull, coal.Transform3s(), sphere, coal.Transform3s(np.eye(3), x), request, result
        )
        ref = point_hull_distance(P, x) - radius
        assert ref > 0
        assert result.min_distance == pytest.approx(ref, abs=1e-6)


def test_hull_clearance_never_exceeds_mesh_clearance(cell):
    _, hulls, meshes, Q = cell
    h, m = hulls.check_batch(Q), meshes.check_batch(Q)
    separated = h.min_distance > 0  # GJK (tolerance 1e-9 m); penetration depths come from EPA
    assert np.all(h.min_distance[separated] <= m.min_distance[separated] + 1e-9)
    assert np.all(h.min_distance[m.min_distance <= 0] <= 1e-6)  # penetrating meshes: hulls too
    # not vacuous: the sample has clear configurations close to the obstacles
    near = (m.min_distance > 0) & (m.min_distance < 0.05)
    assert near.sum() >= 30
    assert np.all(np.isfinite(h.min_distance))


def test_a_mesh_collision_is_a_hull_collision(cell):
    _, hulls, meshes, Q = cell
    h, m = hulls.check_batch(Q, distances=False), meshes.check_batch(Q, distances=False)
    assert (~m.clear).sum() >= 10  # obstacle and self-collisions in the sample
    assert not np.any(h.clear & ~m.clear)
    self_hits = [meshes.check(q).self_collision for q in Q[~m.clear][:40]]
    assert any(self_hits) and not all(self_hits)


@pytest.mark.parametrize("n", [100, PARALLEL_MIN_BATCH])
def test_batched_equals_one_by_one(cell, n):
    scene, hulls, _, _ = cell
    robot = scene.robot
    Q = np.random.default_rng(n).uniform(robot.lower, robot.upper, (n, robot.nq))
    batch = hulls.check_batch(Q)
    single = [hulls.check(q) for q in Q]
    np.testing.assert_array_equal(batch.clear, [c.clear for c in single])
    # batched computes only the pairs the bounding spheres cannot rule out, one-by-one all of
    # them; without GJK warm starts a pair's distance depends on the placements alone
    np.testing.assert_array_equal(batch.min_distance, [c.min_distance for c in single])


def test_hull_clearance_equals_a_direct_coal_query(cell):
    """config_clear's clearance is the min over links of coal.distance to each obstacle."""
    scene, hulls, _, Q = cell
    robot = scene.robot
    data = robot.model.createData()
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-12
    for q in Q[:10]:
        pin.framesForwardKinematics(robot.model, data, q)
        pin.updateGlobalPlacements(robot.model, data)
        best = np.inf
        for g in hulls.geometry_model.geometryObjects[: hulls.n_robot_geoms]:
            M = data.oMi[g.parentJoint] * g.placement
            for o in hulls.obstacles:
                result = coal.DistanceResult()
                coal.distance(
                    g.geometry,
                    coal.Transform3s(M.rotation, M.translation),
                    o.geometry,
                    coal.Transform3s(o.placement.rotation, o.placement.translation),
                    request,
                    result,
                )
                best = min(best, result.min_distance)
        check = hulls.check(q)
        if best > 0:
            assert check.min_distance == pytest.approx(best, abs=1e-8)
        else:
            assert check.min_distance <= 1e-8


def bound_obstacles(tmp_path):
    """A rotated box, a cylinder, a sphere and a (box-shaped) mesh around the UR5's workspace."""
    stl = tmp_path / "block.stl"
    trimesh.creation.box((0.2, 0.1, 0.3)).export(stl)
    return [
        Box("box", np.array([0.4, -0.1, 0.2]), np.array([0.2, 0.3, 0.1]), np.deg2rad([10, 20, 30])),
        Cylinder("cyl", np.array([-0.3, 0.3]), 0.05, -0.1, 0.6),
        Sphere("ball", np.array([0.1, 0.45, 0.4]), 0.08),
        Mesh("block", stl, 1.0, np.array([-0.2, -0.4, 0.3]), np.deg2rad([0, 40, 0])),
    ]


@pytest.mark.parametrize("source", ["ur5", "panda", "table1"])
def test_pair_bounds_are_lower_bounds_and_the_minimum_is_exact(source, tmp_path):
    robot = (
        Robot.from_urdf(ROBOTS / "table1_arm.urdf", ee_frame="tool")
        if source == "table1"
        else Robot.load(source)
    )
    checker = ArmChecker(robot, build_obstacles(bound_obstacles(tmp_path)), 0.005)
    bounds = checker._bounds
    assert bounds is not None
    Q = np.random.default_rng(11).uniform(robot.lower, robot.upper, (200, robot.nq))
    # sphere centres from the numpy kinematics equal Pinocchio's geometry placements
    model, data = robot.model, robot.model.createData()
    dm = checker._distance_model
    dd = pin.GeometryData(dm)
    for request in dd.distanceRequests:
        request.gjk_tolerance = 1e-12
    C = bounds.centres(Q)
    lower = bounds.lower(Q)
    pair_distance = np.empty_like(lower)
    for i, q in enumerate(Q):
        pin.computeDistances(model, data, dm, dd, q)
        pair_distance[i] = [r.min_distance for r in dd.distanceResults]
        for s, (joint, centre) in enumerate(zip(bounds._joint, bounds._centre, strict=True)):
            assert np.linalg.norm(data.oMi[int(joint)].act(centre) - C[i, s]) < 1e-12
    separated = pair_distance > 0  # coal's penetration depths are not exact
    assert np.all(lower[separated] <= pair_distance[separated] + 1e-9)
    assert np.mean(lower > 0) > 0.3  # the bounds are informative, not all -inf
    got = checker.check_batch(Q).min_distance
    ref = pair_distance.min(axis=1)
    assert np.all(np.abs(got - ref) <= np.where(ref > 0, 2e-9, 2e-6))


def _surface_points(geometry, rng, n=400):
    """Points on (or inside) a coal primitive or convex, in its own frame (independent sampling)."""
    if isinstance(geometry, coal.Sphere):
        v = rng.normal(size=(n, 3))
        return geometry.radius * v / np.linalg.norm(v, axis=1, keepdims=True)
    if isinstance(geometry, coal.Cylinder):
        a = rng.uniform(0, 2 * np.pi, n)
        z = rng.uniform(-geometry.halfLength, geometry.halfLength, n)
        rim = np.column_stack([np.cos(a), np.sin(a), np.zeros(n)]) * geometry.radius
        return rim + np.column_stack([np.zeros(n), np.zeros(n), z])
    if isinstance(geometry, coal.Box):
        return rng.uniform(-1, 1, (n, 3)) * np.asarray(geometry.halfSide)
    points = np.asarray(geometry.points()).reshape(-1, 3)
    w = rng.dirichlet(np.ones(4), n)  # convex combinations of random vertex quadruples
    return np.einsum("nk,nkj->nj", w, points[rng.integers(0, len(points), (n, 4))])


@pytest.mark.parametrize("source", ["ur5", "panda", "table1"])
def test_sphere_covers_contain_their_geometry(source):
    from swarmplan.collision.bounds import sphere_cover

    robot = (
        Robot.from_urdf(ROBOTS / "table1_arm.urdf", ee_frame="tool")
        if source == "table1"
        else Robot.load(source)
    )
    checker = ArmChecker(robot, [], 0.0)
    rng = np.random.default_rng(5)
    for g in list(checker.geometry_model.geometryObjects)[: checker.n_robot_geoms]:
        cover = sphere_cover(g)
        X = np.array([g.placement.act(x) for x in _surface_points(g.geometry, rng)])
        inside = np.zeros(len(X), dtype=bool)
        for centre, radius in cover:
            inside |= np.linalg.norm(X - centre, axis=1) <= radius + 1e-12
        assert inside.all(), (g.name, type(g.geometry).__name__)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper.toml", "ur5_cell.toml", "panda_shelf.toml"])
def test_skipping_pairs_gives_the_minimum_over_every_pair(name):
    """Many configurations, penetrating ones included (a sphere link inside a cylinder once
    came out of coal deeper than its bound: pairs with a non-positive bound are computed)."""
    scene = load_scene(SCENES / name)
    checker = arm_checker(scene)
    robot = scene.robot
    Q = np.random.default_rng(0).uniform(robot.lower, robot.upper, (12000, robot.nq))
    got = checker.check_batch(Q).min_distance
    bounds, checker._bounds = checker._bounds, None
    ref = checker.check_batch(Q).min_distance
    checker._bounds = bounds
    assert bounds is not None and np.sum(ref < 0) > 100
    np.testing.assert_array_equal(got, ref)
