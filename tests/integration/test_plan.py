"""`swarmplan plan` end to end on the paper scene (5 mm and 1 mm link margins), UR5 and Panda.

Independent references: Pinocchio FK of every written configuration, the straight segments of
line motions (checked here at every waypoint, by the independent checker of
``tests/independent`` at every point), sums recomputed from the written motions, and an analytic
bound on how far the Table-1 arm can stay from a cylinder: the arm lies in the vertical plane
through the base axis at the target's azimuth, so no link can be farther from a cylinder than
(distance of its axis to that plane) − its radius − the link radius, whenever the plane passes
the cylinder at a height below its top.
"""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest

from swarmplan.cli import main
from swarmplan.robot import Robot
from swarmplan.scene import load_scene
from tests.helpers import SCENES, scene_subset
from tests.independent.check_trajectory import check_trajectory, read_limits
from tests.integration.checked_plans import checked
from tests.paper_data import PAPER_TOUR_LENGTH_MM


def on_plan_worker(key: str):
    """The xdist group of the tests of one repository plan: they share one worker, where the
    session's ``repo_plan`` makes it once; the four plans can go to different workers."""
    return pytest.mark.xdist_group(f"repo_plan_{key}")


def per_plan(keys: list[str]) -> list:
    """Parameters, one per repository plan, each in its plan's xdist group."""
    return [pytest.param(key, marks=on_plan_worker(key)) for key in keys]


LINK_RADIUS_MM = 10.0


def _run(repo_plan, key):
    run = repo_plan(key)  # planned once per session (tests/integration/conftest.py)
    return run.code, json.loads((run.out / "plan.json").read_text()), run.out


@pytest.fixture(scope="module")
def paper_5mm(repo_plan):
    return _run(repo_plan, "paper_5mm")


@pytest.fixture(scope="module")
def paper_1mm(repo_plan):
    return _run(repo_plan, "paper_1mm")


def _check_targets_reached(plan, robot: Robot, scale: float):
    for t in plan["targets"]:
        q = np.deg2rad(t["q_deg"])
        assert robot.within_limits(q)
        error_mm = np.linalg.norm(robot.fk(q) / scale - np.array(t["position"])) * scale * 1e3
        assert error_mm <= 1e-6, t


def _check_motions(plan, robot: Robot, scale: float):
    """Continuity, kinds, line motions on their segments (at the waypoints) [m]."""
    by_index = {t["index"]: np.deg2rad(t["q_deg"]) for t in plan["targets"]}
    points = {t["index"]: np.asarray(t["position"]) * scale for t in plan["targets"]}
    tolerance = plan["line_tolerance"] * scale
    q = np.deg2rad(plan["start_deg"])
    for m in plan["motions"]:
        W = np.deg2rad(m["waypoints_deg"])
        assert m["kind"] in ("line", "free", "reconfigure") and m["clear"], m
        assert np.allclose(W[0], q, atol=1e-9)  # it starts where the arm is
        if m["from"] != "start":  # and every target is left in the configuration written for it
            assert np.allclose(W[0], by_index[m["from"]], atol=1e-9) or m["kind"] == "reconfigure"
        q = W[-1]
        P = robot.fk_batch(W)
        if m["to"] != "start":
            assert np.linalg.norm(P[-1] - points[m["to"]]) < 1e-9
        if m["kind"] == "line":
            a, b = points[m["from"]], points[m["to"]]
            u = (b - a) / np.linalg.norm(b - a)
            off = (P - a) - np.outer((P - a) @ u, u)
            assert np.max(np.linalg.norm(off, axis=1)) <= tolerance  # on the segment
            along = (P - a) @ u
            assert along.min() > -tolerance and along.max() < np.linalg.norm(b - a) + tolerance
            assert m["ee_path_length"] == pytest.approx(np.linalg.norm(b - a) / scale)
        elif m["kind"] == "reconfigure":
            assert np.max(np.linalg.norm(P - points[m["to"]], axis=1)) <= tolerance


def _clearance_bound_mm(target_mm, center_mm, radius_mm):
    azimuth = np.arctan2(target_mm[1], target_mm[0])
    normal = np.array([-np.sin(azimuth), np.cos(azimuth)])
    return abs(np.asarray(center_mm) @ normal) - radius_mm - LINK_RADIUS_MM


