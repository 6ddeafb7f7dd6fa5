"""Scene loading: SI conversion, and one clear line with exit 2 for every kind of bad input."""

from __future__ import annotations

import copy
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmplan.cli import main
from swarmplan.errors import SceneError
from swarmplan.scene import Cylinder, load_scene
from tests.helpers import ROBOTS, SCENES
from tests.toml_writer import dumps

PAPER = tomllib.loads((SCENES / "paper.toml").read_text())
PAPER["robot"]["urdf"] = str(ROBOTS / "table1_arm.urdf")  # scenes written to tmp dirs


def test_paper_scene_in_si(paper_scene):
    assert paper_scene.units == "mm" and paper_scene.scale == 1e-3
    assert paper_scene.targets.shape == (15, 3)
    assert np.allclose(paper_scene.targets[0], [0.4, 0.0, 0.06])
    assert np.allclose(paper_scene.start, np.deg2rad([-80, 30, -30, -45, -80]))
    a, b = paper_scene.obstacles
    assert isinstance(a, Cylinder) and np.allclose(a.center, [0.15, 0.21])
    assert (a.radius, a.z_min, a.z_max) == pytest.approx((0.02, 0.0, 0.25))
    assert (b.radius, b.z_max) == pytest.approx((0.02, 0.2))
    assert paper_scene.collision.link_margin == pytest.approx(0.005)
    assert paper_scene.closed and paper_scene.first == 0


def test_units_metres_give_the_same_scene(tmp_path):
    doc = copy.deepcopy(PAPER)
    doc["units"] = "m"
    doc["targets"]["points"] = [[x / 1000 for x in p] for p in doc["targets"]["points"]]
    for ob in doc["obstacles"]:
        ob["center"] = [c / 1000 for c in ob["center"]]
        ob["radius"] /= 1000
        ob["z"] = [z / 1000 for z in ob["z"]]
    doc["collision"] = {"margin": 0.0, "link_margin": 0.005}
    path = tmp_path / "m.toml"
    path.write_text(dumps(doc))
    scene = load_scene(path)
    mm = load_scene(SCENES / "paper.toml")
    assert np.allclose(scene.targets, mm.targets)
    assert scene.obstacles[0].radius == pytest.approx(mm.obstacles[0].radius)


def _write(tmp_path, doc, name="scene.toml"):
    path = tmp_path / name
    path.write_text(dumps(doc) if isinstance(doc, dict) else doc)
    return path


def _check(path, capsys):
    code = main(["check", str(path)])
    err = capsys.readouterr().err
    return code, err


def _mutated(edit):
    doc = copy.deepcopy(PAPER)
    edit(doc)
    return doc


BAD_SCENES = {
    "missing key": (_mutated(lambda d: d["targets"].pop("points")), "targets.points: missing"),
    "misspelt key": (
        _mutated(lambda d: d["obstacles"][0].update(raduis=d["obstacles"][0].pop("radius"))),
        "obstacles[0].radius: missing required key (is 'raduis' a misspelling of it?)",
    ),
    "unknown key": (
        _mutated(lambda d: d["tour"].update(clossed=True)),
        "tour.clossed: unknown key; did you mean 'closed'?",
    ),
    "wrong type": (_mutated(lambda d: d["tour"].update(closed="yes")), "tour.closed: expected"),
    "wrong length": (
        _mutated(lambda d: d["targets"]["points"].__setitem__(3, [1.0, 2.0])),
        "targets.points[3]: expected 3 numbers, got 2",
    ),
    "nan radius": (
        _mutated(lambda d: d["obstacles"][1].update(radius=float("nan"))),
        "obstacles[1].radius: expected a finite number",
    ),
    "negative radius": (
        _mutated(lambda d: d["obstacles"][1].update(radius=-3)),
        "obstacles[1].radius: expected a positive number, got -3",
    ),
    "start outside limits": (
        _mutated(lambda d: d["robot"].update(start=[-80, 30, -30, -45, -95])),
        "robot.start[4]: -95 deg is outside joint 'joint5'",
    ),
    "start wrong length": (
        _mutated(lambda d: d["robot"].update(start=[0, 30, 0])),
        "robot.start: expected 5 numbers, got 3",
    ),
    "unknown robot": (
        _mutated(
            lambda d: (
                d["robot"].pop("urdf"),
                d["robot"].update(example_robot_data="ur55", start=[0] * 6),
            )
        ),
        "robot.example_robot_data: unknown example-robot-data robot 'ur55'; did you mean",
    ),
    "unknown frame": (
        _mutated(lambda d: d["robot"].update(ee_frame="gripper")),
        "robot.ee_frame: unknown frame 'gripper'",
    ),
    "unknown unit": (_mutated(lambda d: d.update(units="furlong")), "units: unknown value"),
    "unknown obstacle type": (
        _mutated(lambda d: d["obstacles"][0].update(type="cone")),
        "obstacles[0].type: unknown value 'cone' (valid: box, cylinder, mesh, sphere)",
    ),
    "zero box": (
        _mutated(
            lambda d: d["obstacles"].append(
                {"type": "box", "center": [0, 0, 0], "size": [10, 0, 10]}
            )
        ),
        "obstacles[2].size: expected 3 positive edge lengths",
    ),
    "missing mesh": (
        _mutated(lambda d: d["obstacles"].append({"type": "mesh", "file": "nope.stl"})),
        "obstacles[2].file: mesh file not found",
    ),
    "missing urdf": (
        _mutated(lambda d: d["robot"].update(urdf="nope.urdf")),
        "robot.urdf: URDF file not found",
    ),
    "first out of range": (
        _mutated(lambda d: d["tour"].update(first=15)),
        "tour.first: expected a target index below 15, got 15",
    ),
    "inverted z range": (
        _mutated(lambda d: d["obstacles"][0].update(z=[250, 0])),
        "obstacles[0].z: expected [bottom, top] with bottom < top",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENES))
