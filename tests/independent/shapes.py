"""coal objects for link and obstacle shapes, and the sphere covers used as cheap lower bounds.

A *cover* of a shape is a set of balls whose union contains it. For any convex obstacle O and
any cover ball (c, ρ) of a shape S, every point of S in that ball is at least ``sd(c, O) − ρ``
from O, so ``min_i sd(c_i, O) − ρ_i`` is a lower bound of the distance between S and O (and of
the distance between two shapes, with ``|c_i − c_j| − ρ_i − ρ_j``). Only pairs whose bound is
small are handed to coal; every decision near a threshold is coal's exact distance.

``inner`` radii (a ball around each centre inside the shape) give the other direction:
``dist(S, O) ≤ sd(c_i, O) − inner_i``, used to prove that a configuration cannot be clear.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np


@dataclass(frozen=True)
class Cover:
    centres: np.ndarray  # (k, 3) in the shape's frame
    radii: np.ndarray  # (k,)
    inner: np.ndarray  # (k,) radius of a ball around each centre inside the shape


def _cylinder_cover(r: float, length: float) -> Cover:
    n = max(1, int(np.ceil(length / r)))
    h = length / n
    z = -length / 2 + (np.arange(n) + 0.5) * h
    centres = np.column_stack([np.zeros(n), np.zeros(n), z])
    inner = np.minimum(r, length / 2 - np.abs(z))
    return Cover(centres, np.full(n, np.hypot(r, h / 2)), inner)


def _box_cover(size: np.ndarray) -> Cover:
    counts = np.maximum(1, np.ceil(size / max(np.min(size), 1e-9))).astype(int)
    counts = np.minimum(counts, 8)
    cell = size / counts
    axes = [-size[a] / 2 + (np.arange(counts[a]) + 0.5) * cell[a] for a in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inner = np.min(size / 2 - np.abs(centres), axis=1)
    return Cover(centres, np.full(len(centres), np.linalg.norm(cell) / 2), inner)


def _mesh_cover(vertices: np.ndarray, faces: np.ndarray) -> Cover:
    """Slabs along the longest box axis; each slab's ball holds all its triangles' vertices."""
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    ext = hi - lo
    axis = int(np.argmax(ext))
    second = max(np.sort(ext)[-2], 1e-9)
    n = int(np.clip(np.ceil(2 * ext[axis] / second), 1, 16))
    centroid = vertices[faces].mean(axis=1)[:, axis]
    slab = np.minimum(((centroid - lo[axis]) / max(ext[axis], 1e-12) * n).astype(int), n - 1)
    centres, radii = [], []
    for k in range(n):
        idx = np.unique(faces[slab == k])
        if idx.size == 0:
            continue
        pts = vertices[idx]
        c = (pts.min(axis=0) + pts.max(axis=0)) / 2
        centres.append(c)
        radii.append(np.max(np.linalg.norm(pts - c, axis=1)))
    return Cover(np.array(centres), np.array(radii), np.zeros(len(centres)))


def cover(kind: str, radius=0.0, length=0.0, size=None, vertices=None, faces=None) -> Cover:
    """Balls covering a shape given in its own frame (cylinders and capsules along z)."""
    if kind == "sphere":
        return Cover(np.zeros((1, 3)), np.array([radius]), np.array([radius]))
    if kind == "cylinder":
        return _cylinder_cover(radius, length)
    if kind == "capsule":
        c = _cylinder_cover(radius, length)
        ends = np.array([[0.0, 0.0, -length / 2], [0.0, 0.0, length / 2]])
        return Cover(
            np.vstack([c.centres, ends]),
            np.concatenate([c.radii, [radius, radius]]),
            np.concatenate([c.inner, [radius, radius]]),
        )
    if kind == "box":
        return _box_cover(np.asarray(size, dtype=float))
    if kind == "mesh":
        return _mesh_cover(vertices, faces)
    raise ValueError(f"unknown shape {kind!r}")


def coal_shape(kind: str, radius=0.0, length=0.0, size=None, vertices=None, faces=None):
    """The coal collision geometry of a shape (meshes as OBBRSS bounding-volume trees)."""
    if kind == "sphere":
        return coal.Sphere(radius)
    if kind == "cylinder":
        return coal.Cylinder(radius, length)
    if kind == "capsule":
        return coal.Capsule(radius, length)
    if kind == "box":
        return coal.Box(*np.asarray(size, dtype=float))
    if kind == "mesh":
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(faces), len(vertices))
        bvh.addVertices(np.ascontiguousarray(vertices, dtype=float))
        bvh.addTriangles(np.ascontiguousarray(faces, dtype=np.int64))
        bvh.endModel()
        return bvh
    raise ValueError(f"unknown shape {kind!r}")


def signed_distance_to(points: np.ndarray, kind: str, pose: np.ndarray, **shape) -> np.ndarray:
    """Signed distance from points (..., 3) to a solid shape placed at ``pose`` (≤ the true
    distance for meshes, which are replaced by their bounding ball)."""
    local = points - pose[:3, 3]
    if not np.array_equal(pose[:3, :3], np.eye(3)):
        local = local @ pose[:3, :3]
    if kind == "sphere":
        return np.linalg.norm(local, axis=-1) - shape["radius"]
    if kind in ("cylinder", "capsule"):
        half = shape["length"] / 2
        if kind == "capsule":
            z = np.clip(local[..., 2], -half, half)
            off = local.copy()
            off[..., 2] -= z
            return np.linalg.norm(off, axis=-1) - shape["radius"]
        radial = np.hypot(local[..., 0], local[..., 1]) - shape["radius"]
        axial = np.abs(local[..., 2]) - half
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        return outside + np.minimum(np.maximum(radial, axial), 0.0)
    if kind == "box":
        return _box_like(np.abs(local) - np.asarray(shape["size"]) / 2)
    if kind == "mesh":
        v = shape["vertices"]
        c = (v.min(axis=0) + v.max(axis=0)) / 2
        return np.linalg.norm(local - c, axis=-1) - np.max(np.linalg.norm(v - c, axis=1))
    raise ValueError(f"unknown shape {kind!r}")


def _box_like(q: np.ndarray) -> np.ndarray:
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(np.max(q, axis=-1), 0.0)


def transform(T: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


GJK_TOLERANCE = 1e-10
"""coal's default GJK tolerance (1e-6) overestimates cylinder distances by up to ~1e-6 m, more
than the checker's 1e-9 m slack; 1e-10 brings the error below 1e-11 m at no measurable cost."""


def _distance_request() -> coal.DistanceRequest:
    req = coal.DistanceRequest()
    req.gjk_tolerance = GJK_TOLERANCE
    return req


def _collision_request() -> coal.CollisionRequest:
    req = coal.CollisionRequest()
    req.gjk_tolerance = GJK_TOLERANCE
    return req


_DISTANCE = _distance_request()
_COLLISION = _collision_request()


def exact_distance(g1, T1: np.ndarray, g2, T2: np.ndarray) -> float:
    """coal's distance between two placed geometries (negative: penetration depth). Each call
    starts from coal's default guess (no state kept between calls)."""
    res = coal.DistanceResult()
    return float(coal.distance(g1, transform(T1), g2, transform(T2), _DISTANCE, res))


def collide(g1, T1: np.ndarray, g2, T2: np.ndarray) -> bool:
    """Whether two placed geometries touch or overlap (coal collide, no margin)."""
    res = coal.CollisionResult()
    return bool(coal.collide(g1, transform(T1), g2, transform(T2), _COLLISION, res))
