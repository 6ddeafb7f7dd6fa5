"""Seeded Table-1 arm scenes of any size whose every target the whole arm reaches clear.

Used by the benchmarks (``bench_plan.py``, ``bench_scale.py``); not part of the package.

A target is the end-effector point of a uniformly random configuration within the joint limits
that the whole-arm checker finds at least ``clear`` from every obstacle (so the target has a
configuration the planner can find), with z above ``z_min``, at least ``gap`` from every other
target and ``clear`` from every obstacle. The obstacles are those of a repository scene
(``paper``: its two cylinders; ``forest``: forest30's seven pillars). The scene is written as
TOML (mm) with the paper's start configuration and a closed tour from target 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from swarmplan.collision import ArmChecker
from swarmplan.planner.world import build_obstacles
from swarmplan.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
OBSTACLE_SCENES = {"paper": "paper.toml", "forest": "forest30.toml"}
START_DEG = [-80, 30, -30, -45, -80]


def obstacle_scene(name: str):
    """The repository scene whose obstacles a generated scene uses."""
    return load_scene(ROOT / "scenes" / OBSTACLE_SCENES[name])


def clear_targets(
    n: int,
    seed: int,
    obstacles: str = "paper",
    clear: float = 0.008,
    gap: float = 0.01,
    z_min: float = 0.01,
) -> np.ndarray:
    """``n`` targets [m] with a configuration ≥ ``clear`` from every obstacle (see the module)."""
    source = obstacle_scene(obstacles)
    robot = source.robot
    coal = build_obstacles(source.obstacles, source.path)
    checker = ArmChecker(robot, coal, link_margin=clear)
    rng = np.random.default_rng(seed)
    found: list[np.ndarray] = []
    while len(found) < n:
        Q = rng.uniform(robot.lower, robot.upper, (max(64, 4 * n), robot.nq))
        check = checker.check_batch(Q, distances=False)
        X = robot.fk_batch(Q[check.clear]).copy()
        X = X[X[:, 2] > z_min]
        if coal:
            X = X[np.min([o.point_clearance(X) for o in coal], axis=0) > clear]
        for x in X:
            if len(found) < n and all(np.linalg.norm(x - f) >= gap for f in found):
                found.append(x)
    return np.array(found)


def scene_text(
    n: int, seed: int, obstacles: str = "paper", link_margin_mm: float = 1.0, clear: float = 0.008
) -> str:
    """A scene file (TOML, mm) of :func:`clear_targets`."""
    source = obstacle_scene(obstacles)
    targets = clear_targets(n, seed, obstacles, clear)
    lines = [
        f"# {n} generated targets (seed {seed}), obstacles of {OBSTACLE_SCENES[obstacles]}",
        f'name = "table1_{obstacles}_{n}_seed{seed}"',
        'units = "mm"',
        "",
        "[robot]",
        f'urdf = "{(ROOT / "robots" / "table1_arm.urdf").as_posix()}"',
        'ee_frame = "tool"',
        f"start = {START_DEG}",
        "",
    ]
    for o in source.obstacles:
        lines += [
            "[[obstacles]]",
            f'name = "{o.name}"',
            'type = "cylinder"',
            f"center = [{o.center[0] * 1e3:.6f}, {o.center[1] * 1e3:.6f}]",
            f"radius = {o.radius * 1e3:.6f}",
            f"z = [{o.z_min * 1e3:.6f}, {o.z_max * 1e3:.6f}]",
            "",
        ]
    lines += ["[targets]", "points = ["]
    lines += [f"    [{x * 1e3:.3f}, {y * 1e3:.3f}, {z * 1e3:.3f}]," for x, y, z in targets]
    lines += [
        "]",
        "",
        "[tour]",
        "closed = true",
        "first = 0",
        "",
        "[collision]",
        "margin = 0",
        f"link_margin = {link_margin_mm}",
        "",
    ]
    return "\n".join(lines)


def write_scene(path: Path, n: int, seed: int, **kwargs) -> Path:
    """Write :func:`scene_text` to ``path`` and return it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(scene_text(n, seed, **kwargs), encoding="utf-8")
    return path