def test_bad_scene_gives_one_line_and_exit_2(case, tmp_path, capsys):
    doc, expected = BAD_SCENES[case]
    path = _write(tmp_path, doc)
    code, err = _check(path, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"swarmplan check: error: {path}: ")
    assert expected in lines[0]


def test_missing_file(tmp_path, capsys):
    code, err = _check(tmp_path / "absent.toml", capsys)
    assert code == 2 and "absent.toml: file not found" in err and len(err.splitlines()) == 1


def test_toml_syntax_error(tmp_path, capsys):
    path = _write(tmp_path, 'name = "x"\nunits = "mm\n')
    code, err = _check(path, capsys)
    assert code == 2 and "TOML syntax error" in err and len(err.splitlines()) == 1


def test_scene_error_names_file_and_field(tmp_path):
    path = _write(tmp_path, BAD_SCENES["wrong length"][0])
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.file == str(path) and info.value.field == "targets.points[3]"


# -- mutated scenes: whatever the mutation, either a valid scene or exit 2 with one line -------
def _paths(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield (*prefix, k)
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield (*prefix, i)
            yield from _paths(v, (*prefix, i))


ALL_PATHS = list(_paths(PAPER))
REPLACEMENTS = st.one_of(
    st.just(float("nan")),
    st.just(float("inf")),
    st.just(-1.0),
    st.just(0),
    st.just(1e9),
    st.just("text"),
    st.just(True),
    st.just([]),
    st.just([1.0, 2.0]),
    st.just({}),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-1000, 1000),
)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    where=st.sampled_from(ALL_PATHS),
    action=st.sampled_from(["delete", "replace", "rename"]),
    value=REPLACEMENTS,
)
def test_mutated_scene_is_valid_or_one_line_exit_2(tmp_path, capsys, where, action, value):
    doc = copy.deepcopy(PAPER)
    parent = doc
    for key in where[:-1]:
        parent = parent[key]
    last = where[-1]
    if action == "delete":
        del parent[last]
    elif action == "replace":
        parent[last] = value
    elif isinstance(parent, dict):
        parent[str(last) + "x"] = parent.pop(last)
    else:
        parent[last] = value
    path = tmp_path / "mutated.toml"
    path.write_text(dumps(doc))
    code, err = _check(path, capsys)
    assert code in (0, 2)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, err
        assert lines[0].startswith(f"swarmplan check: error: {path}")
    else:
        assert err == ""


def test_absent_sections_give_the_dataclass_defaults():
    # Each section's defaults are written once, in its dataclass: an empty table in metres
    # parses to exactly them (in another unit the lengths make a round trip through it).
    from swarmplan.io.fields import Fields
    from swarmplan.scene.plan_section import PlanSettings, parse_plan
    from swarmplan.scene.solver_sections import IKSettings, OrderSettings, parse_ik, parse_order
    from swarmplan.scene.task_sections import (
        CollisionSettings,
        TourSettings,
        parse_collision,
        parse_tour,
    )

    assert parse_plan(Fields({}, "f"), 1.0) == PlanSettings()
    assert parse_collision(Fields({}, "f"), 1.0) == CollisionSettings()
    assert parse_ik(Fields({}, "f"), 1.0, 5) == IKSettings()
    assert parse_order(Fields({}, "f"), 5) == OrderSettings()
    assert parse_tour(Fields({}, "f"), 3) == TourSettings()
    assert parse_plan(Fields({}, "f"), 1e-3) == PlanSettings()  # mm: exact too
