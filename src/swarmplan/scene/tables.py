"""Python values → the tables a scene file would hold, for :meth:`~swarmplan.scene.Scene.build`.

``Scene.build`` makes a scene without a file: this module writes its
arguments as the TOML table :func:`~swarmplan.scene.load_scene` would read (lengths in the
scene's unit, angles in degrees), and the loader then validates and converts that table with
the very code that reads files. Nothing here checks a value; it only changes its form (numpy
arrays to lists, radians to degrees, SI settings to the scene's unit), so a bad value reaches
the loader's checks and is reported there, naming its field.

Settings sections may be given as a settings object
(:class:`~swarmplan.scene.task_sections.CollisionSettings`, …: SI units, as a loaded scene holds
them) or as a mapping of the file's keys (the scene's unit and degrees, as in the file).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.errors import SceneError
from swarmplan.io.units import METRES_PER_UNIT
from swarmplan.robot import Robot
from swarmplan.scene.plan_section import PlanSettings
from swarmplan.scene.shapes import Box, Cylinder, Mesh, Obstacle, Sphere
from swarmplan.scene.solver_sections import IKSettings, OrderSettings
from swarmplan.scene.task_sections import CollisionSettings, TourSettings

BUILD_FILE = "<Scene.build>"
"""What messages and :attr:`Scene.path <swarmplan.scene.Scene.path>` name for a built scene."""

SECTIONS: dict[str, type] = {
    "tour": TourSettings,
    "collision": CollisionSettings,
    "order": OrderSettings,
    "ik": IKSettings,
    "plan": PlanSettings,
}
"""The settings sections :meth:`~swarmplan.scene.Scene.build` takes, and their classes."""

LENGTH_KEYS = {
    "collision": ("margin", "link_margin"),
    "plan": ("line_tolerance", "spacing"),
    "ik": ("tolerance",),
}
"""Settings fields that are lengths: metres in the object, the scene's unit in the file."""
DEGREE_KEYS = {"plan": ("timing_deviation",)}
"""Settings fields that are angles: radians in the object, degrees in the file."""


def plain(value: Any) -> Any:
    """``value`` in TOML's types: numpy arrays and tuples as lists, numpy scalars as numbers."""
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    return value


def robot_table(robot: Robot | str | Path) -> tuple[dict[str, Any], Robot | None]:
    """The ``[robot]`` source keys of ``robot``, and the robot itself when it is already built.

    A :class:`~swarmplan.robot.Robot` is used as it is; a string or path names its source like
    :meth:`Robot.load <swarmplan.robot.Robot.load>`: a ``.urdf`` file, a DH table (``.toml``) or
    an example-robot-data name (``"ur5"``, ``"panda"``). A relative path is taken from the
    current directory.
    """
    if isinstance(robot, Robot):
        return {}, robot
    if isinstance(robot, (str, Path)):
        text = str(robot)
        if text.endswith(".toml"):
            return {"dh": text}, None
        if isinstance(robot, Path) or text.endswith(".urdf"):
            return {"urdf": text}, None
        return {"example_robot_data": text}, None
    raise SceneError(
        "expected a Robot, an example-robot-data name (e.g. 'ur5') or a URDF or DH table "
        f"path, got {type(robot).__name__}",
        file=BUILD_FILE,
        field="robot",
    )


def obstacle_table(shape: Obstacle, index: int) -> dict[str, Any]:
    """One ``[[obstacles]]`` table of a shape whose lengths are in the scene's unit."""
    if isinstance(shape, Cylinder):
        table = {
            "type": "cylinder",
            "center": shape.center,
            "radius": shape.radius,
            "z": [shape.z_min, shape.z_max],
        }
    elif isinstance(shape, Box):
        rpy_deg = _deg(shape.rpy)
        table = {"type": "box", "center": shape.center, "size": shape.size, "rpy_deg": rpy_deg}
    elif isinstance(shape, Sphere):
        table = {"type": "sphere", "center": shape.center, "radius": shape.radius}
    elif isinstance(shape, Mesh):
        table = {
            "type": "mesh",
            "file": shape.file,
            "scale": shape.scale,
            "position": shape.position,
            "rpy_deg": _deg(shape.rpy),
        }
    else:
        raise SceneError(
            f"expected a Box, Cylinder, Sphere or Mesh, got {type(shape).__name__}",
            file=BUILD_FILE,
            field=f"obstacles[{index}]",
        )
    if shape.name:
        table["name"] = shape.name
    return plain(table)


def _deg(rpy: Any) -> Any:
    """Radians → degrees, leaving a value that is not numbers for the loader to report."""
    try:
        return np.rad2deg(np.asarray(rpy, dtype=float))
    except (TypeError, ValueError):
        return rpy


def section_table(name: str, value: Any, units: str) -> dict[str, Any]:
    """The ``[name]`` table of a settings object (SI) or a mapping of the file's keys.

    Args:
        name: The section: ``tour``, ``collision``, ``order``, ``ik`` or ``plan``.
        value: Its settings object, or a mapping of the keys a scene file gives it.
        units: The scene's length unit (an unknown one is the loader's to report).
    """
    if isinstance(value, Mapping):
        return plain(value)
    expected = SECTIONS[name]
    if not isinstance(value, expected):
        raise SceneError(
            f"expected a {expected.__name__} or a mapping of [{name}] keys, "
            f"got {type(value).__name__}",
            file=BUILD_FILE,
            field=name,
        )
    scale = METRES_PER_UNIT.get(units, 1.0)
    table: dict[str, Any] = {}
    for item in fields(value) if is_dataclass(value) else ():
        v = getattr(value, item.name)
        if v is None:  # "not given": the preset's or the default
            continue
        number = isinstance(v, (int, float)) and not isinstance(v, bool)
        if number and item.name in LENGTH_KEYS.get(name, ()):
            v = v / scale
        elif number and item.name in DEGREE_KEYS.get(name, ()):
            v = math.degrees(v)
        table[item.name] = v
    return plain(table)


def scene_table(
    *,
    robot: dict[str, Any],
    obstacles: Iterable[Obstacle],
    targets: Any,
    units: str,
    name: str,
    sections: Mapping[str, Any],
) -> dict[str, Any]:
    """The whole scene table: the ``[robot]`` table as given, the rest from Python values."""
    table: dict[str, Any] = {
        "name": name,
        "units": units,
        "robot": plain(robot),
        "obstacles": [obstacle_table(shape, i) for i, shape in enumerate(obstacles)],
        "targets": {"points": plain(targets)},
    }
    for key, value in sections.items():
        if value is not None:
            table[key] = section_table(key, value, units)
    return table
