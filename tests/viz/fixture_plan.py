"""A fixture plan.json for the viewer's tests, written without `swarmplan plan`.

It goes start → targets 0, 1, 2 of the paper scene through the paper's Table 2 configurations,
with waypoints on straight joint-space lines. Used by the replay, viewer and browser tests.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from tests.helpers import SCENES
from tests.paper_data import TABLE2_DEG, TABLE2_INITIAL_DEG

PAPER_SCENE = SCENES / "paper.toml"
FIXTURE_ORDER = (0, 1, 2)
STEPS = 12  # waypoints per motion, both ends included


def _line(a_deg: np.ndarray, b_deg: np.ndarray, steps: int = STEPS) -> np.ndarray:
    return np.linspace(a_deg, b_deg, steps)


def fixture_plan(
    scene_file: str,
    colliding: tuple[int, ...] = (2,),
    order: tuple[int, ...] = FIXTURE_ORDER,
    closed: bool = False,
) -> dict:
    """A plan.json dict: start → targets in ``order``, Table 2 configurations, linear waypoints.

    Motion ``k`` is marked not clear when ``k`` is in ``colliding``. A closed plan adds the
    motion back to the first target.
    """
    visits = [*order, order[0]] if closed else list(order)
    configs = [TABLE2_INITIAL_DEG] + [TABLE2_DEG[i] for i in visits]
    sources: list[int | str] = ["start", *visits[:-1]]
    motions = [
        {
            "from": source,
            "to": target,
            "waypoints_deg": _line(configs[k], configs[k + 1]).tolist(),
            "clear": k not in colliding,
            "min_clearance": 0.004 if k not in colliding else -0.001,
        }
        for k, (source, target) in enumerate(zip(sources, visits, strict=True))
    ]
    return {
        "scene": "paper",
        "scene_file": scene_file,
        "unit": "mm",
        "robot": {"joints": [f"joint{i}" for i in range(1, 6)], "ee_frame": "tool"},
        "start_deg": TABLE2_INITIAL_DEG.tolist(),
        "tour": {"order": list(order), "length": 1.0, "closed": closed},
        "targets": [],
        "motions": motions,
        "total_movement_deg": 0.0,
        "seed": 0,
        "timings_s": {},
    }


def write_fixture_plan(
    folder: Path, relative: bool = True, plan_options: dict | None = None, **changes: object
) -> Path:
    """Write the fixture plan as ``folder/plan.json`` (scene path relative to it by default).

    ``plan_options`` go to :func:`fixture_plan`; ``changes`` replace top-level keys.
    """
    folder.mkdir(parents=True, exist_ok=True)
    scene = PAPER_SCENE.resolve()
    scene_file = os.path.relpath(scene, folder.resolve()) if relative else str(scene)
    plan = fixture_plan(scene_file, **(plan_options or {}))
    plan.update(changes)
    path = folder / "plan.json"
    path.write_text(json.dumps(plan), encoding="utf-8")
    return path
