"""Random Table-1 scenes whose every target provably has a whole-arm configuration 3 mm clear.

A scene (seeded, ``numpy.random.default_rng(seed)``): 6–9 targets that are end-effector points
of random configurations inside the joint limits (20 mm ≤ z ≤ 300 mm, the cylinders' band; ≥ 60
mm from the base axis; ≥ 40 mm apart); the exact obstacle-free closed tour from target 0
(:func:`held_karp`); 2–4 vertical cylinders (radius 10–25 mm, height 100–300 mm from z = 0)
whose axes stand on points of distinct edges of that tour. A cylinder is drawn again when it
comes within 5 mm of a target, overlaps another cylinder, leaves the start configuration less
than 3 mm clear, or leaves a target with no configuration 3 mm clear (and no self-collision) in
the exhaustive grid of its self-motion (:meth:`Table1Arm.self_motion`, checked with coal); the
clear configuration found for each target is written as a comment in the scene file.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .held_karp import held_karp
from .robot_model import Kinematics, load_urdf
from .scene_file import Obstacle, obstacle_from_item
from .shapes import signed_distance_to
from .table1_ik import Table1Arm
from .world import ArmWorld

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "robots" / "table1_arm.urdf"
DH_TABLE = ROOT / "robots" / "table1_arm.toml"
JOINTS = ["joint1", "joint2", "joint3", "joint4", "joint5"]
START_DEG = [-80.0, 30.0, -30.0, -45.0, -80.0]  # the paper's start (Table 2, "Initial")
MM = 1e-3
CLEAR_MM = 3.0  # every target and the start keep this from every cylinder
TARGET_GAP_MM = 5.0  # no target within this of a cylinder
GRID_DEG = 1.5  # θ4, θ5 grid of the exhaustive self-motion search
COARSE_GRID_DEG = 6.0  # tried first (every 4th node of the fine grid)


@dataclass(frozen=True)
class Cylinder:
    center: tuple[float, float]  # mm
    radius: float
    height: float
    edge: tuple[int, int]
    t: float

    def item(self, k: int) -> dict:
        return {
            "name": f"cylinder {k}",
            "type": "cylinder",
            "center": list(self.center),
            "radius": self.radius,
            "z": [0.0, self.height],
        }

    def obstacle(self, k: int) -> Obstacle:
        return obstacle_from_item(k, self.item(k), MM, ROOT)


class _Arm:
    """The Table-1 arm: URDF geometry and FK, and the DH closed-form self-motion."""

    def __init__(self):
        self.model = load_urdf(URDF)
        self.kin = Kinematics(self.model, JOINTS)
        self.dh = Table1Arm(DH_TABLE)

    def world(self, cylinders: list[Cylinder]) -> ArmWorld:
        return ArmWorld(self.kin, [c.obstacle(k) for k, c in enumerate(cylinders)])


def clear_configuration(arm: _Arm, world: ArmWorld, p_mm: np.ndarray) -> np.ndarray | None:
    """A configuration [rad] reaching p with every link ≥ 3 mm from every obstacle and no
    self-collision, or None when the whole θ4/θ5 grid of the self-motion has none.

    Candidates are tried best lower bound first; a candidate whose upper bound on clearance is
    below 3 mm cannot be clear and is skipped; every accepted one passed coal's exact check.
    """
    for step in COARSE_GRID_DEG, GRID_DEG:  # the coarse grid is a subset of the fine one
        q = _search_grid(arm, world, p_mm, step)
        if q is not None:
            return q
    return None


def _search_grid(arm: _Arm, world: ArmWorld, p_mm: np.ndarray, step: float) -> np.ndarray | None:
    C = arm.dh.self_motion(np.asarray(p_mm) * MM, step)
    if len(C) == 0:
        return None
    threshold = CLEAR_MM * MM
    if not world.obstacles:
        ok = world.configs_clear(C[:256], threshold)
        return C[int(np.argmax(ok))] if ok.any() else None
    GP = world.geometry_poses(C)
    lower, upper = world.obstacle_bounds(GP)
    lb, ub = lower.min(axis=(1, 2)), upper.min(axis=(1, 2))
    idx = np.flatnonzero(ub >= threshold)
    idx = idx[np.argsort(-lb[idx], kind="stable")]
    for start in range(0, len(idx), 64):
        batch = idx[start : start + 64]
        ok = world.configs_clear(C[batch], threshold, GP[batch], lower[batch])
        if ok.any():
            return C[batch[int(np.argmax(ok))]]
    return None


def _draw_targets(rng, arm: _Arm, n: int) -> np.ndarray:
    lo, hi = arm.kin.lower, arm.kin.upper
    points: list[np.ndarray] = []
    while len(points) < n:
        Q = rng.uniform(lo, hi, size=(256, len(lo)))
        P = np.round(arm.kin.frame_position(Q, "tool") / MM, 3)
        for p in P:
            if not 20.0 <= p[2] <= 300.0 or np.hypot(p[0], p[1]) < 60.0:
                continue
            if points and np.min(np.linalg.norm(np.array(points) - p, axis=1)) < 40.0:
                continue
            points.append(p)
            if len(points) == n:
                break
    return np.array(points)


def _draw_cylinder(rng, targets, edge) -> Cylinder:
    i, j = edge
    t = float(rng.uniform(0.2, 0.8))
    x, y, _ = targets[i] + t * (targets[j] - targets[i])
    radius = float(np.round(rng.uniform(10.0, 25.0), 2))
    height = float(np.round(rng.uniform(100.0, 300.0), 1))
    return Cylinder((float(np.round(x, 3)), float(np.round(y, 3))), radius, height, edge, t)


def _acceptable(arm, cylinders, new, targets, configs, start) -> dict[int, np.ndarray] | None:
    """The clear configuration of every target with ``new`` added, or None if it is rejected."""
    obs = new.obstacle(len(cylinders))
    if (
        np.min(
            signed_distance_to(
                targets * MM, "cylinder", obs.pose, radius=obs.radius, length=obs.length
            )
        )
        < TARGET_GAP_MM * MM
    ):
        return None
    for c in cylinders:
        if np.hypot(*np.subtract(c.center, new.center)) < c.radius + new.radius:
            return None
    world = arm.world([*cylinders, new])
    if not world.configs_clear(start[None], CLEAR_MM * MM)[0]:
        return None
    out = {}
    for k, p in enumerate(targets):
        q = configs.get(k)
        if q is None or not world.configs_clear(q[None], CLEAR_MM * MM)[0]:
            q = clear_configuration(arm, world, p)
            if q is None:
                return None
        out[k] = q
    return out


TARGETS = (6, 9)
"""Fewest and most targets of a scene (12–16 until 2026-12-21: the 20 scenes' plans took most of
CI's 10 minutes)."""


def build_scene(seed: int) -> dict:
    """Everything a scene file holds, drawn from ``seed`` (see the module docstring)."""
    rng = np.random.default_rng(seed)
    arm = _Arm()
    start = np.deg2rad(START_DEG)
    for _ in range(50):
        targets = _draw_targets(rng, arm, int(rng.integers(TARGETS[0], TARGETS[1] + 1)))
        D = np.linalg.norm(targets[:, None] - targets[None], axis=-1)
        length, order = held_karp(D, closed=True)
        edges = list(zip(order, [*order[1:], order[0]], strict=True))
        configs = {}
        free_world = arm.world([])
        for k, p in enumerate(targets):
            q = clear_configuration(arm, free_world, p)
            if q is not None:
                configs[k] = q
        if len(configs) < len(targets):
            continue  # a target whose whole self-motion collides with the arm itself
        cylinders: list[Cylinder] = []
        n_cyl = int(rng.integers(2, 5))
        for e in rng.permutation(len(edges)):
            for _ in range(10):
                new = _draw_cylinder(rng, targets, edges[e])
                found = _acceptable(arm, cylinders, new, targets, configs, start)
                if found is not None:
                    cylinders.append(new)
                    configs = found
                    break
            if len(cylinders) == n_cyl:
                break
        if len(cylinders) < n_cyl:
            continue
        world = arm.world(cylinders)
        configs = {k: clear_configuration(arm, world, p) for k, p in enumerate(targets)}
        clearances = [world.clearance(configs[k]) / MM for k in range(len(targets))]
        return {
            "seed": seed,
            "targets": targets,
            "order": order,
            "length": length,
            "cylinders": cylinders,
            "configs": [np.rad2deg(configs[k]) for k in range(len(targets))],
            "clearances": clearances,
            "start_clearance": world.clearance(start) / MM,
        }
    raise RuntimeError(f"seed {seed}: no scene after 50 draws")


def _fmt(x: float) -> str:
    return f"{float(x):.6g}" if abs(x) < 1e5 else repr(float(x))


def _vec(v) -> str:
    return "[" + ", ".join(_fmt(x) for x in v) + "]"


def scene_text(s: dict) -> str:
    lines = [
        f"# Random Table-1 scene, seed {s['seed']} (tests/independent/random_scenes.py).",
        f"# Obstacle-free optimal closed tour (Held-Karp): {s['order']}, {s['length']:.4f} mm.",
        f"# Start configuration clearance: {s['start_clearance']:.3f} mm.",
        f'name = "random_{s["seed"]}"',
        'units = "mm"',
        "",
        "[robot]",
        f'urdf = "{URDF}"',
        'ee_frame = "tool"',
        f"start = {_vec(START_DEG)}",
        "locked = {}",
    ]
    for k, c in enumerate(s["cylinders"]):
        lines += [
            "",
            "[[obstacles]]",
            f"# on tour edge {c.edge[0]}-{c.edge[1]} at t = {c.t:.3f}",
            f'name = "cylinder {k}"',
            'type = "cylinder"',
            f"center = {_vec(c.center)}",
            f"radius = {_fmt(c.radius)}",
            f"z = [0, {_fmt(c.height)}]",
        ]
    lines += ["", "[targets]", "points = ["]
    lines += [f"    {_vec(p)}," for p in s["targets"]]
    lines += ["]", "# A whole-arm configuration >= 3 mm clear of every cylinder, per target (deg):"]
    for k, (q, c) in enumerate(zip(s["configs"], s["clearances"], strict=True)):
        lines.append(f"# target {k}: q = {_vec(np.round(q, 4))}, clearance {c:.3f} mm")
    lines += [
        "",
        "[tour]",
        "closed = true",
        "first = 0",
        "",
        "[collision]",
        "margin = 0",
        "link_margin = 1",
        "",
    ]
    return "\n".join(lines)


def generate_scene(seed: int, out_dir: Path) -> Path:
    """Write ``random_<seed>.toml`` into ``out_dir`` and return its path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"random_{seed}.toml"
    path.write_text(scene_text(build_scene(seed)))
    return path