@on_plan_worker("paper_5mm")
@pytest.mark.slow
def test_paper_plan_at_5mm_is_impossible_and_says_which_target(paper_5mm, capsys):
    code, plan, out = paper_5mm
    assert code == 1 and plan["ok"] is False
    assert any("target 13" in p for p in plan["problems"])
    assert any("target 11" in p for p in plan["problems"])
    for name in ("joints.csv", "positions.csv", "order_convergence.png", "ik_convergence.png"):
        assert (out / name).stat().st_size > 0


@on_plan_worker("paper_5mm")
@pytest.mark.slow
def test_paper_targets_11_and_13_are_as_clear_as_geometry_allows(paper_5mm):
    _, plan, _ = paper_5mm
    by_index = {t["index"]: t for t in plan["targets"]}
    # target 11 passes cylinder B (250, 100), target 13 cylinder A (150, 210); both are below the
    # cylinders' tops and farther out than them, so the arm must pass beside them.
    for index, center in ((11, (250, 100)), (13, (150, 210))):
        bound = _clearance_bound_mm(by_index[index]["position"], center, 20.0)
        assert bound < 5.0  # hence no plan can keep link_margin = 5 mm
        assert by_index[index]["clearance"] <= bound + 1e-6
        assert by_index[index]["clearance"] >= bound - 0.01  # and the planner reaches it


@on_plan_worker("paper_1mm")
@pytest.mark.slow
def test_plan_html_page_holds_the_scene_and_animation(paper_1mm):
    _, _, out = paper_1mm
    page = (out / "plan.html").read_text()
    assert "<html" in page and "meshcat" in page.lower() and len(page) > 100_000


TODAY_ARM_AWARE_MM = 2071.898
"""The single-configuration planner's arm-aware tour of the paper scene at 1 mm (the exact
optimum once the edges its tracked lines could not follow were blocked)."""
TABLE2_MOVEMENT_DEG = 2100.8
"""The paper's Table 2 joint movement (Σ|Δθ| from the start through every target)."""


@on_plan_worker("paper_1mm")
@pytest.mark.slow
def test_paper_plan_at_1mm_is_complete_clear_and_short(paper_1mm):
    code, plan, _ = paper_1mm
    scene = load_scene(SCENES / "paper.toml")
    assert code == 0 and plan["ok"] is True and plan["problems"] == []
    assert plan["unit"] == "mm" and plan["link_margin"] == pytest.approx(1.0)
    assert plan["method"] == "sets" and plan["line_tolerance"] == pytest.approx(1.0)
    tour = plan["tour"]
    assert sorted(tour["order"]) == list(range(15)) and tour["order"][0] == 0
    assert tour["segment_optimal_length"] == pytest.approx(1931.7726, abs=1e-3)
    # No end-effector tour is shorter than the straight segments; this one beats the single-
    # configuration planner's arm-aware tour and the paper's (which collides).
    assert tour["segment_optimal_length"] - 1e-6 <= tour["length"] <= TODAY_ARM_AWARE_MM
    assert tour["length"] < PAPER_TOUR_LENGTH_MM
    # the written length is the sum of the motions' end-effector paths between targets
    between = [m["ee_path_length"] for m in plan["motions"] if "start" not in (m["from"], m["to"])]
    assert sum(between) == pytest.approx(tour["length"], rel=1e-12)
    assert tour["ordering_length"] == pytest.approx(tour["optimal_length"], rel=1e-9)
    assert all(m["clear"] and m["clearance_bound"] >= 1.0 - 1e-9 for m in plan["motions"])
    assert plan["motions"][0]["from"] == "start" and plan["motions"][0]["kind"] == "free"
    _check_targets_reached(plan, scene.robot, scene.scale)
    _check_motions(plan, scene.robot, scene.scale)
    # Far below Table 2's 2100.8 deg. (Not "at most the single-configuration planner's": the
    # sets method orders on path length first, and at seed 0 its shorter tour moves 1155 deg
    # against the single method's 1095 deg on its longer one; seeds 1 and 2 give 1083 and
    # 1072 deg. Choosing for movement, or time, is the objective the plan is asked for.)
    assert plan["total_movement_deg"] <= 0.6 * TABLE2_MOVEMENT_DEG
    selection = plan["configurations"]
    line_edges = {tuple(e) for e in tour["edges"]["line"]}
    free_on_line = [
        m
        for m in plan["motions"]
        if m["kind"] == "free"
        and "start" not in (m["from"], m["to"])
        and tuple(sorted((m["from"], m["to"]))) in line_edges
    ]
    assert selection["free_on_line"] == len(free_on_line)

    # What the selection minimises: movement plus 4π (720 deg) per free motion on a line edge.
    def objective(movement, free_on_line):
        return movement + 720.0 * free_on_line

    assert (
        objective(selection["movement_deg"], selection["free_on_line"])
        <= objective(selection["greedy_movement_deg"], selection["greedy_free_on_line"]) + 1e-6
    )


