"""Scene obstacles → coal objects at the right pose; meshes; the viewer draws what is checked."""

from __future__ import annotations

import coal
import numpy as np
import pytest

from swarmplan.collision import segment_clear
from swarmplan.errors import SceneError
from swarmplan.geometry import rotation_from_rpy
from swarmplan.planner.world import build_obstacles
from swarmplan.scene import Box, Cylinder, Mesh, Sphere
from swarmplan.scene.shapes import obstacle_transform
from tests import helpers

DATA = helpers.DATA / "collision"
BOX_STL = DATA / "box_40x60x80mm.stl"
TOL = 1e-9


def point_distance(obstacle, x):
    return float(obstacle.point_clearance(np.asarray(x, float))[0])


def test_cylinder_stands_on_its_z_range():
    (o,) = build_obstacles([Cylinder("c", np.array([0.15, 0.21]), 0.02, 0.05, 0.25)])
    assert isinstance(o.geometry, coal.Cylinder)
    assert o.geometry.halfLength == pytest.approx(0.1)
    np.testing.assert_allclose(o.transform[:3, 3], [0.15, 0.21, 0.15])
    assert abs(point_distance(o, [0.15, 0.21, 0.26]) - 0.01) < TOL  # above the top
    assert abs(point_distance(o, [0.15, 0.21, 0.03]) - 0.02) < TOL  # below the bottom
    assert abs(point_distance(o, [0.20, 0.21, 0.06]) - 0.03) < TOL  # beside, near the bottom
    assert point_distance(o, [0.15, 0.21, 0.06]) < 0  # inside


def test_box_pose_and_size():
    rpy = np.deg2rad([0.0, 0.0, 90.0])
    (o,) = build_obstacles([Box("b", np.array([1.0, 2.0, 3.0]), np.array([0.2, 0.4, 0.6]), rpy)])
    np.testing.assert_allclose(o.geometry.halfSide, [0.1, 0.2, 0.3])
    # Yaw 90°: local x → world y, so the box spans ±0.1 in world y and ±0.2 in world x.
    assert abs(point_distance(o, [1.0, 2.15, 3.0]) - 0.05) < TOL
    assert abs(point_distance(o, [1.25, 2.0, 3.0]) - 0.05) < TOL
    assert abs(point_distance(o, [1.0, 2.0, 3.35]) - 0.05) < TOL


def test_rpy_convention_is_urdf():
    r, p, y = 0.1, -0.4, 0.7
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotation_from_rpy([r, p, y]), Rz @ Ry @ Rx, atol=1e-15)


def test_sphere():
    (o,) = build_obstacles([Sphere("s", np.array([0.1, 0.2, 0.3]), 0.05)])
    assert abs(point_distance(o, [0.1, 0.2, 0.4]) - 0.05) < TOL


def mesh_shape(position=(0.3, -0.1, 0.2), rpy_deg=(20.0, -10.0, 35.0)):
    return Mesh("box mesh", BOX_STL, 1e-3, np.array(position), np.deg2rad(rpy_deg))


def test_mesh_matches_analytic_box():
    """The STL box (40 x 60 x 80 mm) gives the same distances as a coal.Box at the same pose."""
    shape = mesh_shape()
    box = Box("box", shape.position, np.array([0.04, 0.06, 0.08]), shape.rpy)
    mesh_obs, box_obs = build_obstacles([shape, box])
    assert isinstance(mesh_obs.geometry, coal.BVHModelOBBRSS)
    R = rotation_from_rpy(shape.rpy)
    rng = np.random.default_rng(7)
    n = 0
    for _ in range(60):
        p = shape.position + R @ rng.uniform(-0.15, 0.15, 3)
        q = shape.position + R @ rng.uniform(-0.15, 0.15, 3)
        dm = segment_clear(p, q, 0.0, [mesh_obs]).min_distance
        db = segment_clear(p, q, 0.0, [box_obs]).min_distance
        if db > 1e-6:
            assert abs(dm - db) < TOL
            n += 1
        else:
            assert dm <= TOL  # touching or crossing the surface
    assert n > 30
    # Analytic: 10 mm beyond the +x face (half-width 20 mm) along local x.
    x = shape.position + R @ np.array([0.03, 0.0, 0.0])
    assert abs(point_distance(mesh_obs, x) - 0.01) < TOL


def test_point_inside_mesh_is_negative():
    shape = mesh_shape()
    (o,) = build_obstacles([shape])
    inside = shape.position + rotation_from_rpy(shape.rpy) @ np.array([0.005, 0.0, 0.0])
    d = point_distance(o, inside)
    assert d == pytest.approx(-0.015, abs=TOL)  # 15 mm from the +x face, inside
    # A segment from inside to outside is blocked; one wholly inside too.
    assert not segment_clear(inside, inside + np.array([0.2, 0.0, 0.0]), 0.0, [o]).clear
    assert not segment_clear(inside, inside, 0.0, [o]).clear


def test_not_a_mesh_is_a_scene_error():
    bad = Mesh("junk", DATA / "not_a_mesh.stl", 1.0, np.zeros(3), np.zeros(3))
    with pytest.raises(SceneError) as err:
        build_obstacles([Sphere("s", np.zeros(3), 0.1), bad], "scene.toml")
    assert err.value.field == "obstacles[1].file"
    assert "not_a_mesh.stl" in str(err.value) and "\n" not in str(err.value)


def test_unknown_format_is_a_scene_error(tmp_path):
    f = tmp_path / "cube.xyz"
    f.write_text("1 2 3\n")
    with pytest.raises(SceneError, match=r"obstacles\[0\]\.file"):
        build_obstacles([Mesh("m", f, 1.0, np.zeros(3), np.zeros(3))])


def test_viewer_draws_the_obstacles_where_they_are_checked():
    from swarmplan.viz.shapes import obstacle_geometry

    shapes = [
        Cylinder("c", np.array([0.15, 0.21]), 0.02, 0.0, 0.25),
        Box("b", np.array([0.5, 0.0, 0.1]), np.array([0.1, 0.2, 0.3]), np.deg2rad([0, 0, 30])),
        Sphere("s", np.array([0.0, 0.3, 0.2]), 0.05),
        mesh_shape(),
    ]
    visuals = [obstacle_geometry(s) for s in shapes]
    built = build_obstacles(shapes)
    for v, o, s in zip(visuals, built, shapes, strict=True):
        np.testing.assert_allclose(o.transform, obstacle_transform(s))
        # three.js cylinders run along local y: the viewer turns y onto the checked z axis.
        expected = o.transform.copy()
        if isinstance(s, Cylinder):
            expected[:3, :3] = o.transform[:3, :3] @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
        np.testing.assert_allclose(v.transform, expected, atol=1e-15)
    c, b, sph = (v.geometry.lower({}) for v in visuals[:3])
    assert (c["radiusTop"], c["height"]) == (0.02, 0.25)
    assert (b["width"], b["height"], b["depth"]) == (0.1, 0.2, 0.3)
    assert sph["radius"] == 0.05
    np.testing.assert_allclose(visuals[3].geometry.vertices, built[3].mesh.vertices)
