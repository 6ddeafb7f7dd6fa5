"""meshcat geometry for scene obstacles, and text sprites for target numbers.

meshcat (three.js) cylinders run along their local **y** axis; the scene's cylinders stand
along world z, so their transform turns local y onto z (a +90° rotation about x).
"""

from __future__ import annotations

from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

from swarmplan.errors import SceneError
from swarmplan.obstacle_shapes import Box, Cylinder, Mesh, Obstacle, Sphere

_Y_TO_Z = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
"""Rotation taking three.js' cylinder axis (local y) to world z: R e_y = e_z."""


@dataclass(frozen=True)
class ShapeGeometry:
    """An obstacle as meshcat geometry in its own frame, and that frame's pose in the world.

    Attributes:
        geometry: The meshcat geometry (sizes [m]).
        transform: 4×4 homogeneous pose of the geometry frame in the world [m].
    """

    geometry: mg.Geometry
    transform: np.ndarray


def _pose(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def _rpy(rpy: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw [rad] → rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's rule)."""
    return pin.rpy.rpyToMatrix(*map(float, rpy))


def obstacle_geometry(obstacle: Obstacle) -> ShapeGeometry:
    """The meshcat geometry and world pose of one obstacle.

    Raises:
        SceneError: If a mesh file cannot be read.
    """
    if isinstance(obstacle, Cylinder):
        height = float(obstacle.z_max - obstacle.z_min)
        center = [*np.asarray(obstacle.center, float)[:2], 0.5 * (obstacle.z_min + obstacle.z_max)]
        return ShapeGeometry(mg.Cylinder(height, float(obstacle.radius)), _pose(_Y_TO_Z, center))
    if isinstance(obstacle, Box):
        size = [float(v) for v in obstacle.size]
        return ShapeGeometry(mg.Box(size), _pose(_rpy(obstacle.rpy), obstacle.center))
    if isinstance(obstacle, Sphere):
        return ShapeGeometry(mg.Sphere(float(obstacle.radius)), _pose(np.eye(3), obstacle.center))
    if isinstance(obstacle, Mesh):
        import trimesh

        try:
            mesh = trimesh.load(str(obstacle.file), force="mesh")
        except Exception as exc:  # trimesh raises many kinds
            raise SceneError(f"cannot read mesh: {exc}", file=str(obstacle.file)) from None
        vertices = np.asarray(mesh.vertices, dtype=float) * obstacle.scale
        faces = np.asarray(mesh.faces, dtype=np.uint32)
        geometry = mg.TriangularMeshGeometry(vertices, faces)
        return ShapeGeometry(geometry, _pose(_rpy(obstacle.rpy), obstacle.position))
    raise TypeError(f"not an obstacle shape: {type(obstacle).__name__}")


class TextTexture(mg.Texture):
    """A texture with text drawn on a 256×256 canvas by the meshcat viewer (its ``_text`` type).

    meshcat-python 0.3.2 lacks this class; the bundled viewer (``main.min.js``) understands it.
    """

    def __init__(self, text: str, font_size: int = 160, font_face: str = "sans-serif") -> None:
        super().__init__()
        self.text = text
        self.font_size = font_size
        self.font_face = font_face

    def lower(self, object_data: dict) -> dict:
        """The texture as the viewer's JSON."""
        return {
            "uuid": self.uuid,
            "type": "_text",
            "text": self.text,
            "font_size": self.font_size,
            "font_face": self.font_face,
        }


class SpriteMaterial(mg.GenericMaterial):
    """three.js ``SpriteMaterial`` (always faces the camera)."""

    _type = "SpriteMaterial"


class Sprite(mg.Object):
    """three.js ``Sprite``: a camera-facing square of side ``size`` [m] (geometry unused)."""

    _type = "Sprite"

    def __init__(self, material: mg.Material, size: float) -> None:
        super().__init__(_ScaledGeometry(size), material)


class _ScaledGeometry(mg.Box):
    """A placeholder geometry whose intrinsic transform scales the sprite to ``size``."""

    def __init__(self, size: float) -> None:
        super().__init__([1.0, 1.0, 1.0])
        self.size = size

    def intrinsic_transform(self) -> np.ndarray:
        return np.diag([self.size, self.size, self.size, 1.0])


def text_sprite(text: str, size: float) -> Sprite:
    """A camera-facing black label: ``text`` on a transparent square of side ``size`` [m]."""
    material = SpriteMaterial(color=0xFFFFFF, map=TextTexture(text), transparent=True)
    return Sprite(material, size)
