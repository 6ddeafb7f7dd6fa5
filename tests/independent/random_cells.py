"""Random work cells for the stock arms (UR5, Panda): a table, a post and a block at random
places, and targets that a whole-arm configuration reaches clear.

A cell (seeded, ``numpy.random.default_rng(seed)``, metres): the 0.6 × 1.0 m table top at z = 0
in front of the base; a post (radius 4 cm, 15–35 cm tall) and a block (8 × 12 cm, 5–20 cm tall)
standing at random places on it. Each target is the end-effector point of a uniformly random
configuration inside the joint limits whose every link keeps ``CLEAR_M`` from every obstacle
and touches no other link (this package's FK and coal: :class:`ArmWorld`), within the box
``TARGET_BOX`` above the table, ``TARGET_GAP_M`` from every obstacle and ``TARGET_SPACING_M``
from every other target. That configuration is written as a comment beside the target. The
start is the arm's usual home pose; a cell whose start is not ``CLEAR_M`` clear is drawn again.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .robot_model import Kinematics
from .robots import load_robot
from .scene_file import read_scene
from .shapes import signed_distance_to
from .world import ArmWorld

CLEAR_M = 0.02  # the configuration found for each target keeps this from every obstacle
TARGET_GAP_M = 0.03  # every target keeps this from every obstacle
TARGET_SPACING_M = 0.08
TARGET_BOX = ((0.25, 0.75), (-0.45, 0.45), (0.05, 0.5))  # x, y, z ranges [m]

ARMS = {
    "ur5": {
        "robot": (
            'example_robot_data = "ur5"\nee_frame = "tool0"\nstart = [0, -90, 90, -90, -90, 0]\n'
        ),
        "moving": [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        ],
        "held": {},
        "start_deg": [0, -90, 90, -90, -90, 0],
    },
    "panda": {
        "robot": (
            'example_robot_data = "panda"\nee_frame = "panda_hand_tcp"\n'
            "start = [0, -45, 0, -135, 0, 90, 45]\n"
            "locked = { panda_finger_joint1 = 0.02, panda_finger_joint2 = 0.02 }\n"
        ),
        "moving": [f"panda_joint{i}" for i in range(1, 8)],
        "held": {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02},
        "start_deg": [0, -45, 0, -135, 0, 90, 45],
    },
}


def _obstacles_text(rng: np.random.Generator) -> str:
    px, py = rng.uniform(0.35, 0.65), rng.uniform(-0.3, 0.3)
    post_height = rng.uniform(0.15, 0.35)
    bx, by = rng.uniform(0.35, 0.65), rng.uniform(-0.35, 0.35)
    block_height = rng.uniform(0.05, 0.2)
    return f"""
[[obstacles]]
name = "table"
type = "box"
center = [0.5, 0.0, -0.05]
size = [0.6, 1.0, 0.1]

[[obstacles]]
name = "post"
type = "cylinder"
center = [{px:.4f}, {py:.4f}]
radius = 0.04
z = [0.0, {post_height:.4f}]

[[obstacles]]
name = "block"
type = "box"
center = [{bx:.4f}, {by:.4f}, {block_height / 2:.4f}]
size = [0.08, 0.12, {block_height:.4f}]
"""


def _clearance_to_obstacles(points: np.ndarray, obstacles) -> np.ndarray:
    """Smallest signed distance from each point to the obstacles [m]."""
    d = np.full(len(points), np.inf)
    for o in obstacles:
        shape = {"radius": o.radius, "length": o.length}
        if o.kind == "box":
            shape = {"size": o.size}
        d = np.minimum(d, signed_distance_to(points, o.kind, o.pose, **shape))
    return d


def generate_cell(arm: str, seed: int, out_dir: Path, n_targets: int = 10) -> Path:
    """Write ``<arm>_cell_<seed>.toml`` into ``out_dir`` and return its path."""
    spec = ARMS[arm]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    head = f'name = "{arm}_cell_{seed}"\nunits = "m"\n\n[robot]\n{spec["robot"]}'
    path = out_dir / f"{arm}_cell_{seed}.toml"
    while True:
        obstacles = _obstacles_text(rng)
        path.write_text(head + obstacles + "\n[targets]\npoints = [[0.5, 0.0, 0.5]]\n")
        scene = read_scene(path)
        kin = Kinematics(load_robot(scene.robot, path.parent), spec["moving"], spec["held"])
        world = ArmWorld(kin, scene.obstacles)
        start = np.deg2rad(spec["start_deg"])[None]
        if world.configs_clear(start, CLEAR_M)[0]:
            break
    box_low, box_high = np.array(TARGET_BOX).T
    found: list[tuple[np.ndarray, np.ndarray]] = []
    while len(found) < n_targets:
        Q = rng.uniform(kin.lower, kin.upper, (256, len(kin.moving)))
        points = kin.frame_position(Q, scene.ee_frame)
        inside = np.all((points > box_low) & (points < box_high), axis=1)
        inside &= _clearance_to_obstacles(points, scene.obstacles) > TARGET_GAP_M
        idx = np.flatnonzero(inside)
        if len(idx) == 0:
            continue
        clear = world.configs_clear(Q[idx], CLEAR_M)
        for k in idx[clear]:
            far = all(np.linalg.norm(points[k] - x) >= TARGET_SPACING_M for x, _ in found)
            if far and len(found) < n_targets:
                found.append((points[k], Q[k]))
    rows = []
    for x, q in found:
        q_deg = ", ".join(f"{v:.3f}" for v in np.rad2deg(q))
        rows.append(f"    [{x[0]:.5f}, {x[1]:.5f}, {x[2]:.5f}],  # q = [{q_deg}] deg")
    targets = "\n[targets]\npoints = [\n" + "\n".join(rows) + "\n]\n"
    rest = "\n[tour]\nclosed = true\nfirst = 0\n\n[collision]\nmargin = 0.01\nlink_margin = 0.01\n"
    path.write_text(head + obstacles + targets + rest)
    return path
