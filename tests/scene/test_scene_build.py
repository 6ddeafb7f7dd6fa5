"""Scene.build: a scene made in Python is the scene its file would give, validated the same way."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from swarmplan.errors import SceneError
from swarmplan.scene import Box, Cylinder, Mesh, Scene, Sphere, load_scene
from swarmplan.scene.plan_section import PlanSettings
from swarmplan.scene.solver_sections import IKSettings, OrderSettings
from swarmplan.scene.tables import BUILD_FILE
from swarmplan.scene.task_sections import CollisionSettings, TourSettings
from tests.helpers import scene_subset

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
MESH = ROOT / "tests" / "data" / "collision" / "box_40x60x80mm.stl"
SETTINGS = {
    "tour": TourSettings,
    "collision": CollisionSettings,
    "order": OrderSettings,
    "ik": IKSettings,
    "plan": PlanSettings,
}


def _shape(table: dict, base: Path):
    """A scene file's [[obstacles]] table as the shape Scene.build takes (the file's unit)."""
    name = table.get("name", "")
    rpy = np.deg2rad(table.get("rpy_deg", [0.0, 0.0, 0.0]))
    if table["type"] == "cylinder":
        return Cylinder(name, table["center"], table["radius"], *table["z"])
    if table["type"] == "box":
        return Box(name, table["center"], table["size"], rpy)
    if table["type"] == "sphere":
        return Sphere(name, table["center"], table["radius"])
    return Mesh(name, base / table["file"], table.get("scale", 1.0), table["position"], rpy)


def build_like(path: Path) -> Scene:
    """Scene.build with the arguments that say what the scene file says."""
    data = tomllib.loads(path.read_text())
    robot = dict(data["robot"])
    if "urdf" in robot:
        source = path.parent / robot.pop("urdf")
    elif "dh" in robot:
        source = path.parent / robot.pop("dh")
    else:
        source = robot.pop("example_robot_data")
    return Scene.build(
        robot=source,
        targets=data["targets"]["points"],
        start=robot.pop("start"),
        obstacles=[_shape(o, path.parent) for o in data.get("obstacles", [])],
        units=data["units"],
        name=data.get("name", path.stem),
        **robot,  # ee_frame, locked, max_velocity, max_acceleration
        **{key: data[key] for key in SETTINGS if key in data},
    )


def assert_same_scene(a: Scene, b: Scene) -> None:
    assert (a.name, a.units, a.scale) == (b.name, b.units, b.scale)
    assert a.robot.joint_names == b.robot.joint_names
    assert (a.robot.ee_frame, a.robot.locked) == (b.robot.ee_frame, b.robot.locked)
    np.testing.assert_array_equal(a.start, b.start)
    np.testing.assert_array_equal(a.targets, b.targets)
    assert len(a.obstacles) == len(b.obstacles)
    for x, y in zip(a.obstacles, b.obstacles, strict=True):
        assert type(x) is type(y)
        for item in dataclasses.fields(x):
            u, v = getattr(x, item.name), getattr(y, item.name)
            if isinstance(u, np.ndarray):
                np.testing.assert_allclose(u, v, rtol=1e-12, atol=1e-15)
            else:
                assert u == v, item.name
    for key in (*SETTINGS, "joint_limits"):
        assert getattr(a, key) == getattr(b, key), key


SLOW_SCENES = {"panda_under_shelf", "ur5_post", "panda_shelf"}  # a second load of the same arm


@pytest.mark.parametrize(
    "path",
    [
        pytest.param(p, marks=[pytest.mark.slow] if p.stem in SLOW_SCENES else [])
        for p in sorted(SCENES.glob("*.toml"))
    ],
    ids=lambda p: p.stem,
)
def test_every_scene_file_builds_to_the_same_scene(path):
    assert_same_scene(load_scene(path), build_like(path))


def test_a_built_scene_names_no_file():
    scene = build_like(SCENES / "paper.toml")
    assert scene.path == Path(BUILD_FILE)


START = [-80, 30, -30, -45, -80]  # the Table-1 arm's, degrees


def test_a_given_robot_is_used_as_it_is(table1_robot):
    scene = Scene.build(robot=table1_robot, targets=[[400, 0, 60]], start=START)
    assert scene.robot is table1_robot
    again = Scene.build(
        robot=table1_robot, targets=[[400, 0, 60]], start=[0, 0, 0, 0], ee_frame="link4"
    )  # another frame: rebuilt from the same model
    assert again.robot is not table1_robot
    assert again.robot.ee_frame == "link4" and again.robot.nq == 4


def test_a_mesh_obstacle_builds_like_the_file(table1_robot):
    scene = Scene.build(
        robot=table1_robot,
        units="mm",
        targets=[[400, 0, 200], [400, 200, 200]],
        start=START,
        obstacles=[Mesh("block", MESH, 1.0, [600, 0, 0], np.deg2rad([0, 0, 30]))],
    )
    mesh = scene.obstacles[0]
    assert mesh.file == MESH and mesh.scale == pytest.approx(1e-3)
    np.testing.assert_allclose(mesh.position, [0.6, 0.0, 0.0])
    np.testing.assert_allclose(mesh.rpy, np.deg2rad([0, 0, 30]))


def _changed(settings: type) -> object:
    """An instance whose every float field differs from its default."""
    values = {}
    for item in dataclasses.fields(settings):
        default = item.default
        if item.type == "float":
            values[item.name] = 1.5 * default if default else 0.5
        elif item.type == "float | None":
            values[item.name] = 0.7
    return settings(**values)


@pytest.mark.parametrize("units", ["mm", "m"])
@pytest.mark.parametrize("section", sorted(SETTINGS))
def test_settings_objects_are_si_whatever_the_unit(section, units, table1_robot):
    given = _changed(SETTINGS[section])
    scene = Scene.build(
        robot=table1_robot,
        units=units,
        targets=[[0.4, 0, 0.2], [0.4, 0.2, 0.2]] if units == "m" else [[400, 0, 200]],
        start=START,
        **{section: given},
    )
    got = getattr(scene, section)
    for item in dataclasses.fields(given):
        u, v = getattr(given, item.name), getattr(got, item.name)
        assert u == v or math.isclose(u, v, rel_tol=1e-12), item.name


def test_a_loaded_scenes_settings_build_back_unchanged():
    paper = load_scene(SCENES / "paper.toml")
    scene = build_like(SCENES / "paper.toml")
    rebuilt = Scene.build(
        robot=scene.robot,
        targets=paper.targets / paper.scale,
        start=np.rad2deg(paper.start),
        obstacles=[],
        collision=paper.collision,
        plan=paper.plan,
        ik=paper.ik,
        order=paper.order,
        tour=paper.tour,
    )
    for key in SETTINGS:
        assert getattr(rebuilt, key) == getattr(paper, key), key


@pytest.mark.parametrize(
    ("changes", "field", "words"),
    [
        ({"start": [0, 30, 0]}, "robot.start", "expected 5 numbers, got 3"),
        ({"start": [0, 30, 900, 0, 0]}, "robot.start[2]", "outside joint 'joint3'"),
        ({"robot": 5}, "robot", "expected a Robot, an example-robot-data name"),
        ({"robot": "ur6"}, "robot.example_robot_data", "did you mean 'ur5'"),
        ({"robot": "missing.urdf"}, "robot.urdf", "URDF file not found"),
        ({"robot": "missing.toml"}, "robot.dh", "DH table file not found"),
        ({"ee_frame": "tool9"}, "robot.ee_frame", "unknown frame 'tool9'"),
        ({"units": "inch"}, "units", "valid: cm, m, mm"),
        ({"targets": [[400, 0, 200], [400, 0, 200]]}, "targets.points[1]", "the same point"),
        ({"targets": [[400, 0]]}, "targets.points[0]", "expected 3 numbers"),
        ({"obstacles": ["post"]}, "obstacles[0]", "expected a Box, Cylinder, Sphere or Mesh"),
        ({"obstacles": [Sphere("s", [0, 0, 0], -5)]}, "obstacles[0].radius", "positive"),
        ({"obstacles": [Box("b", [0, 0], [1, 1, 1])]}, "obstacles[0].center", "3 numbers"),
        ({"obstacles": [Cylinder("c", [0, 0], 5, 9, 1)]}, "obstacles[0].z", "bottom < top"),
        ({"obstacles": [Mesh("m", Path("no.stl"))]}, "obstacles[0].file", "not found"),
        ({"collision": {"link_margin": -1}}, "collision.link_margin", ">= 0"),
        ({"collision": TourSettings()}, "collision", "expected a CollisionSettings"),
        ({"plan": {"set_sise": 4}}, "plan", "set_size"),
        ({"plan": {"spacing": 0}}, "plan.spacing", "positive"),
        ({"tour": {"first": 3}}, "tour.first", "below 1"),
        ({"max_velocity": [1, 2]}, "robot.max_velocity", "expected one number or 5"),
        ({"max_acceleration": -1}, "robot.max_acceleration", "positive"),
        ({"locked": {"joint9": 10}}, "robot.locked", "unknown joint 'joint9'"),
        ({"locked": {"joint5": 100}}, "robot.locked.joint5", "outside the limits"),
    ],
)
def test_bad_input_names_its_field(changes, field, words, table1_robot):
    arm = {"robot": table1_robot, "start": START, "targets": [[400, 0, 200]]}
    with pytest.raises(SceneError) as error:
        Scene.build(**(arm | changes))
    message = str(error.value)
    assert message.startswith(f"{BUILD_FILE}: {field}"), message
    assert words in message, message
    assert "\n" not in message


@pytest.mark.slow
def test_a_built_scene_plans_like_its_file(tmp_path):
    from swarmplan.planner import plan

    path = scene_subset("ur5_cell", [0, 1, 2, 3, 4], tmp_path / "ur5_cell5.toml")
    built = Scene.build(
        robot="ur5",
        ee_frame="tool0",
        units="m",
        name="ur5_cell",
        start=[0, -90, 90, -90, -90, 0],
        obstacles=[
            Box("table", center=[0.5, 0.0, -0.05], size=[0.6, 1.0, 0.1]),
            Cylinder("post", center=[0.5, 0.0], radius=0.04, z_min=0.0, z_max=0.25),
        ],
        targets=tomllib.loads(path.read_text())["targets"]["points"],  # the five kept
        tour={"closed": True, "first": 0},
        collision={"margin": 0.01, "link_margin": 0.01},
    )
    a, b = plan(load_scene(path), seed=0), plan(built, seed=0)
    assert a.ok and b.ok
    assert a.order == b.order
    assert a.tour_length == pytest.approx(b.tour_length, rel=1e-12)
    assert a.movement == pytest.approx(b.movement, rel=1e-12)
    assert [m.kind for m in a.motions] == [m.kind for m in b.motions]
    assert a.trajectory.cycle_time_s == pytest.approx(b.trajectory.cycle_time_s, rel=1e-9)
