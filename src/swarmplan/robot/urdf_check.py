"""What a URDF must be before Pinocchio reads it, and urdfdom's C++ messages kept off stderr.

Pinocchio loads some URDFs silently wrong: a ``<mimic>`` joint becomes an independent joint,
and a revolute joint whose axis is ``0 0 0`` has no motion at all. :func:`inspect_urdf` reads the
XML first (file size and type checked, like scene files) and reports what the robot layer must
refuse. urdfdom, under Pinocchio, prints its parse errors straight to the process's stderr (file
descriptor 2, out of Python's reach); :func:`captured_stderr` redirects that descriptor around a
parse so that the command line can keep its one line, and hands back what was printed.
"""

from __future__ import annotations

import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swarmplan.errors import RobotError
from swarmplan.io.files import read_file_bytes

MAX_URDF_BYTES = 50 * 2**20
"""Largest URDF file read [bytes] (50 MiB)."""
MOVING_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfFacts:
    """What :func:`inspect_urdf` found.

    Attributes:
        mimic: Joint name → the joint it mimics (``<mimic joint=...>``).
        joints: Names of the joints that move (revolute, continuous, prismatic).
    """

    mimic: dict[str, str] = field(default_factory=dict)
    joints: tuple[str, ...] = ()


def inspect_text(text: bytes | str, file: str) -> UrdfFacts:
    """Check URDF XML text; see :func:`inspect_urdf`."""
    if not text.strip():
        raise RobotError("the URDF file is empty", file=file)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotError(f"not a URDF: the file is not valid XML ({exc})", file=file) from None
    except RecursionError:
        raise RobotError("not a URDF: XML nested too deeply", file=file) from None
    if root.tag != "robot":
        raise RobotError(
            f"not a URDF: the root element is <{root.tag}>, a URDF's is <robot>", file=file
        )
    _check_numbers(root, file)
    mimic, moving = {}, []
    for joint in root.iter("joint"):
        name = joint.get("name", "?")
        kind = joint.get("type", "")
        if kind not in MOVING_TYPES:
            continue
        moving.append(name)
        axis = joint.find("axis")
        if axis is not None and axis.get("xyz") is not None:
            xyz = np.array(_numbers(axis.get("xyz", "")))
            if xyz.shape != (3,) or not np.all(np.isfinite(xyz)):
                raise RobotError(
                    f"joint {name!r}: axis xyz={axis.get('xyz')!r} is not 3 numbers", file=file
                )
            if np.linalg.norm(xyz) < 1e-12:
                raise RobotError(
                    f"joint {name!r} ({kind}) has axis 0 0 0, so it cannot move; give its "
                    'axis (e.g. xyz="0 0 1") or make it fixed',
                    file=file,
                )
        element = joint.find("mimic")
        if element is not None:
            mimic[name] = element.get("joint", "?")
    return UrdfFacts(mimic, tuple(moving))


NUMBER_ATTRIBUTES = {
    "origin": (("xyz", 3), ("rpy", 3)),
    "box": (("size", 3),),
    "cylinder": (("radius", 1), ("length", 1)),
    "sphere": (("radius", 1),),
    "capsule": (("radius", 1), ("length", 1)),
    "mesh": (("scale", 3),),
}
"""Element → (attribute, count) of the numbers placements and shapes are made of."""


def _numbers(text: str) -> list[float]:
    """The numbers of a space-separated attribute, or ``[]`` when one is not a number."""
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        return []


def _check_numbers(root: ET.Element, file: str) -> None:
    """Refuse a placement or shape size that is not finite numbers (NaN, inf, text).

    A collision origin of NaN would place a link nowhere, and no check would ever see it.
    """
    for owner in (*root.iter("link"), *root.iter("joint")):
        for element in owner.iter():
            for attribute, count in NUMBER_ATTRIBUTES.get(element.tag, ()):
                text = element.get(attribute)
                if text is None:
                    continue
                values = _numbers(text)
                if len(values) != count or not all(np.isfinite(values)):
                    plural = "s" if count > 1 else ""
                    raise RobotError(
                        f"{owner.tag} {owner.get('name', '?')!r}: <{element.tag} "
                        f"{attribute}={text!r}> is not {count} finite number{plural}",
                        file=file,
                    )


def inspect_urdf(path: str | Path) -> UrdfFacts:
    """Read a URDF's XML and refuse what Pinocchio would load wrong.

    Raises:
        RobotError: An empty file, not XML, not a ``<robot>``, a moving joint with a zero
            axis; one line naming the file.
    """
    data = read_file_bytes(Path(path), RobotError, MAX_URDF_BYTES, "a URDF file")
    return inspect_text(data, str(path))


def check_mimic(facts: UrdfFacts, moving: list[str], file: str | None) -> None:
    """Refuse a ``<mimic>`` joint that is among the ``moving`` joints of the reduced model.

    Mimic joints that do not move the end effector (Panda's second finger) are locked with the
    rest and are harmless; one that moves it would be solved as an independent joint.
    """
    for name in moving:
        if name in facts.mimic:
            raise RobotError(
                f"joint {name!r} mimics joint {facts.mimic[name]!r} (<mimic>), which swarmplan "
                "does not model: lock it in [robot] locked, or make it fixed in the URDF",
                file=file,
            )


def urdfdom_message(lines: list[str]) -> str:
    """The first error urdfdom printed, without its C++ source location, or ``""``."""
    for line in lines:
        text = line.strip()
        if text.startswith("Error:"):
            return text.removeprefix("Error:").strip()
    for line in lines:
        if line.strip() and not line.strip().startswith("at line"):
            return line.strip()
    return ""


@contextmanager
def captured_stderr() -> Iterator[list[str]]:
    """Redirect file descriptor 2 to a temporary file for the block; yield its lines after.

    What C++ code under Pinocchio prints to stderr is collected instead of reaching the
    terminal; the list is filled when the block ends. Without a usable descriptor 2 the block
    runs uncaptured.
    """
    lines: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:
        yield lines
        return
    with tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines.extend(tmp.read().decode("utf-8", errors="replace").splitlines())
