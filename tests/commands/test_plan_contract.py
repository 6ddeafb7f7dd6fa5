"""`swarmplan plan --json` as a program sees it: strict JSON alone on stdout, nothing on stderr
(OMPL's log lines and nanobind's leak reports silenced), and the same plan for the same seed."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.helpers import scene_subset


def _plan(tmp_path, name: str, seed: int) -> subprocess.CompletedProcess:
    # five of the paper's targets, two of them (14 -> 13) joined only by a free motion
    scene = tmp_path / "paper5.toml"
    if not scene.exists():
        scene_subset("paper", [0, 14, 13, 11, 1], scene)
    command = [sys.executable, "-m", "swarmplan.cli", "plan", str(scene)]
    command += ["--link-margin", "1", "--seed", str(seed), "--json", "--out", str(tmp_path / name)]
    return subprocess.run(command, capture_output=True, text=True, timeout=600)


def _without_timings(plan: dict) -> dict:
    return {k: v for k, v in plan.items() if k != "timings_s"}


@pytest.mark.slow  # two subprocess plans of five of the paper's targets
def test_plan_json_is_alone_on_stdout_and_the_same_for_the_same_seed(tmp_path):
    first, again = _plan(tmp_path, "a", 4), _plan(tmp_path, "b", 4)
    for run in (first, again):
        assert run.returncode == 0, run.stderr
        assert run.stderr == ""  # no OMPL log, no leak report, no warning
        json.loads(run.stdout, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    plan = json.loads(first.stdout)
    assert any(m["kind"] == "free" for m in plan["motions"])  # OMPL took part
    assert _without_timings(plan) == _without_timings(json.loads(again.stdout))
    on_disk = json.loads((tmp_path / "a" / "plan.json").read_text())
    assert _without_timings(on_disk) == _without_timings(plan)
