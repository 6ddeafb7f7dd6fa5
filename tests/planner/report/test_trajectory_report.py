"""The trajectory report: ``trajectory.csv`` row by row, the plan.json fields, the plot.

References: the scene file and the URDF read directly (start configuration, speed and
acceleration limits), Pinocchio's own FK of every row (the end effector on its segment along a
line motion), finite differences of the positions (velocities), and sums over the timed motions.
"""

from __future__ import annotations

import io
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from swarmplan.planner.report.trajectory_report import (
    motion_fields,
    plot_trajectory,
    summary_lines,
    trajectory_csv,
    trajectory_fields,
)

ROOT = Path(__file__).resolve().parents[3]
SCENE_FILE = ROOT / "scenes" / "paper.toml"
JOINTS = [f"joint{i}" for i in range(1, 6)]


@pytest.fixture(scope="module")
def scene_file() -> dict:
    return tomllib.loads(SCENE_FILE.read_text())


@pytest.fixture(scope="module")
def urdf_speeds_deg(scene_file) -> np.ndarray:
    """The URDF's joint speed limits [deg/s], read with xml.etree."""
    root = ET.parse(SCENE_FILE.parent / scene_file["robot"]["urdf"]).getroot()
    joints = {j.get("name"): j for j in root.iter("joint")}
    return np.rad2deg([float(joints[name].find("limit").get("velocity")) for name in JOINTS])


@pytest.fixture(scope="module")
def csv(planned):
    text = trajectory_csv(planned.plan)
    header = text.splitlines()[0].split(",")
    table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    return header, table


def test_the_columns(csv):
    header, table = csv
    assert header == (
        ["t_s", "motion"]
        + [f"q_{j}_deg" for j in JOINTS]
        + [f"qd_{j}_deg_s" for j in JOINTS]
        + [f"qdd_{j}_deg_s2" for j in JOINTS]
    )
    assert table.shape[1] == len(header)


def test_one_row_per_period_to_just_past_the_cycle(csv, planned):
    _, table = csv
    trajectory = planned.plan.trajectory
    rate = planned.plan.scene.plan.rate_hz
    assert rate == 250.0  # the default: the paper scene sets none
    t = table[:, 0]
    np.testing.assert_allclose(t, np.arange(len(t)) / rate, atol=5e-7)  # printed to 1 µs
    cycle = sum(m.duration_s + m.dwell_s for m in trajectory.motions)
    assert cycle == pytest.approx(trajectory.cycle_time_s, rel=1e-12)
    assert t[-1] >= cycle - 1e-9 > t[-2]


def test_the_rows_start_at_the_start_and_rest_at_the_end(csv, planned, scene_file):
    _, table = csv
    q, qd, qdd = table[:, 2:7], table[:, 7:12], table[:, 12:17]
    np.testing.assert_allclose(q[0], scene_file["robot"]["start"], atol=1e-8)  # degrees
    end = np.rad2deg(planned.plan.motions[-1].waypoints[-1])
    np.testing.assert_allclose(q[-1], end, atol=1e-8)
    assert np.all(qd[-1] == 0) and np.all(qdd[-1] == 0)
    assert np.all(np.abs(qd[0]) < 1e-9)  # at rest at the start too


def test_the_motion_column_follows_the_timed_motions(csv, planned):
    _, table = csv
    t, k = table[:, 0], table[:, 1].astype(int)
    motions = planned.plan.trajectory.motions
    assert k[0] == 0 and k[-1] == len(motions) - 1 and np.all(np.diff(k) >= 0)
    clock = 0.0
    for index, m in enumerate(motions):
        assert m.start_s == pytest.approx(clock, abs=1e-12)
        rows = k == index
        assert rows.any()
        assert t[rows].min() >= m.start_s - 1e-6
        if index < len(motions) - 1:
            assert t[rows].max() < m.end_s + m.dwell_s + 1e-6
        clock = m.end_s + m.dwell_s


def test_the_end_effector_stays_on_each_line(csv, planned, ee_position):
    _, table = csv
    plan = planned.plan
    robot, targets = plan.scene.robot, plan.scene.targets
    tolerance = plan.scene.plan.line_tolerance
    k = table[:, 1].astype(int)
    P = ee_position(robot, np.deg2rad(table[:, 2:7]))
    checked = 0
    for index, m in enumerate(plan.motions):
        if m.kind == "free":
            continue
        a, b = targets[m.start], targets[m.end]
        ab = b - a
        s = np.clip((P[k == index] - a) @ ab / max(ab @ ab, 1e-300), 0, 1)[:, None]
        off = np.linalg.norm(P[k == index] - (a + s * ab), axis=1)
        assert off.max() <= tolerance + 1e-6, (index, m.kind, off.max())
        checked += len(off)
    assert checked > 0


