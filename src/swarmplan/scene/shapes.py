"""Obstacle shapes of a scene in SI units, their world placement, and mesh loading.

Conventions (the collision checks and the viewer both build from these, so they agree):

- A scene cylinder stands vertically from ``z_min`` to ``z_max``; its placement is the axis point
  at mid-height (coal's and three.js' cylinders are centred on their origin).
- A box of full edge lengths ``size`` is centred at ``center``, turned by ``rpy`` (URDF
  convention ``R = Rz(yaw) Ry(pitch) Rx(roll)``).
- A mesh is read with trimesh and scaled to metres in its own frame, then placed at
  ``position``/``rpy``.

A loaded scene's shapes are in metres. Given to :meth:`swarmplan.scene.Scene.build`, the same
classes take their lengths in the unit the scene is built in (``units="mm"``: millimetres).
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from swarmplan.errors import InputError, SceneError
from swarmplan.geometry import homogeneous, rotation_from_rpy
from swarmplan.io.files import read_file_bytes
from swarmplan.io.interrupts import import_guarded

if TYPE_CHECKING:
    import trimesh

MAX_MESH_BYTES = 64 * 2**20
"""Largest mesh obstacle file read [bytes] (64 MiB: a binary STL of 1.4 million triangles)."""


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
        rpy: Roll, pitch, yaw of its local axes [rad] (default: axis-aligned).
    """

    name: str
    center: np.ndarray
    size: np.ndarray
    rpy: np.ndarray = field(default_factory=lambda: np.zeros(3))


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
        scale: Metres per mesh-file unit (the scene's unit times the scene's ``scale``; for
            :meth:`~swarmplan.scene.Scene.build`, scene units per mesh-file unit, default 1).
        position: Translation of the mesh origin [m] (default: the world origin).
        rpy: Roll, pitch, yaw of the mesh axes [rad] (default: the world's axes).
    """

    name: str
    file: Path
    scale: float = 1.0
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rpy: np.ndarray = field(default_factory=lambda: np.zeros(3))


Obstacle = Cylinder | Box | Sphere | Mesh
"""Any obstacle shape."""


def obstacle_transform(shape: Obstacle) -> np.ndarray:
    """World placement of the obstacle's geometry origin as a 4x4 homogeneous matrix [m].

    Cylinder: axis point at mid-height; box and sphere: centre; mesh: the mesh file's origin.
    """
    if isinstance(shape, Cylinder):
        centre = [shape.center[0], shape.center[1], 0.5 * (shape.z_min + shape.z_max)]
        return homogeneous(translation=centre)
    if isinstance(shape, Box):
        return homogeneous(rotation_from_rpy(shape.rpy), shape.center)
    if isinstance(shape, Sphere):
        return homogeneous(translation=shape.center)
    if isinstance(shape, Mesh):
        return homogeneous(rotation_from_rpy(shape.rpy), shape.position)
    raise TypeError(f"unknown obstacle shape {type(shape).__name__}")  # pragma: no cover


def load_mesh(shape: Mesh, index: int, scene_file: str | Path | None = None) -> trimesh.Trimesh:
    """Read a mesh obstacle's file into a trimesh in metres (its own frame, not yet placed).

    Raises:
        SceneError: If the file cannot be read as a triangle mesh (field ``obstacles[i].file``).
    """
    trimesh = import_guarded("trimesh")  # on first use: its import guards catch Ctrl-C
    where = {"file": str(scene_file) if scene_file else None, "field": f"obstacles[{index}].file"}
    try:  # a regular file of bounded size (a FIFO would block trimesh, a huge file fill memory)
        data = read_file_bytes(Path(shape.file), InputError, MAX_MESH_BYTES, "a mesh file")
    except InputError as exc:
        raise SceneError(f"mesh {shape.file} {exc.message}", **where) from None
    try:
        suffix = Path(shape.file).suffix.lower().lstrip(".")
        mesh = trimesh.load(io.BytesIO(data), file_type=suffix, force="mesh")
    except Exception as exc:  # trimesh raises many types (ValueError, NotImplementedError, ...)
        raise SceneError(f"cannot read {shape.file} as a mesh: {exc}", **where) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise SceneError(
            f"{shape.file} is not a triangle mesh (no faces found); give an STL, OBJ, PLY, "
            "OFF or GLB file",
            **where,
        )
    mesh = mesh.copy()
    mesh.apply_scale(shape.scale)
    return mesh
