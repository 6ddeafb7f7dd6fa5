"""Obstacle shapes of a scene in SI units (plain data; coal objects come from `obstacles`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder (axis along world z).

    Attributes:
        name: Label used in messages (``obstacles[i]`` unless the scene names it).
        center: Axis position (x, y) [m].
        radius: Radius [m].
        z_min: Bottom of the cylinder [m].
        z_max: Top of the cylinder [m].
    """

    name: str
    center: np.ndarray
    radius: float
    z_min: float
    z_max: float


@dataclass(frozen=True)
class Box:
    """An oriented box.

    Attributes:
        name: Label used in messages.
        center: Centre [m].
        size: Full edge lengths along its local x, y, z [m].
        rpy: Roll, pitch, yaw of its local axes [rad].
    """

    name: str
    center: np.ndarray
    size: np.ndarray
    rpy: np.ndarray


@dataclass(frozen=True)
class Sphere:
    """A sphere.

    Attributes:
        name: Label used in messages.
        center: Centre [m].
        radius: Radius [m].
    """

    name: str
    center: np.ndarray
    radius: float


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh read from a file (any format trimesh reads).

    Attributes:
        name: Label used in messages.
        file: Mesh file path.
        scale: Metres per mesh-file unit (the scene's unit times the scene's ``scale``).
        position: Translation of the mesh origin [m].
        rpy: Roll, pitch, yaw of the mesh axes [rad].
    """

    name: str
    file: Path
    scale: float
    position: np.ndarray
    rpy: np.ndarray


Obstacle = Cylinder | Box | Sphere | Mesh
"""Any obstacle shape."""
