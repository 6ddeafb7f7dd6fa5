"""Helpers shared by the sub-commands: loading a robot or a scene, printing JSON and tables."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.errors import InputError
from swarmplan.robot import Robot
from swarmplan.scene import Scene, load_scene
from swarmplan.scene.fields import read_toml
from swarmplan.scene.units import METRES_PER_UNIT


@dataclass(frozen=True)
class RobotSource:
    """A robot named on the command line, with the scene it came from (if any) and its unit."""

    robot: Robot
    scene: Scene | None
    unit: str

    @property
    def scale(self) -> float:
        """Metres per output unit."""
        return METRES_PER_UNIT[self.unit]


def load_robot_source(spec: str, frame: str | None = None) -> RobotSource:
    """Load a robot from a URDF path, a DH table, a scene file, or an example-robot-data name.

    A ``.toml`` file is a scene when it has a ``[robot]`` table, otherwise a DH table.
    Output lengths are in the scene's unit for a scene, the DH file's unit for a DH table, mm
    otherwise.
    """
    path = Path(spec)
    if spec.endswith(".toml"):
        table = read_toml(path, InputError)
        if "robot" in table:
            scene = load_scene(path)
            return RobotSource(scene.robot, scene, scene.units)
        unit = table.get("units", "mm") if isinstance(table.get("units"), str) else "mm"
        robot = Robot.from_dh(path)
        robot.require_moving_joints()
        return RobotSource(robot, None, unit if unit in METRES_PER_UNIT else "mm")
    robot = Robot.load(spec)
    robot.require_moving_joints()
    return RobotSource(robot, None, "mm")


def print_json(obj: Any) -> None:
    """Write ``obj`` as JSON to stdout (numpy values converted)."""

    def default(value: Any) -> Any:
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, np.generic):
            return value.item()
        if isinstance(value, Path):
            return str(value)
        raise TypeError(f"not JSON serialisable: {type(value).__name__}")

    json.dump(obj, sys.stdout, indent=2, default=default)
    sys.stdout.write("\n")


def seed_arg(text: str) -> int:
    """The argparse type of every ``--seed``: a non-negative integer.

    Raises:
        InputError: Anything else, as one line naming ``--seed`` (exit 2).
    """
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"expected a non-negative integer, got {text!r}", field="--seed") from None
    if value < 0:
        raise InputError(f"expected a non-negative integer, got {value}", field="--seed")
    return value
