"""Acceptance: `swarmplan plan` on 8 random Table-1 scenes, judged by the independent checker.

Every scene (tests/independent/random_scenes.py) has a whole-arm configuration 3 mm clear at
every target, found by an exhaustive search that shares no code with the planner, and cylinders
standing on the edges of the obstacle-free optimal tour. A planner passes when it plans at least
7 of 8 (exit 0), every plan it calls complete passes `check_plan` and `check_trajectory` with no
failure, every exit 1 names a target or a motion and why, and no exit 1 calls a target impossible
that the scene shows to be reachable 3 mm clear.

Until 2026-12-21 these were 20 scenes of 12–16 targets, with regression tests on the seeds where
the planner of 2026-12-15 (39f2478) exited 0 while line motions left their segments by 1.4–496
mm (seeds 0, 2, 4, 5, 6, 8, 10, 12, 17) or called two targets of seed 9 impossible that the scene
records 9.2 and 4.0 mm clear. Their plans took most of CI's 10 minutes, so the scenes are
fewer and smaller now (8 scenes of 6–9 targets) and the seeds draw other scenes; the checks
that caught those faults are the ones every scene here gets.

The checker judges the repository scenes' plans in test_plan.py.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import re
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from tests.independent.check_trajectory import check_trajectory
from tests.independent.random_scenes import generate_scene
from tests.integration.checked_plans import Run, plan_and_check

# every test here shares the session's runner: one worker plans the 8 scenes (pytest-xdist)
pytestmark = pytest.mark.xdist_group("random_scenes")

SEEDS = range(8)
TARGET_CLAIM = re.compile(r"^target (\d+)\b.*\b(clear|unreachable|collid)")
RECORDED = re.compile(r"^# target (\d+): q = \[([^\]]*)\], clearance ([-\d.]+) mm", re.M)
NAMES = re.compile(r"\b(target \d+|motion)\b")
REASON = re.compile(
    r"\b(collides|collision|unreachable|not clear|clearance|blocked|cannot|impossible|fails"
    r"|leaves|exceeds|no (clear|configuration|path|motion|way))\b"
)


def false_target_claims(run: Run) -> list[str]:
    """Problems that call a target unreachable or not clear although the scene file records a
    configuration reaching it ≥ 3 mm clear (found by the generator, checked with coal)."""
    recorded = {
        int(m.group(1)): float(m.group(3)) for m in RECORDED.finditer(run.scene.read_text())
    }
    plan = run.out / "plan.json"
    problems = json.loads(plan.read_text())["problems"] if plan.exists() else [run.stderr]
    out = []
    for problem in problems:
        m = TARGET_CLAIM.match(problem)
        if m and recorded.get(int(m.group(1)), -1.0) >= 3.0:
            out.append(f"{problem} [the scene records a {recorded[int(m.group(1))]} mm clear one]")
    return out


class Runner:
    """Plans each seed once per session (the tests of this module share it)."""

    def __init__(self, base: Path):
        self.base = base
        self.runs: dict[int, Run] = {}

    def run(self, seed: int) -> Run:
        if seed not in self.runs:
            self.runs[seed] = _plan_seed(self.base, seed)
        return self.runs[seed]

    def run_all(self, seeds) -> list[Run]:
        """Plan the seeds not planned yet, one process per core (each plan is one process's
        work: scenes this small never start the planner's own workers)."""
        todo = [s for s in seeds if s not in self.runs]
        workers = min(len(todo), len(os.sched_getaffinity(0)))
        if workers > 1:
            spawn = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(workers, mp_context=spawn) as pool:
                runs = pool.map(_plan_seed, [self.base] * len(todo), todo)
                for seed, run in zip(todo, runs, strict=True):
                    self.runs[seed] = run
        return [self.run(seed) for seed in seeds]


def _plan_seed(base: Path, seed: int) -> Run:
    scene = generate_scene(seed, base / "scenes")
    return plan_and_check(scene, base / f"plan_{seed}", seed=seed)


@pytest.fixture(scope="session")
def runner(tmp_path_factory) -> Runner:
    return Runner(tmp_path_factory.mktemp("random_scenes"))


@pytest.fixture(scope="session")
def random_runs(runner) -> list[Run]:
    return runner.run_all(SEEDS)


def _table(runs: list[Run]) -> str:
    return "\n".join(r.line() for r in runs)


@pytest.mark.slow
def test_planner_plans_at_least_7_of_8_random_scenes(random_runs):
    planned = [r for r in random_runs if r.code == 0]
    assert len(planned) >= 7, f"{len(planned)} of 8 exit 0:\n{_table(random_runs)}"


@pytest.mark.slow
def test_every_complete_random_plan_passes_the_independent_check(random_runs):
    rejected = [r for r in random_runs if r.code == 0 and not r.report.ok]
    assert not rejected, (
        f"{len(rejected)} plans exit 0 but fail the independent check:\n{_table(rejected)}"
    )


@pytest.mark.slow
def test_every_complete_random_trajectory_passes_the_independent_check(random_runs):
    """The timed trajectory.csv of every complete plan: limits, rest at the waypoints, the
    end-effector tolerance and link_margin at every 250 Hz row (check_trajectory)."""
    reports = {r.seed: check_trajectory(r.out / "plan.json") for r in random_runs if r.code == 0}
    failed = {seed: rep.failures[:3] for seed, rep in reports.items() if not rep.ok}
    assert not failed, failed
    assert all(rep.max_acceleration_ratio <= 1.01 for rep in reports.values())


@pytest.mark.slow
def test_every_failed_random_plan_names_a_target_or_motion_and_why(random_runs):
    failed = [r for r in random_runs if r.code == 1]
    unclear = [
        r
        for r in failed
        if len(r.stderr.strip().splitlines()) != 1
        or not (NAMES.search(r.stderr) and REASON.search(r.stderr))
    ]
    assert not unclear, f"exit 1 without a target/motion and reason:\n{_table(unclear)}"
    assert all(r.code in (0, 1) for r in random_runs), _table(random_runs)


@pytest.mark.slow
def test_no_random_plan_calls_a_provably_clear_target_impossible(random_runs):
    claims = {r.seed: false_target_claims(r) for r in random_runs if r.code == 1}
    claims = {seed: c for seed, c in claims.items() if c}
    assert not claims, "\n".join(f"seed {seed}: {c}" for seed, c in claims.items())