def test_velocities_are_the_positions_rate_and_within_the_limits(
    csv, planned, scene_file, urdf_speeds_deg
):
    _, table = csv
    t, q, qd, qdd = table[:, 0], table[:, 2:7], table[:, 7:12], table[:, 12:17]
    amax = np.array(scene_file["robot"]["max_acceleration"], dtype=float)  # deg/s²
    h = np.diff(t)[:, None]
    # q(t + h) - q(t) = qd(t) h + ½ a h² with |a| ≤ amax: the forward difference is qd to ½ amax h
    slope = np.diff(q, axis=0) / h
    assert np.all(np.abs(slope - qd[:-1]) <= 0.5 * amax * h * (1 + 1e-3) + 1e-3)
    assert np.all(np.abs(qd) <= urdf_speeds_deg * (1 + 1e-6) + 1e-6)
    assert np.all(np.abs(qdd) <= amax * (1 + 1e-6) + 1e-6)
    # the limits are used: some joint runs near its top speed
    assert np.max(np.abs(qd) / urdf_speeds_deg) > 0.5


def test_the_plan_json_trajectory_fields(planned, scene_file, urdf_speeds_deg):
    plan = planned.plan
    trajectory = plan.trajectory
    fields = trajectory_fields(plan)
    durations = [m.duration_s for m in trajectory.motions]
    assert fields["file"] == "trajectory.csv" and fields["plot"] == "trajectory.png"
    assert fields["cycle_time_s"] == pytest.approx(sum(durations), abs=1e-9)
    assert fields["motion_time_s"] == pytest.approx(sum(durations), abs=1e-9)
    assert fields["dwell_time_s"] == 0.0 and fields["dwell_s"] == 0.0
    assert fields["rate_hz"] == 250.0 and fields["joint_units"] == ["deg"] * 5
    np.testing.assert_allclose(fields["max_velocity"], urdf_speeds_deg, atol=1e-8)
    np.testing.assert_allclose(fields["max_acceleration"], scene_file["robot"]["max_acceleration"])
    methods = [m.method for m in trajectory.motions]
    assert fields["methods"] == {name: methods.count(name) for name in sorted(set(methods))}
    assert sum(fields["methods"].values()) == len(plan.motions)
    assert fields["timing"] == "auto" and fields["timing_deviation_deg"] == pytest.approx(0.5)
    assert fields["check_allowance"] == pytest.approx(trajectory.allowance / 1e-3)  # in mm


def test_the_fields_of_each_timed_motion(planned):
    plan = planned.plan
    clock = 0.0
    for m in plan.trajectory.motions:
        fields = motion_fields(plan, m)
        assert fields["start_s"] == pytest.approx(clock, abs=1e-9)
        assert fields["duration_s"] == pytest.approx(m.timed.duration_s, abs=1e-9)
        assert fields["timing_method"] == m.method and fields["dwell_s"] == 0.0
        assert fields["timing_deviation_deg"] <= 0.5 + 1e-9  # within the scene's budget
        assert fields["timed_clearance_bound"] >= 1.0 - 1e-9  # link_margin 1 mm, in mm
        assert len(fields["timing_rejected"]) == len(m.rejected)
        clock += m.duration_s + m.dwell_s


def test_summary_lines(planned):
    trajectory = planned.plan.trajectory
    first, second = summary_lines(trajectory, 4)
    assert first.startswith(f"cycle time {sum(m.duration_s for m in trajectory.motions):.3f} s")
    assert "dwell 0.000 s (0 s at each of 4 targets)" in first
    methods = [m.method for m in trajectory.motions]
    for name in set(methods):
        assert f"{name} {methods.count(name)}" in first
    rejected = sum(len(m.rejected) for m in trajectory.motions)
    assert f"({rejected} rejected)" in second and "trajectory.csv at 250 Hz" in second


def test_the_plot_is_written_in_place(planned, tmp_path):
    path = tmp_path / "trajectory.png"
    plot_trajectory(planned.plan, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["trajectory.png"]  # no temporary left
