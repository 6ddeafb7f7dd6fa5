"""Every script in examples/ runs: exit 0, and the numbers it prints are right.

The fast tier runs each one's ``--help`` (it parses, imports and documents itself); the slow
tier runs each one as a user would, in a temporary folder, with its outputs there too.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
PAPER_SINGLE_MM = 2071.9
"""The one-configuration planner's arm-aware optimum of the paper scene at 1 mm (docs/paper.md)."""
PAPER_OPTIMUM_MM = 1931.7726
"""The exact optimum of the paper's tour problem (docs/ordering.md)."""


def run_example(name: str, *args: str, cwd: Path, timeout: float = 600) -> str:
    """Run examples/<name> in ``cwd`` (temporary folders under it too); its stdout."""
    env = os.environ | {"TMPDIR": str(cwd), "MPLBACKEND": "Agg"}
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / name), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def number(text: str, pattern: str) -> float:
    """The number the regular expression's group captures in ``text``."""
    found = re.search(pattern, text)
    assert found, f"{pattern!r} not in:\n{text}"
    return float(found.group(1))


def test_there_are_five_examples_each_saying_how_to_run_it():
    assert len(EXAMPLES) >= 5
    for path in EXAMPLES:
        text = path.read_text(encoding="utf-8")
        assert text.startswith('"""'), path.name
        assert f"python examples/{path.name}" in text, path.name


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_each_example_documents_its_options(path, tmp_path):
    out = run_example(path.name, "--help", cwd=tmp_path, timeout=120)
    first = path.read_text(encoding="utf-8").split('"""')[1].splitlines()[0]
    assert " ".join(first.split()) in " ".join(out.split())


@pytest.mark.slow
def test_the_paper_scene_plans_complete_and_shorter_than_the_single_planner(tmp_path):
    out = run_example("plan_paper_scene.py", "--quick", "--out", "plan", cwd=tmp_path)
    assert "complete: True" in out
    length = number(out, r"tour length: ([\d.]+) mm")
    assert PAPER_OPTIMUM_MM - 0.1 < length < PAPER_SINGLE_MM
    assert (tmp_path / "plan" / "plan.json").is_file()
    assert (tmp_path / "plan" / "trajectory.csv").is_file()


@pytest.mark.slow
def test_the_ur5_cell_built_in_python_plans_complete(tmp_path):
    out = run_example("build_ur5_cell.py", "--quick", "--out", "plan", cwd=tmp_path)
    assert "complete: True" in out
    assert number(out, r"tour length: ([\d.]+) mm") > 1000.0  # 8 targets over half a metre
    assert 0.0 < number(out, r"cycle time: ([\d.]+) s") < 60.0
    clearances = [float(v) for v in re.findall(r"\s([\d.]+)\n", out)]
    assert len(clearances) >= 9 and min(clearances) >= 10.0 - 1e-6  # the 10 mm link margin
    assert (tmp_path / "plan" / "plan.json").is_file()


@pytest.mark.slow
def test_the_panda_from_its_urdf_plans_complete(tmp_path):
    out = run_example("panda_from_urdf.py", "--out", "plan", cwd=tmp_path)
    assert "panda.urdf: 7 moving joints" in out
    assert "complete: True" in out
    assert len(re.findall(r"^target \d: q = ", out, flags=re.M)) == 5
    assert number(out, r"tour length: ([\d.]+) mm") > 0.0


@pytest.mark.slow
def test_the_tiny_study_finds_the_optimum(tmp_path):
    out = run_example(
        "paper_study.py", "--runs", "3", "--iterations", "100", "--out", "study", cwd=tmp_path
    )
    assert number(out, r"optimum ([\d.]+) mm") == pytest.approx(PAPER_OPTIMUM_MM, abs=0.05)
    for g in (1, 3):
        best = number(out, rf"g = {g}: mean [\d.]+ mm, best ([\d.]+) mm")
        assert best >= PAPER_OPTIMUM_MM - 0.05
    assert (tmp_path / "study" / "fig4_convergence.png").is_file()


@pytest.mark.slow
def test_reading_a_plan_back_shows_the_limits_held(tmp_path):
    out = run_example("read_plan_outputs.py", cwd=tmp_path)
    assert "complete True" in out
    assert number(out, r"cycle time ([\d.]+) s") > 0.0
    shares = [int(v) for v in re.findall(r"\((\d+)%\)", out)]
    assert len(shares) == 5 and max(shares) <= 100  # each joint's peak speed within its limit
    assert list(tmp_path.glob("swarmplan-small-*/joint_angles.png"))
