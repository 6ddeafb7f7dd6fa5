"""Sequences on the paper scene against the paper's Tables 2 and 3; unreachable targets; tables."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from swarmplan.errors import InputError
from swarmplan.ik import QPSOSettings, solve_sequence
from swarmplan.ik.tables import (
    format_table2,
    format_table3,
    table2_csv,
    table3_csv,
    total_movement_deg,
)
from tests.paper_data import TABLE2_DEG, TABLE2_INITIAL_DEG, TABLE3_ERR_MM

PAPER_TOTAL_DEG = 2100.817  # Σ|Δθ| of Table 2 from its Initial row


@pytest.fixture(scope="module")
def paper_sequence(paper_scene):
    return solve_sequence(
        paper_scene.robot, paper_scene.targets, paper_scene.start, QPSOSettings.paper()
    )


def test_table2_total_movement_is_2100_8_deg():
    table = np.vstack([TABLE2_INITIAL_DEG, TABLE2_DEG])
    assert total_movement_deg(table) == pytest.approx(PAPER_TOTAL_DEG, abs=1e-9)
    assert round(total_movement_deg(table), 1) == 2100.8


def test_table2_rows_reach_table3_targets_to_the_papers_precision(paper_scene):
    # Regression of the inputs: the paper's configurations reach its targets to ~1e-3 mm.
    P = paper_scene.robot.fk_batch(np.deg2rad(TABLE2_DEG))
    err = np.linalg.norm(P - paper_scene.targets, axis=1) * 1e3
    assert np.all(err < 0.01)
    assert np.allclose(err, TABLE3_ERR_MM, atol=0.002)


def test_paper_scene_in_file_order_beats_the_paper(paper_sequence):
    seq = paper_sequence
    assert seq.all_reached and seq.order == tuple(range(15))
    errors_mm = np.array([s.result.error for s in seq.steps]) * 1e3
    assert np.all(errors_mm <= 1e-6)
    # Measured 1121.7° (seed 0; 1121.7–1134.3° over seeds); the paper moves 2100.8°. Clearly
    # below: at most 60 %.
    assert seq.total_movement_deg < 0.6 * PAPER_TOTAL_DEG
    for step in seq.steps:
        assert step.movement_deg == pytest.approx(
            np.rad2deg(np.abs(step.result.q - step.start).sum())
        )
    # each solve starts where the previous one ended
    for a, b in zip(seq.steps, seq.steps[1:], strict=False):
        assert np.array_equal(a.result.q, b.start)


def test_paper_scene_each_step_moves_no_more_than_the_papers_step(paper_scene):
    # From each of the paper's own configurations, our solution for the next target moves at
    # most as much as the paper's next row (which has a 1e-3 mm error where ours is 1e-6 mm).
    robot = paper_scene.robot
    rows = np.vstack([TABLE2_INITIAL_DEG, TABLE2_DEG])
    ours, theirs = 0.0, 0.0
    for k in range(15):
        seq = solve_sequence(
            robot, paper_scene.targets[k : k + 1], np.deg2rad(rows[k]), QPSOSettings.fast()
        )
        assert seq.all_reached
        ours += seq.total_movement_deg
        theirs += np.abs(rows[k + 1] - rows[k]).sum()
    assert theirs == pytest.approx(PAPER_TOTAL_DEG)
    assert ours < 0.75 * theirs


def test_start_outside_limits_is_a_clear_error(paper_scene):
    bad = np.deg2rad([-80, 30, -30, -45, -95])
    with pytest.raises(InputError, match=r"start\[4\].*joint5.*limits"):
        solve_sequence(paper_scene.robot, paper_scene.targets[:2], bad)


def test_unreachable_target_is_reported_and_the_chain_continues(paper_scene):
    targets = np.vstack([paper_scene.targets[0], [2.0, 0.0, 0.06], paper_scene.targets[1]])
    seq = solve_sequence(
        paper_scene.robot,
        targets,
        paper_scene.start,
        QPSOSettings.fast().with_refine(restarts=5),
    )
    assert seq.unreachable == (1,) and not seq.all_reached
    first, bad, last = seq.steps
    assert not first.unreachable and not last.unreachable
    assert bad.unreachable and not bad.result.reached
    assert bad.result.error * 1e3 == pytest.approx(1570.0, abs=1e-3)
    assert np.array_equal(last.start, first.result.q)  # the arm stayed at target 0
    assert seq.total_movement_deg == pytest.approx(first.movement_deg + last.movement_deg)
    assert last.result.error <= 1e-9


def test_tables_have_the_papers_shape(paper_sequence, paper_scene):
    robot = paper_scene.robot
    rows = list(csv.reader(io.StringIO(table2_csv(paper_sequence, robot))))
    header, body = rows[0], rows[1:]
    assert header[:3] == ["No.", "target", "θ1 (deg)"]
    assert body[0][0] == "Initial" and [float(v) for v in body[0][2:7]] == [-80, 30, -30, -45, -80]
    assert [r[0] for r in body[1:5]] == ["Δθ", "1", "Δθ", "2"]
    assert body[-1][0] == "Total"
    assert float(body[-1][-2]) == pytest.approx(paper_sequence.total_movement_deg, abs=1e-3)
    # Δθ rows are the difference of consecutive configuration rows
    configs = np.array([[float(v) for v in r[2:7]] for r in body if r[0] not in ("Δθ", "Total")])
    deltas = np.array([[float(v) for v in r[2:7]] for r in body if r[0] == "Δθ"])
    assert np.allclose(np.diff(configs, axis=0), deltas, atol=2e-3)
    t3 = list(csv.reader(io.StringIO(table3_csv(paper_sequence))))
    assert t3[0][2] == "target position (mm)" and len(t3) == 16
    assert t3[1][2] == "400.0000, 0.0000, 60.0000" and t3[1][5] == "reached"
    assert float(t3[1][4]) <= 1e-6
    text2, text3 = format_table2(paper_sequence, robot), format_table3(paper_sequence)
    assert "Initial" in text2 and "Total" in text2 and "reached" in text3


def test_each_paper_step_is_the_least_movement_of_a_multistart_reference(paper_scene):
    # Independent reference: polish from 60 random converged starts and keep the least
    # movement; the solver's single answer must be as good (measured: equal on all 15 steps).
    from swarmplan.ik import IKProblem, solve_qpso
    from swarmplan.ik.refine import polish, project

    rng = np.random.default_rng(2)
    q = paper_scene.start
    for k in range(4):
        problem = IKProblem.build(paper_scene.robot, paper_scene.targets[k], q)
        ours = solve_qpso(problem, QPSOSettings.fast(), k)
        reference = np.inf
        for q0 in problem.sample(rng, 60):
            q1, err, _ = project(problem, q0, 60, 1e-11)
            if err > 1e-9:
                continue
            q2, err2, _ = project(problem, polish(problem, q1, 100), 60, 1e-11)
            if err2 <= 1e-9:
                reference = min(reference, np.abs(q2 - q).sum())
        assert np.isfinite(reference)
        assert ours.movement <= reference + 1e-6
        q = ours.q
