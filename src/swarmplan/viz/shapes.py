"""meshcat geometry for scene obstacles, and text sprites for target numbers.

meshcat (three.js) cylinders run along their local **y** axis; the scene's cylinders stand
along world z, so their transform turns local y onto z (a +90° rotation about x).
"""

from __future__ import annotations

from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np

from swarmplan.scene.shapes import (
    Box,
    Cylinder,
    Mesh,
    Obstacle,
    Sphere,
    load_mesh,
    obstacle_transform,
)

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


def obstacle_geometry(obstacle: Obstacle, index: int = 0) -> ShapeGeometry:
    """The meshcat geometry and world pose of one obstacle.

    The pose and the mesh come from :mod:`swarmplan.scene.shapes`, the one place that places
    the obstacles the collision checks build, so the viewer draws them where they are checked.

    Args:
        obstacle: The scene shape.
        index: Its index in the scene (named in a bad mesh file's error).

    Raises:
        SceneError: If a mesh file cannot be read.
    """
    T = obstacle_transform(obstacle)
    if isinstance(obstacle, Cylinder):
        height = float(obstacle.z_max - obstacle.z_min)
        turn = np.eye(4)
        turn[:3, :3] = _Y_TO_Z
        return ShapeGeometry(mg.Cylinder(height, float(obstacle.radius)), T @ turn)
    if isinstance(obstacle, Box):
        return ShapeGeometry(mg.Box([float(v) for v in obstacle.size]), T)
    if isinstance(obstacle, Sphere):
        return ShapeGeometry(mg.Sphere(float(obstacle.radius)), T)
    if isinstance(obstacle, Mesh):
        mesh = load_mesh(obstacle, index)
        vertices = np.asarray(mesh.vertices, dtype=float)
        faces = np.asarray(mesh.faces, dtype=np.uint32)
        return ShapeGeometry(mg.TriangularMeshGeometry(vertices, faces), T)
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
