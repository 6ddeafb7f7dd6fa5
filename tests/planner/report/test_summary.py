"""The terminal summary of a plan, read back line by line and table by table.

References: the targets' Euclidean segments (tour length; the optimum by brute force over the
orders of the four targets, every edge being a line), Pinocchio's own FK (errors),
``tests/independent`` (clearances), and the joint movement recomputed from the motions.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from swarmplan.planner.report.summary import summary

PATHS = {"plan": Path("out/plan.json"), "trajectory": Path("out/trajectory.csv")}
MM = 1e-3


@pytest.fixture(scope="module")
def text(planned) -> str:
    return summary(planned.plan, PATHS)


def closed_length(points, order) -> float:
    closed = [*order, order[0]]
    return float(sum(np.linalg.norm(points[j] - points[i]) for i, j in itertools.pairwise(closed)))


def table_after(lines: list[str], header_start: str) -> tuple[list[str], list[list[str]]]:
    """The header cells and rows of the table whose header line starts with ``header_start``."""
    k = next(i for i, line in enumerate(lines) if line.split()[:2] == header_start.split())
    rows = []
    for line in lines[k + 2 :]:
        cells = line.split()
        if not cells or not (cells[0].isdigit() or cells[0] == "start"):
            break
        rows.append(cells)
    return lines[k].split(), rows


def test_the_scene_and_the_tour(text, planned, small_scene):
    lines = text.splitlines()
    p = planned.plan
    assert lines[0] == (f"scene 'paper': 4 targets, robot {small_scene.robot.source}, method sets")
    length = closed_length(small_scene.targets, p.order) / MM
    order = " ".join(str(t) for t in p.order)
    assert lines[1] == f"tour (maco): {length:.4f} mm of end-effector path; order {order} (closed)"
    best = min(
        closed_length(small_scene.targets, (0, *rest)) for rest in itertools.permutations([1, 2, 3])
    )
    ordering = closed_length(small_scene.targets, p.tour.order)
    gap = (ordering / best - 1) * 100
    assert lines[2].endswith(
        f" {ordering / MM:.4f} mm, exact optimum {best / MM:.4f} mm (gap {gap:.3f} %)"
    )
    assert lines[3].startswith("edges judged: 4 line, 0 free") and lines[3].endswith("blocked 0")
    assert (
        lines[4]
        == f"  (optimum with end-effector segments only, the paper's rule: {best / MM:.4f} mm)"
    )


def test_the_target_table(text, planned, small_scene, ee_position, arm_world):
    p = planned.plan
    headers, rows = table_after(text.splitlines(), "# target")
    assert headers == [
        "#",
        "target",
        "error",
        "[mm]",
        "movement",
        "[deg]",
        "clearance",
        "[mm]",
        "clear",
    ]
    assert [int(r[0]) for r in rows] == [1, 2, 3, 4]
    assert [int(r[1]) for r in rows] == list(p.order)
    Q = np.array([s.result.q for s in p.sequence.steps])
    errors = np.linalg.norm(
        ee_position(small_scene.robot, Q) - small_scene.targets[list(p.order)], axis=1
    )
    np.testing.assert_allclose([float(r[2]) for r in rows], errors / MM, atol=1e-9)
    clearances = [arm_world.clearance(q) / MM for q in Q]
    np.testing.assert_allclose([float(r[4]) for r in rows], clearances, atol=1e-3)
    assert [r[5] for r in rows] == ["yes"] * 4
    # each target's movement: from the configuration left before to the one it is left in
    arrive = {m.end: m.waypoints[-1] for m in reversed(p.motions) if m.kind != "reconfigure"}
    previous = p.motions[0].waypoints[0]
    for row, step in zip(rows, p.sequence.steps, strict=True):
        depart = step.result.q
        moved = (
            np.abs(arrive[step.index] - previous).sum() + np.abs(depart - arrive[step.index]).sum()
        )
        assert float(row[3]) == pytest.approx(np.rad2deg(moved), abs=1e-3)
        previous = depart


def test_the_movement_line(text, planned):
    p = planned.plan
    first, last = p.order[0], p.order[-1]
    back = next(k for k, m in enumerate(p.motions) if (m.start, m.end) == (last, first))
    moved = sum(np.abs(m.waypoints[-1] - m.waypoints[0]).sum() for m in p.motions[:back])
    (line,) = [x for x in text.splitlines() if x.startswith("total movement")]
    numbers = [float(w) for w in line.replace("(", " ").replace(")", " ").split() if w[0].isdigit()]
    total, chosen, free_on_line, greedy, greedy_free_on_line = numbers
    assert total == pytest.approx(np.rad2deg(moved), abs=1e-3)
    assert chosen == pytest.approx(np.rad2deg(moved), abs=0.05)
    assert greedy == pytest.approx(np.rad2deg(p.greedy_movement), abs=0.05)
    assert (free_on_line, greedy_free_on_line) == (p.free_on_line, p.greedy_free_on_line)


def test_the_motion_table(text, planned, small_scene):
    p = planned.plan
    headers, rows = table_after(text.splitlines(), "from to")
    assert headers == [
        *("from", "to", "kind", "waypoints", "EE", "path", "[mm]", "clearance", "[mm]"),
        *("line", "error", "[mm]", "clear", "time", "[s]", "timing"),
    ]
    assert len(rows) == len(p.motions)
    targets = small_scene.targets
    for row, m, timing in zip(rows, p.motions, p.trajectory.motions, strict=True):
        start, end, kind, waypoints, ee = row[0], row[1], row[2], int(row[3]), float(row[4])
        assert start == ("start" if m.start is None else str(m.start))
        assert end == ("start" if m.end is None else str(m.end))
        assert kind == m.kind and waypoints == len(m.waypoints)
        if kind == "line":
            assert ee == pytest.approx(
                np.linalg.norm(targets[m.end] - targets[m.start]) / MM, abs=1e-3
            )
        elif kind == "reconfigure":
            assert ee == 0.0
        assert row[-3] == "yes"
        assert float(row[-2]) == pytest.approx(timing.duration_s, abs=5e-4)
        assert row[-1] == timing.method
    # the times add up to the cycle
    cycle = sum(float(r[-2]) for r in rows)
    assert cycle == pytest.approx(p.trajectory.cycle_time_s, abs=5e-4 * len(rows))


def test_the_last_lines(text, planned):
    lines = text.splitlines()
    timings = planned.plan.timings
    assert lines[-3] == "timings: " + ", ".join(f"{k} {v:.2f} s" for k, v in timings.items())
    checks = planned.plan.checks
    assert checks["configurations"] > 0 and checks["distance_queries"] > 0
    assert lines[-2] == (
        f"checks: {checks['configurations']} arm configurations tested, "
        f"{checks['distance_queries']} exact distance queries"
    )
    assert lines[-1] == "wrote out/plan.json, out/trajectory.csv"
    cycle = planned.plan.trajectory.cycle_time_s
    assert any(line.startswith(f"cycle time {cycle:.3f} s") for line in lines)


def test_without_a_trajectory_nor_a_greedy_choice(planned):
    p = replace(planned.plan, trajectory=None, greedy_movement=None)
    text = summary(p, {"plan": Path("plan.json")})
    assert "cycle time" not in text and "greedy choice" not in text
    headers, rows = table_after(text.splitlines(), "from to")
    assert "time" not in " ".join(headers) and len(rows) == len(p.motions)
    assert text.splitlines()[-1] == "wrote plan.json"
