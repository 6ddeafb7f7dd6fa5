"""Obstacles as coal collision geometries at their world pose: what every check measures against.

Every checker (segments, distance matrix, whole arm) takes :class:`CoalObstacle` objects, built
from primitives by :func:`cylinder_obstacle`, :func:`box_obstacle`, :func:`sphere_obstacle` and
:func:`mesh_obstacle` (:func:`swarmplan.planner.world.build_obstacles` builds a scene's). Poses are
4x4 world transforms of the geometry's own frame [m]:

- a ``coal.Cylinder`` is centred on its origin along its local z, so a cylinder standing on the
  floor is placed at its axis point at mid-height;
- a ``coal.Box`` is centred on its origin (full edge lengths);
- a mesh becomes a ``coal.BVHModelOBBRSS`` in its own frame. A BVH is a *surface*: coal measures
  the distance to its triangles, so a point strictly inside a closed mesh is not "in collision"
  for coal. :meth:`CoalObstacle.point_clearance` therefore adds an inside test (generalised
  winding number) and reports such points with a negative clearance.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import coal
import numpy as np
import pinocchio as pin

if TYPE_CHECKING:  # trimesh is imported by whoever loads a mesh (scene.shapes.load_mesh)
    import trimesh

GJK_TOLERANCE = 1e-12
"""GJK tolerance used for every exact distance query [m] (coal's default 1e-6 is too coarse)."""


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
        geometry: The coal geometry in its own frame.
        transform: World placement of ``geometry`` as a 4x4 matrix [m].
        mesh: The trimesh in its own frame [m] (mesh obstacles only).
    """

    name: str
    index: int
    geometry: coal.CollisionGeometry
    transform: np.ndarray
    mesh: trimesh.Trimesh | None = None

    @property
    def placement(self) -> pin.SE3:
        """World placement as a Pinocchio SE3."""
        return pin.SE3(self.transform[:3, :3].copy(), self.transform[:3, 3].copy())

    @cached_property
    def coal_transform(self) -> coal.Transform3s:
        """World placement as a coal transform (built on first use, then kept)."""
        return coal.Transform3s(self.transform[:3, :3].copy(), self.transform[:3, 3].copy())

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
                dot, coal.Transform3s(np.eye(3), x), self.geometry, self.coal_transform, req, res
            )
        if self.mesh is not None:
            local = (points - self.transform[:3, 3]) @ self.transform[:3, :3]
            inside = _winding_number(self.mesh, local) > 0.5
            out[inside] = -np.abs(out[inside])
        return out


def cylinder_obstacle(
    name: str, index: int, radius: float, length: float, transform: np.ndarray
) -> CoalObstacle:
    """A cylinder of ``radius`` and ``length`` [m] along the local z of ``transform`` (centred)."""
    return CoalObstacle(name, index, coal.Cylinder(radius, length), np.asarray(transform, float))


def box_obstacle(name: str, index: int, size: np.ndarray, transform: np.ndarray) -> CoalObstacle:
    """A box of full edge lengths ``size`` [m], centred at ``transform``."""
    geometry = coal.Box(*(float(v) for v in size))
    return CoalObstacle(name, index, geometry, np.asarray(transform, float))


def sphere_obstacle(name: str, index: int, radius: float, transform: np.ndarray) -> CoalObstacle:
    """A sphere of ``radius`` [m] centred at ``transform``."""
    return CoalObstacle(name, index, coal.Sphere(radius), np.asarray(transform, float))


def mesh_obstacle(
    name: str, index: int, mesh: trimesh.Trimesh, transform: np.ndarray
) -> CoalObstacle:
    """A triangle mesh (vertices in its own frame [m]) placed at ``transform``."""
    return CoalObstacle(name, index, _bvh(mesh), np.asarray(transform, float), mesh)