@pytest.mark.slow
@pytest.mark.parametrize("name", per_plan(["ur5_cell", "panda_shelf"]))
def test_stock_arm_scenes_plan_end_to_end(name, repo_plan):
    code, plan, out = _run(repo_plan, name)
    scene = load_scene(SCENES / f"{name}.toml")
    assert code == 0 and plan["ok"], plan["problems"]
    assert all(m["clear"] for m in plan["motions"]) and plan["method"] == "sets"
    _check_targets_reached(plan, scene.robot, scene.scale)
    _check_motions(plan, scene.robot, scene.scale)
    report = check_trajectory(out / "plan.json")  # the executed trajectory, independently
    assert report.ok, report.failures[:5]
    assert report.min_clearance >= plan["link_margin"]
    assert plan["cycle_time_s"] < _waypoint_trapezoids_s(plan, out)


def _trapezoid_s(distance: float, speed: float, acceleration: float) -> float:
    """Rest-to-rest time over ``distance`` with a speed and an acceleration limit."""
    if distance >= speed * speed / acceleration:
        return distance / speed + speed / acceleration
    return 2.0 * np.sqrt(distance / acceleration)


def _waypoint_trapezoids_s(plan: dict, out) -> float:
    """The baseline, computed here: every waypoint-to-waypoint line a synchronised trapezoid.

    All joints follow ``Δq · σ(t)``: ``σ̇ ≤ min_j vmax_j / |Δq_j|``, ``σ̈ ≤ min_j amax_j /
    |Δq_j|``, one trapezoid in σ from 0 to 1 per line; plus the plan's dwells.
    """
    from tests.independent.check_plan import _Context

    ctx = _Context(plan, out / "plan.json")
    vmax, amax = read_limits(ctx)
    total = sum(m["dwell_s"] for m in plan["motions"])
    for m in plan["motions"]:
        for dq in np.abs(np.diff(ctx.q(m["waypoints_deg"]), axis=0)):
            if dq.max() > 1e-12:
                moving = dq > 0
                speed = np.min(vmax[moving] / dq[moving])
                total += _trapezoid_s(1.0, speed, np.min(amax[moving] / dq[moving]))
    return total


@on_plan_worker("paper_1mm")
@pytest.mark.slow
def test_paper_trajectory_keeps_the_limits_the_tolerance_and_the_margin(paper_1mm):
    code, plan, out = paper_1mm
    assert code == 0
    report = check_trajectory(out / "plan.json")
    assert report.ok, report.failures[:5]
    # every sampled speed and acceleration within the limits (≤ 1 % over), measured 1.0000
    assert max(report.max_velocity_ratio, report.max_difference_velocity_ratio) <= 1.01
    assert max(report.max_acceleration_ratio, report.max_difference_acceleration_ratio) <= 1.01
    assert report.max_acceleration_ratio > 0.99  # time-optimal: some joint at its limit
    assert report.max_end_miss_ratio <= 1.0  # at rest at every motion's waypoints
    assert report.max_line_error <= plan["line_tolerance"]
    assert report.min_clearance >= 1.0  # link_margin, along the timed trajectory at 250 Hz
    # the cycle: the motions and dwells written, and far below stopping at every waypoint
    motions = plan["motions"]
    assert plan["cycle_time_s"] == pytest.approx(
        sum(m["duration_s"] + m["dwell_s"] for m in motions), rel=1e-9
    )
    assert plan["trajectory"]["rate_hz"] == 250 and plan["trajectory"]["dwell_s"] == 0
    baseline = _waypoint_trapezoids_s(plan, out)
    assert plan["cycle_time_s"] < 0.2 * baseline  # measured: 10.4 s against 126 s
    used = {m["timing_method"] for m in motions}
    assert used <= {"toppra-blend", "toppra-spline", "polyline-rest"}
    for m in motions:
        if m["timing_method"] != "polyline-rest":  # re-checked smooth paths keep the margin
            assert m["timed_clearance_bound"] >= 1.0 - 1e-9
        if m["kind"] != "free":
            assert m["timed_line_error"] <= plan["line_tolerance"]
    with (out / "trajectory.csv").open() as f:
        header = next(csv.reader(f))
    assert header[:3] == ["t_s", "motion", "q_joint1_deg"]
    assert header[-1] == "qdd_joint5_deg_s2"
    assert (out / "trajectory.png").stat().st_size > 20_000


