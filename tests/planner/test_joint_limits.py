"""Joint speed and acceleration limits: the URDF's, the scene's overrides, bad values → exit 2.

Independent references: the URDFs' ``<limit velocity=…>`` read here with ``xml.etree``, the DH
table's ``max_velocity`` read with ``tomllib``, and unit conversions done by hand.
"""

from __future__ import annotations

import copy
import json
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from swarmplan.cli import main
from swarmplan.errors import RobotError, SceneError
from swarmplan.planner.world import DEFAULT_ACCELERATION_PER_VELOCITY, joint_limits
from swarmplan.robot import Robot
from swarmplan.robot.dh import load_dh_table
from swarmplan.scene import load_scene
from tests.helpers import ROBOTS, SCENES
from tests.independent.robots import example_robot_data_files
from tests.toml_writer import dumps

PAPER = tomllib.loads((SCENES / "paper.toml").read_text())
PAPER["robot"]["urdf"] = str(ROBOTS / "table1_arm.urdf")


def urdf_velocities(path) -> dict[str, float]:
    """Joint name → ``<limit velocity=…>`` [rad/s or m/s], read from the file."""
    root = ET.parse(path).getroot()
    out = {}
    for joint in root.findall("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("velocity") is not None:
            out[joint.get("name")] = float(limit.get("velocity"))
    return out


def test_table1_urdf_carries_the_dh_tables_speed_limits():
    table = tomllib.loads((ROBOTS / "table1_arm.toml").read_text())
    expected = np.deg2rad([row["max_velocity"] for row in table["joints"]])
    assert expected.tolist() == pytest.approx(np.deg2rad([180, 180, 180, 225, 225]).tolist())
    written = urdf_velocities(ROBOTS / "table1_arm.urdf")
    assert [written[f"joint{i}"] for i in range(1, 6)] == pytest.approx(expected.tolist())
    robot = Robot.from_urdf(ROBOTS / "table1_arm.urdf")
    np.testing.assert_allclose(robot.velocity_limit, expected, rtol=1e-15)
    # the DH table built in memory carries the same limits
    np.testing.assert_allclose(
        Robot.from_dh(ROBOTS / "table1_arm.toml").velocity_limit, expected, rtol=1e-15
    )


@pytest.mark.parametrize("name", ["ur5_cell", "panda_shelf"])
def test_stock_robots_take_their_urdf_speed_limits(name):
    scene = load_scene(SCENES / f"{name}.toml")
    urdf, _, _ = example_robot_data_files(scene.robot.source)
    written = urdf_velocities(urdf)
    expected = np.array([written[j] for j in scene.robot.joint_names])
    np.testing.assert_allclose(scene.robot.velocity_limit, expected, rtol=1e-12)
    limits = joint_limits(scene)
    np.testing.assert_allclose(limits.velocity, expected, rtol=1e-12)
    # no acceleration in these scenes: the documented default, 2 vmax per second
    np.testing.assert_allclose(limits.acceleration, DEFAULT_ACCELERATION_PER_VELOCITY * expected)


def test_paper_scene_states_its_accelerations(paper_scene):
    limits = joint_limits(paper_scene)
    np.testing.assert_allclose(limits.velocity, np.deg2rad([180, 180, 180, 225, 225]))
    np.testing.assert_allclose(limits.acceleration, np.deg2rad([360, 360, 360, 450, 450]))


def _write(tmp_path, doc, name="scene.toml"):
    path = tmp_path / name
    path.write_text(dumps(doc))
    return path


def test_scene_overrides_one_number_or_one_per_joint(tmp_path):
    doc = copy.deepcopy(PAPER)
    doc["robot"]["max_velocity"] = 90
    doc["robot"]["max_acceleration"] = [100, 200, 300, 400, 500.5]
    limits = joint_limits(load_scene(_write(tmp_path, doc)))
    assert limits.velocity.tolist() == pytest.approx([np.pi / 2] * 5)
    assert limits.acceleration.tolist() == pytest.approx(
        [v * np.pi / 180 for v in (100, 200, 300, 400, 500.5)]
    )


PRISMATIC_URDF = """<robot name="slide">
  <link name="base"/><link name="arm"/><link name="carriage"/><link name="tip"/>
  <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="{turn}"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="carriage"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="1" velocity="0.25"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="carriage"/><child link="tip"/>
    <origin xyz="0.05 0 0"/></joint>
</robot>
"""


def _slide_scene(tmp_path, turn_velocity="1.5", **robot):
    urdf = tmp_path / "slide.urdf"
    urdf.write_text(PRISMATIC_URDF.format(turn=turn_velocity))
    doc = {
        "name": "slide",
        "units": "mm",
        "robot": {"urdf": str(urdf), "ee_frame": "tip", "start": [0, 100], **robot},
        "targets": {"points": [[200, 0, 0], [0, 250, 0]]},
    }
    return _write(tmp_path, doc)


def test_prismatic_limits_are_in_the_scene_unit(tmp_path):
    scene = load_scene(_slide_scene(tmp_path))
    np.testing.assert_allclose(joint_limits(scene).velocity, [1.5, 0.25])
    scene = load_scene(_slide_scene(tmp_path, max_velocity=[90, 100], max_acceleration=[180, 400]))
    limits = joint_limits(scene)
    np.testing.assert_allclose(limits.velocity, [np.pi / 2, 0.1])  # 100 mm/s
    np.testing.assert_allclose(limits.acceleration, [np.pi, 0.4])  # 400 mm/s²


def test_urdf_without_a_speed_limit_needs_the_scenes(tmp_path, capsys):
    path = _slide_scene(tmp_path, turn_velocity="0")
    with pytest.raises(SceneError, match=r"robot\.max_velocity: .*no velocity limit for turn"):
        joint_limits(load_scene(path))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{path}: robot.max_velocity: " in err[0]
    # with the scene's limit it plans
    limits = joint_limits(load_scene(_slide_scene(tmp_path, "0", max_velocity=[45, 20])))
    np.testing.assert_allclose(limits.velocity, [np.pi / 4, 0.02])


BAD_LIMITS = {
    "negative": ({"max_velocity": -10}, "robot.max_velocity: expected a positive number, got -10"),
    "zero": ({"max_acceleration": 0}, "robot.max_acceleration: expected a positive number"),
    "nan": (
        {"max_acceleration": [360, 360, float("nan"), 450, 450]},
        "robot.max_acceleration[2]: expected a finite number",
    ),
    "inf": ({"max_velocity": float("inf")}, "robot.max_velocity: expected a finite number"),
    "wrong count": (
        {"max_acceleration": [360, 450]},
        "robot.max_acceleration: expected one number or 5 (one per moving joint: joint1, joint2, "
        "joint3, joint4, joint5), got 2",
    ),
    "string": ({"max_velocity": "fast"}, "robot.max_velocity: expected a number, got a string"),
    "negative in list": (
        {"max_velocity": [180, 180, -1, 225, 225]},
        "robot.max_velocity[2]: expected a positive number, got -1",
    ),
    "misspelt": ({"max_acceleraton": 10}, "robot.max_acceleraton: unknown key; did you mean"),
    "negative dwell": ({"plan.dwell": -1}, "plan.dwell: expected a number >= 0, got -1"),
    "zero rate": ({"plan.rate_hz": 0}, "plan.rate_hz: expected a positive number, got 0"),
    "absurd rate": ({"plan.rate_hz": 1e6}, "plan.rate_hz: expected at most 1000 Hz, got 1000000.0"),
    "absurd dwell": ({"plan.dwell": 1e9}, "plan.dwell: expected at most 3600 s, got 1000000000.0"),
    "unknown timing": ({"plan.timing": "fast"}, "plan.timing: unknown value 'fast' (valid: auto"),
    "zero deviation": (
        {"plan.timing_deviation": 0},
        "plan.timing_deviation: expected a positive number",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_LIMITS))
def test_bad_limits_give_one_line_and_exit_2(case, tmp_path, capsys):
    values, expected = BAD_LIMITS[case]
    doc = copy.deepcopy(PAPER)
    for key, value in values.items():
        section, _, name = key.rpartition(".")
        doc.setdefault(section or "robot", {})[name] = value
    path = _write(tmp_path, doc)
    assert main(["check", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"swarmplan check: error: {path}: ")
    assert expected in lines[0]


def test_bad_dh_speed_limit_names_the_row(tmp_path):
    text = (
        (ROBOTS / "table1_arm.toml")
        .read_text()
        .replace(
            "max_velocity = 180     # deg/s (our choice, see above)\n\n[[joints]]\nd = 0\na = 120",
            "max_velocity = -5\n\n[[joints]]\nd = 0\na = 120",
        )
    )
    path = tmp_path / "arm.toml"
    path.write_text(text)
    with pytest.raises(RobotError, match=r"joints\[1\]\.max_velocity: expected a positive number"):
        load_dh_table(path)


def test_check_prints_the_limits(capsys):
    assert main(["check", str(SCENES / "paper.toml"), "--json"]) == 0
    joints = json.loads(capsys.readouterr().out)["joints"]
    assert [j["max_velocity"] for j in joints] == pytest.approx([180, 180, 180, 225, 225])
    assert [j["max_acceleration"] for j in joints] == pytest.approx([360, 360, 360, 450, 450])
