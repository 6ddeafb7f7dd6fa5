"""Scene obstacle shapes → coal collision objects at their world pose (the one place they're built).

Every checker (segments, distance matrix, whole arm) and the viewer take their obstacles from
:func:`build_obstacles` / :func:`obstacle_visuals`, so they all see the same geometry at the same
pose. Conventions:

- A scene cylinder stands vertically from ``z_min`` to ``z_max``; a ``coal.Cylinder`` is centred on
  its origin along its local z, so its placement is the axis point at mid-height.
- A box is a ``coal.Box`` of full edge lengths ``size`` centred at ``center``, turned by ``rpy``
  (URDF convention: ``R = Rz(yaw) Ry(pitch) Rx(roll)``).
- A mesh is read with trimesh, scaled to metres and turned into a ``coal.BVHModelOBBRSS`` placed at
  ``position``/``rpy``. A BVH is a *surface*: coal measures the distance to its triangles, so a
  point strictly inside a closed mesh is not "in collision" for coal. :meth:`CoalObstacle.
  point_clearance` therefore adds an inside test (generalised winding number) and reports such
  points with a negative clearance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import coal
import numpy as np
import pinocchio as pin
import trimesh

from swarmplan.errors import SceneError
from swarmplan.obstacle_shapes import Box, Cylinder, Mesh, Obstacle, Sphere

ObstacleKind = Literal["cylinder", "box", "sphere", "mesh"]

GJK_TOLERANCE = 1e-12
"""GJK tolerance used for every exact distance query [m] (coal's default 1e-6 is too coarse)."""


def rotation_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrix of roll, pitch, yaw [rad] (URDF convention ``Rz(y) Ry(p) Rx(r)``)."""
    r, p, y = (float(v) for v in rpy)
    return np.asarray(pin.rpy.rpyToMatrix(r, p, y), dtype=float)


def obstacle_transform(shape: Obstacle) -> np.ndarray:
    """World placement of the obstacle's coal geometry origin as a 4x4 homogeneous matrix [m].

    Cylinder: axis point at mid-height; box and sphere: centre; mesh: the mesh file's origin.
    """
    T = np.eye(4)
    if isinstance(shape, Cylinder):
        T[:3, 3] = [shape.center[0], shape.center[1], 0.5 * (shape.z_min + shape.z_max)]
    elif isinstance(shape, (Box, Sphere)):
        T[:3, 3] = shape.center
        if isinstance(shape, Box):
            T[:3, :3] = rotation_from_rpy(shape.rpy)
    elif isinstance(shape, Mesh):
        T[:3, 3] = shape.position
        T[:3, :3] = rotation_from_rpy(shape.rpy)
    else:  # pragma: no cover - the scene loader only builds the four kinds
        raise TypeError(f"unknown obstacle shape {type(shape).__name__}")
    return T


def load_mesh(shape: Mesh, index: int, scene_file: str | Path | None = None) -> trimesh.Trimesh:
    """Read a mesh obstacle's file into a trimesh in metres (its own frame, not yet placed).

    Raises:
        SceneError: If the file cannot be read as a triangle mesh (field ``obstacles[i].file``).
    """
    where = {"file": str(scene_file) if scene_file else None, "field": f"obstacles[{index}].file"}
    try:
        mesh = trimesh.load(str(shape.file), force="mesh")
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


def _bvh(mesh: trimesh.Trimesh) -> coal.BVHModelOBBRSS:
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(mesh.faces), len(mesh.vertices))
    model.addVertices(np.asarray(mesh.vertices, dtype=float))
    model.addTriangles(np.asarray(mesh.faces, dtype=np.int64))
    model.endModel()
    return model


def _winding_number(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Generalised winding number of each point w.r.t. a triangle mesh (≈1 inside, ≈0 outside)."""
    tri = np.asarray(mesh.triangles, dtype=float)  # (F, 3, 3)
    out = np.empty(len(points))
    for k, x in enumerate(points):
        a, b, c = (tri[:, i, :] - x for i in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", b, c) * la
            + np.einsum("ij,ij->i", c, a) * lb
        )
        out[k] = np.sum(2.0 * np.arctan2(det, den)) / (4.0 * np.pi)
    return out


@dataclass(frozen=True, eq=False)
class CoalObstacle:
    """One obstacle as a coal collision geometry at its world pose.

    Attributes:
        name: The obstacle's name (used in every message).
        index: Its position in the scene's ``[[obstacles]]`` list (0-based).
        shape: The scene shape it was built from [m].
        geometry: The coal geometry in its own frame.
        transform: World placement of ``geometry`` as a 4x4 matrix [m].
        mesh: The trimesh in its own frame [m] (mesh obstacles only).
    """

    name: str
    index: int
    shape: Obstacle
    geometry: coal.CollisionGeometry
    transform: np.ndarray
    mesh: trimesh.Trimesh | None = None
    _tf: coal.Transform3s = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        tf = coal.Transform3s(self.transform[:3, :3].copy(), self.transform[:3, 3].copy())
        object.__setattr__(self, "_tf", tf)

    @property
    def placement(self) -> pin.SE3:
        """World placement as a Pinocchio SE3."""
        return pin.SE3(self.transform[:3, :3].copy(), self.transform[:3, 3].copy())

    @property
    def coal_transform(self) -> coal.Transform3s:
        """World placement as a coal transform."""
        return self._tf

    def point_clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points from the obstacle, shape (N,) [m] (negative inside).

        Primitives use coal's signed distance; meshes use the distance to the triangles,
        negated for points inside the closed surface (winding number > 1/2).
        """
        points = np.atleast_2d(np.asarray(points, dtype=float))
        dot = coal.Capsule(0.0, 0.0)
        out = np.empty(len(points))
        for k, x in enumerate(points):
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            req.gjk_tolerance = GJK_TOLERANCE
            out[k] = coal.distance(
                dot, coal.Transform3s(np.eye(3), x), self.geometry, self._tf, req, res
            )
        if self.mesh is not None:
            local = (points - self.transform[:3, 3]) @ self.transform[:3, :3]
            inside = _winding_number(self.mesh, local) > 0.5
            out[inside] = -np.abs(out[inside])
        return out


def build_obstacle(
    shape: Obstacle, index: int, scene_file: str | Path | None = None
) -> CoalObstacle:
    """Build one coal obstacle from a scene shape (see the module docstring for poses)."""
    mesh = None
    if isinstance(shape, Cylinder):
        geometry: coal.CollisionGeometry = coal.Cylinder(shape.radius, shape.z_max - shape.z_min)
    elif isinstance(shape, Box):
        geometry = coal.Box(*(float(v) for v in shape.size))
    elif isinstance(shape, Sphere):
        geometry = coal.Sphere(shape.radius)
    elif isinstance(shape, Mesh):
        mesh = load_mesh(shape, index, scene_file)
        geometry = _bvh(mesh)
    else:  # pragma: no cover
        raise TypeError(f"unknown obstacle shape {type(shape).__name__}")
    return CoalObstacle(shape.name, index, shape, geometry, obstacle_transform(shape), mesh)


def build_obstacles(
    shapes: tuple[Obstacle, ...] | list[Obstacle], scene_file: str | Path | None = None
) -> tuple[CoalObstacle, ...]:
    """Build coal obstacles for a scene's shapes, in order.

    Args:
        shapes: The scene's obstacle shapes [m] (``scene.obstacles``).
        scene_file: The scene file, named in errors.

    Raises:
        SceneError: A mesh file that is not a readable triangle mesh.
    """
    return tuple(build_obstacle(s, i, scene_file) for i, s in enumerate(shapes))


def as_coal_obstacles(obstacles) -> tuple[CoalObstacle, ...]:
    """Accept built :class:`CoalObstacle` objects or raw scene shapes and return coal obstacles."""
    items = tuple(obstacles)
    if all(isinstance(o, CoalObstacle) for o in items):
        return items
    return build_obstacles(items)


@dataclass(frozen=True, eq=False)
class ObstacleVisual:
    """What a viewer needs to draw an obstacle exactly where the checkers see it.

    Attributes:
        name: The obstacle's name.
        kind: ``cylinder`` (along local z, centred), ``box`` (centred), ``sphere`` or ``mesh``.
        transform: World placement of the local frame, 4x4 [m].
        radius: Cylinder or sphere radius [m] (0 otherwise).
        length: Cylinder length along local z [m] (0 otherwise).
        size: Box edge lengths [m] (zeros otherwise).
        mesh: The shape as a triangle mesh in its local frame [m] (every kind; primitives are
            tessellated with trimesh).
    """

    name: str
    kind: ObstacleKind
    transform: np.ndarray
    radius: float
    length: float
    size: np.ndarray
    mesh: trimesh.Trimesh


def obstacle_visuals(
    shapes: tuple[Obstacle, ...] | list[Obstacle], scene_file: str | Path | None = None
) -> list[ObstacleVisual]:
    """Placement (4x4) and primitive/trimesh description of each obstacle, for the viewer."""
    visuals = []
    for i, shape in enumerate(shapes):
        T = obstacle_transform(shape)
        radius = length = 0.0
        size = np.zeros(3)
        if isinstance(shape, Cylinder):
            kind: ObstacleKind = "cylinder"
            radius, length = shape.radius, shape.z_max - shape.z_min
            mesh = trimesh.creation.cylinder(radius=radius, height=length, sections=48)
        elif isinstance(shape, Box):
            kind, size = "box", np.asarray(shape.size, dtype=float)
            mesh = trimesh.creation.box(extents=size)
        elif isinstance(shape, Sphere):
            kind, radius = "sphere", shape.radius
            mesh = trimesh.creation.icosphere(subdivisions=3, radius=radius)
        else:
            kind = "mesh"
            mesh = load_mesh(shape, i, scene_file)
        visuals.append(ObstacleVisual(shape.name, kind, T, radius, length, size, mesh))
    return visuals
