"""Random UR5 and Panda cells (``independent.random_cells``: a table, a post and a block at
random places, 8 targets a whole-arm configuration reaches 2 cm clear): every one plans
complete and passes the independent checks of the plan and of its timed trajectory.

(Until 2026-12-21: three cells of each arm with 10 targets; their plans took too much of CI's
10 minutes.)"""

from __future__ import annotations

import pytest

from tests.independent.check_trajectory import check_trajectory
from tests.independent.random_cells import generate_cell
from tests.integration.checked_plans import plan_and_check

CELLS = [("ur5", 1), ("panda", 1)]
TARGETS = 8


@pytest.mark.slow
@pytest.mark.parametrize(("arm", "seed"), CELLS)
def test_random_cell_plans_complete_and_passes_the_independent_checks(tmp_path, arm, seed):
    scene = generate_cell(arm, seed, tmp_path, n_targets=TARGETS)
    run = plan_and_check(scene, tmp_path / "plan", seed=seed)
    assert run.code == 0, run.stderr
    assert run.report is not None and run.report.ok, run.report.summary()
    trajectory = check_trajectory(tmp_path / "plan" / "plan.json")
    assert trajectory.ok, trajectory.failures[:3]
