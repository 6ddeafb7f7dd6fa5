"""A scene TOML read with tomllib into plain data in SI units (metres, radians).

docs/scenes.md's schema: ``units``; ``[robot]`` (``urdf`` | ``example_robot_data`` | ``dh``,
``ee_frame``, ``start``, ``locked``); ``[[obstacles]]`` of type cylinder (vertical: ``center``
x, y and ``z`` = [bottom, top]), box (``center``, ``size``, ``rpy_deg``: Rz·Ry·Rx), sphere
(``center``, ``radius``) or mesh (``file``, ``scale``, ``position``, ``rpy_deg``);
``[targets] points``; ``[tour] closed, first``; ``[collision] margin, link_margin``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from .robots import METRES_PER_UNIT
from .transforms import make_transform, rpy_matrix


@dataclass(frozen=True)
class Obstacle:
    """An obstacle in world coordinates [m]; ``pose`` places its local frame."""

    name: str
    kind: str  # cylinder (local z axis, centred) | box (centred) | sphere | mesh
    pose: np.ndarray  # 4x4
    radius: float = 0.0
    length: float = 0.0
    size: np.ndarray | None = None
    vertices: np.ndarray | None = None  # mesh, local frame [m]
    faces: np.ndarray | None = None


@dataclass(frozen=True)
class SceneSpec:
    path: Path
    name: str
    unit: str
    scale: float  # metres per scene unit
    robot: dict  # the raw [robot] table
    ee_frame: str
    start: list[float]  # raw (deg / scene unit)
    locked: dict[str, float]  # raw (deg / scene unit)
    obstacles: list[Obstacle]
    targets: np.ndarray  # (n, 3) in scene units
    closed: bool
    first: int
    margin: float  # scene units
    link_margin: float  # scene units


def obstacle_from_item(i: int, item: dict, s: float, base: Path) -> Obstacle:
    """One ``[[obstacles]]`` table (scene units ``s`` m each) as an :class:`Obstacle`."""
    name = item.get("name", f"obstacles[{i}]")
    kind = item["type"]
    if kind == "cylinder":
        (x, y), (z0, z1) = item["center"], item["z"]
        pose = make_transform(None, np.array([x, y, (z0 + z1) / 2]) * s)
        return Obstacle(name, kind, pose, radius=item["radius"] * s, length=(z1 - z0) * s)
    if kind == "box":
        R = rpy_matrix(np.deg2rad(item.get("rpy_deg", [0, 0, 0])))
        pose = make_transform(R, np.asarray(item["center"], float) * s)
        return Obstacle(name, kind, pose, size=np.asarray(item["size"], float) * s)
    if kind == "sphere":
        pose = make_transform(None, np.asarray(item["center"], float) * s)
        return Obstacle(name, kind, pose, radius=item["radius"] * s)
    if kind == "mesh":
        path = Path(item["file"])
        path = path if path.is_absolute() else base / path
        mesh = trimesh.load(str(path), force="mesh")
        R = rpy_matrix(np.deg2rad(item.get("rpy_deg", [0, 0, 0])))
        pose = make_transform(R, np.asarray(item.get("position", [0, 0, 0]), float) * s)
        vertices = np.asarray(mesh.vertices, float) * item.get("scale", 1.0) * s
        return Obstacle(name, kind, pose, vertices=vertices, faces=np.asarray(mesh.faces))
    raise ValueError(f"obstacles[{i}]: unknown type {kind!r}")


def read_scene(path: str | Path) -> SceneSpec:
    path = Path(path).resolve()
    raw = tomllib.loads(path.read_text())
    unit = raw["units"]
    s = METRES_PER_UNIT[unit]
    robot = raw["robot"]
    obstacles = [
        obstacle_from_item(i, o, s, path.parent) for i, o in enumerate(raw.get("obstacles", []))
    ]
    tour = raw.get("tour", {})
    collision = raw.get("collision", {})
    return SceneSpec(
        path=path,
        name=raw.get("name", path.stem),
        unit=unit,
        scale=s,
        robot=robot,
        ee_frame=robot.get("ee_frame", ""),
        start=list(robot.get("start", [])),
        locked=dict(robot.get("locked", {})),
        obstacles=obstacles,
        targets=np.asarray(raw["targets"]["points"], dtype=float),
        closed=bool(tour.get("closed", True)),
        first=int(tour.get("first", 0)),
        margin=float(collision.get("margin", 0.0)),
        link_margin=float(collision.get("link_margin", 0.0)),
    )
