"""Small geometry helpers shared by the robot, the scene shapes, the collision checks and timing.

Rigid-body rotations and transforms, and the one point–segment distance
(:func:`point_segment_distance`) every layer measures with.
"""

from __future__ import annotations

import numpy as np


def basis_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation matrix B whose third column is the unit vector along ``axis`` (B e_z = axis).

    Its first column is perpendicular to ``axis`` and to x (or to y when ``axis`` is nearly
    along x), so the result is a deterministic function of the axis.

    Args:
        axis: A non-zero 3-vector (any length).
    """
    z = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def rotation_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrix of roll, pitch, yaw [rad] (URDF: ``Rz(yaw) Ry(pitch) Rx(roll)``)."""
    roll, pitch, yaw = (float(v) for v in rpy)
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def homogeneous(rotation: np.ndarray | None = None, translation: np.ndarray | None = None):
    """A 4×4 homogeneous transform from a rotation (default identity) and a translation [m]."""
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    if translation is not None:
        T[:3, 3] = translation
    return T


def point_segment_distance(
    points: np.ndarray,
    a: np.ndarray,
    b: np.ndarray | None = None,
    *,
    direction: np.ndarray | None = None,
) -> np.ndarray:
    """Distances of points from segments ``a → b``, in any dimension [the points' unit].

    The one point–segment distance of the package: end-effector deviations (3-D, [m]), the broad
    phase's bounds and joint-space polylines ([rad]) all use it. Each point is projected onto its
    segment's line, the parameter clipped to [0, 1]; a segment with ``a == b`` is a point.

    Args:
        points: Points, shape (N, k).
        a: Segment starts: shape (k,) or (N, k) (broadcast against ``points``).
        b: Segment ends, the shape of ``a``: one segment for every point when the segment
            (``b − a``) is (k,), one per point when it is (N, k).
        direction: Instead of ``b``: ``b − a``, when the caller has it already (the broad phase
            shares one direction between several calls).

    Returns:
        Shape (N,), in the unit of the coordinates.
    """
    if (b is None) == (direction is None):
        raise TypeError("point_segment_distance takes the segments' ends b or their direction")
    points = np.asarray(points, dtype=float)
    a = np.asarray(a, dtype=float)
    d = np.asarray(b, dtype=float) - a if direction is None else np.asarray(direction, dtype=float)
    rel = points - a
    if d.ndim == 1:  # one segment: matrix-vector products
        dd = float(d @ d)
        if dd == 0.0:
            return np.linalg.norm(rel, axis=1)
        s = np.clip(rel @ d / dd, 0.0, 1.0)
    else:  # one segment per point: row-wise products
        dd = np.einsum("ij,ij->i", d, d)
        s = np.clip(np.einsum("ij,ij->i", rel, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.linalg.norm(rel - s[:, None] * d, axis=1)
