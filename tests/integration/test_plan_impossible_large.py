"""An impossible job at scale is answered soon (issue 17): 150 targets, one of them impossible.

The scene is ``scripts/arm_scenes.py``'s 150 targets among the paper's cylinders (seed 0, every
target reached by a configuration 8 mm clear, link_margin 5 mm) with target 128 moved to the
paper's target 13, which no configuration keeps more than 3.167 mm from cylinder A (docs/paper.md).
The planner used to fall back to the single method and screen every edge of every candidate tour
(no answer in 600 s); it now plans the fallback in one pass (85 s on 2 cores, 2026-12-21) and
exits 1 naming target 128, with plan.json written.

Marked ``heavy`` (a minute and a half of CI); ``pytest -m heavy`` runs it.
"""

from __future__ import annotations

import importlib.util
import json

import pytest

from swarmplan.cli import main
from tests.helpers import ROOT


def _arm_scenes():
    spec = importlib.util.spec_from_file_location("arm_scenes", ROOT / "scripts" / "arm_scenes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
@pytest.mark.heavy
def test_150_targets_with_one_impossible_exit_1_naming_it_without_repairs(tmp_path, capsys):
    lines = _arm_scenes().scene_text(150, 0, link_margin_mm=5.0).splitlines()
    first = lines.index("points = [") + 1
    lines[first + 128] = "    [239.000, 257.000, 86.000],"  # the paper's target 13
    scene = tmp_path / "impossible150.toml"
    scene.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "out"
    assert main(["plan", str(scene), "--out", str(out), "--workers", "2"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "target 128: the clearest configuration found keeps 3.167 mm" in err[0]
    plan = json.loads((out / "plan.json").read_text())
    assert plan["ok"] is False and len(plan["targets"]) == 150
    assert "screen_edges" not in plan["timings_s"]  # one pass: no tour repair
