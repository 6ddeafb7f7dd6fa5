"""Helpers shared by the sub-commands: loading a robot, checking options, writing JSON."""

from __future__ import annotations

import math
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swarmplan.errors import InputError
from swarmplan.io import strict_json
from swarmplan.io.fields import read_toml
from swarmplan.io.units import METRES_PER_UNIT
from swarmplan.robot import Robot
from swarmplan.scene import Scene, load_scene
from swarmplan.scene.limits import SizeLimit, check_size, order_limits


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


def json_text(obj: Any) -> str:
    """``obj`` as the commands print and save it: strict JSON, indented by 2, one final newline.

    numpy values are converted and non-finite numbers become ``null``.
    """
    return strict_json.dumps(obj, indent=2) + "\n"


def print_json(obj: Any) -> None:
    """Write ``obj`` to stdout as :func:`json_text`."""
    sys.stdout.write(json_text(obj))


def default_out_dir(scene: Scene) -> Path:
    """``out/<name>``: the scene's name made safe as one folder name (else the file's stem).

    Only letters, digits, ``.``, ``_`` and ``-`` are kept, so a name such as ``../../x`` or
    ``/etc`` can never lead outside ``out/``.
    """

    def safe(text: str) -> str:
        return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._-")[:100]

    return Path("out") / (safe(scene.name) or safe(Path(scene.path).stem) or "scene")


def finite_float(
    option: str, *, minimum: float | None = None, positive: bool = False
) -> Callable[[str], float]:
    """An argparse type: a finite number (``inf`` and ``nan`` refused), optionally bounded.

    Args:
        option: The option's name for the message, e.g. ``--fps``.
        minimum: Smallest value accepted.
        positive: Require a value > 0.
    """

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"expected a number, got {text!r}", field=option) from None
        if not math.isfinite(value):
            raise InputError(f"expected a finite number, got {text!r}", field=option)
        if positive and value <= 0:
            raise InputError(f"expected a positive number, got {value:g}", field=option)
        if minimum is not None and value < minimum:
            raise InputError(f"expected a number >= {minimum:g}, got {value:g}", field=option)
        return value

    return parse


def size_arg(option: str, limit: SizeLimit, minimum: int = 1) -> Callable[[str], int]:
    """An argparse type: an integer of at least ``minimum`` within ``limit``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise InputError(f"expected an integer, got {text!r}", field=option) from None
        if value < minimum:
            raise InputError(f"expected at least {minimum}, got {value}", field=option)
        return check_size(value, limit, field=option)

    return parse


def require_positive(value: float, option: str) -> None:
    """Refuse an option's number unless it is > 0 (``nan`` too).

    Raises:
        InputError: One line naming ``option`` (exit 2).
    """
    if not value > 0:
        raise InputError(f"expected a positive number, got {value:g}", field=option)


def require_positive_counts(args: Any, names: tuple[str, ...]) -> None:
    """Refuse a given count option below 1; ``names`` are attributes of ``args``, checked in order.

    Raises:
        InputError: The first one below 1, named as ``--name`` (exit 2).
    """
    for name in names:
        value = getattr(args, name)
        if value is not None and value < 1:
            raise InputError(f"expected a positive integer, got {value}", field=f"--{name}")


def check_order_sizes(args: Any, names: tuple[str, ...], n_targets: int) -> dict[str, SizeLimit]:
    """Check the given ``[order]`` size options against their memory bounds for ``n_targets``.

    Args:
        args: The parsed options (an option left out is ``None`` and not checked).
        names: Option attributes among ``groups``, ``ants`` and ``iterations``, checked in order.
        n_targets: Targets of the scene.

    Returns:
        The bounds, :func:`~swarmplan.scene.limits.order_limits` of ``n_targets``.

    Raises:
        InputError: The first option beyond its bound, named as ``--name`` (exit 2).
    """
    limits = order_limits(n_targets)
    for name in names:
        value = getattr(args, name)
        if value is not None:
            check_size(value, limits[name], field=f"--{name}")
    return limits


def seed_arg(text: str) -> int:
    """The argparse type of every ``--seed``: a non-negative integer.

    Raises:
        InputError: Anything else, as one line naming ``--seed`` (exit 2).
    """
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"expected a non-negative integer, got {text!r}", field="--seed") from None
    if not 0 <= value <= 2**63 - 1:
        raise InputError(f"expected an integer in [0, 2**63 - 1], got {text}", field="--seed")
    return value


def available_cores() -> int:
    """The cores this process may run on (the default number of worker processes)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def serve_until_interrupt(viewer: Any) -> None:
    """Say on stderr that ``viewer`` is served, then block until Ctrl+C (or its server ends)."""
    print("serving the viewer; press Ctrl+C to stop", file=sys.stderr, flush=True)
    viewer.wait_for_interrupt()
