"""The top-level API: a few names, imported on first use, and the README's Python example."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import swarmplan

ROOT = Path(__file__).resolve().parents[1]


def test_the_top_level_exports_a_small_api():
    assert 10 <= len(swarmplan.__all__) <= 20
    assert {"load_scene", "plan", "write_plan", "Scene", "Plan", "Robot"} <= set(swarmplan.__all__)
    assert "__version__" not in swarmplan.__all__ and swarmplan.__version__
    for name in swarmplan.__all__:
        assert getattr(swarmplan, name) is not None, name
    assert set(swarmplan.__all__) <= set(dir(swarmplan))


def test_the_names_are_the_packages_own():
    from swarmplan import planner, scene

    assert swarmplan.plan is planner.plan and swarmplan.write_plan is planner.write_plan
    assert swarmplan.Plan is planner.Plan and swarmplan.Motion is planner.Motion
    assert swarmplan.load_scene is scene.load_scene and swarmplan.Scene is scene.Scene
    assert swarmplan.Box is scene.Box and swarmplan.Mesh is scene.Mesh
    assert issubclass(swarmplan.SceneError, swarmplan.SwarmplanError)
    assert issubclass(swarmplan.InfeasibleError, swarmplan.SwarmplanError)


def test_plan_takes_a_scene_a_seed_a_progress_callback_and_workers():
    import inspect

    parameters = inspect.signature(swarmplan.plan).parameters
    assert list(parameters)[:4] == ["scene", "seed", "progress", "workers"]


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'plan_scene'"):
        swarmplan.plan_scene  # noqa: B018


def test_importing_the_package_and_the_command_line_stays_light():
    code = (
        "import sys, swarmplan, swarmplan.cli; "
        "print(sorted(m for m in ('numpy', 'pinocchio', 'trimesh', 'swarmplan.planner') "
        "if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_load_scene_and_build_from_the_top(tmp_path):
    scene = swarmplan.load_scene(ROOT / "scenes" / "paper.toml")
    assert isinstance(scene, swarmplan.Scene) and len(scene.targets) == 15
    with pytest.raises(swarmplan.SceneError, match=r"^<Scene.build>: robot.start"):
        swarmplan.Scene.build(robot=scene.robot, targets=[[400, 0, 60]], start=[0])


def readme_python() -> str:
    """The README's first Python example."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    found = re.search(r"```python\n(.*?)```", text, flags=re.S)
    assert found, "README.md has no python example"
    return found.group(1)


def test_the_readme_example_is_short():
    assert len(readme_python().strip().splitlines()) <= 16


@pytest.mark.slow
def test_the_readme_example_runs(tmp_path):
    done = subprocess.run(
        [sys.executable, "-c", readme_python()],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert "True" in done.stdout  # the plan is complete
    assert (tmp_path / "out" / "ur5_table" / "plan.json").is_file()


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_python_dash_m_runs_the_command_line():
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "swarmplan", "--version"], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0 and done.stdout.strip().endswith(swarmplan.__version__)