@on_plan_worker("paper_1mm")
@pytest.mark.slow
def test_trajectory_check_catches_a_corrupted_file(paper_1mm, tmp_path):
    out = paper_1mm[2]
    for name in ("plan.json", "trajectory.csv"):
        shutil.copy(out / name, tmp_path / name)
    data = json.loads((tmp_path / "plan.json").read_text())
    data["scene_file"] = str(SCENES / "paper.toml")
    (tmp_path / "plan.json").write_text(json.dumps(data))
    lines = (tmp_path / "trajectory.csv").read_text().splitlines()
    header, rows = lines[0].split(","), [line.split(",") for line in lines[1:]]
    speed = [k for k, h in enumerate(header) if h.startswith("qd_")]
    for row in rows:  # velocities claimed 10 % higher than the positions move
        for k in speed:
            row[k] = f"{1.1 * float(row[k]):.6f}"
    joint = header.index("q_joint2_deg")
    rows[1000][joint] = f"{float(rows[1000][joint]) + 5:.9f}"  # one row 5° off
    text = "\n".join([",".join(header), *(",".join(r) for r in rows)]) + "\n"
    (tmp_path / "trajectory.csv").write_text(text)
    failures = " | ".join(check_trajectory(tmp_path / "plan.json").failures)
    assert "qd column disagrees with the positions" in failures
    assert "speed (qd column) reaches 1.03" in failures  # measured 0.94 of the limit before
    assert "acceleration (second differences)" in failures  # the 5° jump


def test_plan_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        (SCENES / "paper.toml")
        .read_text()
        .replace("radius = 20", "radius = -20", 1)
        .replace('"../robots/', f'"{SCENES.parent}/robots/')
    )
    assert main(["plan", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "obstacles[0].radius" in err


def test_plan_target_inside_obstacle_exits_2(tmp_path, capsys):
    text = (SCENES / "paper.toml").read_text().replace("[400, 0, 60]", "[150, 210, 100]")
    bad = tmp_path / "inside.toml"
    bad.write_text(text.replace('"../robots/', f'"{SCENES.parent}/robots/'))
    assert main(["plan", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "target 0" in err and "cylinder A" in err


@pytest.mark.slow
def test_plan_unreachable_target_exits_1_naming_it(tmp_path, capsys):
    # four of the paper's targets, the first (400, 0, 60) moved out of reach
    scene = scene_subset("paper", [0, 1, 10, 9], tmp_path / "far.toml", {0: [900, 0, 60]})
    assert main(["plan", str(scene), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "target 0 is unreachable (residual 470 mm)" in err
    plan = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert plan["ok"] is False and plan["targets"][0]["unreachable"] is True


@pytest.mark.slow
@pytest.mark.parametrize("key", per_plan(["paper_1mm", "ur5_cell", "panda_shelf"]))
def test_repo_scene_plans_pass_the_independent_check(key, repo_plan):
    """The independent checker (tests/independent, no swarmplan code) on the plans above:
    paper_1mm is the paper scene at --link-margin 1 (with --html, which only adds a file)."""
    run = checked(repo_plan(key))
    assert run.code == 0, run.line()
    assert run.report.ok, run.line()
