"""The small valid scene of the hardening tests (issue 13): the Table-1 arm, three targets."""

from __future__ import annotations

import copy
from pathlib import Path

from tests import toml_writer
from tests.helpers import ROBOTS

BASE = {
    "name": "three",
    "units": "mm",
    "robot": {
        "urdf": str(ROBOTS / "table1_arm.urdf"),
        "ee_frame": "tool",
        "start": [-80, 30, -30, -45, -80],
    },
    "targets": {"points": [[400, 0, 60], [265, 52, 115], [300, -100, 100]]},
}


def write_scene(tmp_path: Path, change=None, name: str = "scene.toml", text: str | None = None):
    doc = copy.deepcopy(BASE)
    if change is not None:
        change(doc)
    path = tmp_path / name
    path.write_text(text if text is not None else toml_writer.dumps(doc), encoding="utf-8")
    return path


def plan_one_target(folder: Path):
    """The plan of the small scene cut to its first target (written to ``folder``), seed 0."""
    from swarmplan.planner import plan
    from swarmplan.scene import load_scene

    scene = write_scene(folder, lambda d: d["targets"].update(points=[[400, 0, 60]]))
    return plan(load_scene(scene), seed=0)
