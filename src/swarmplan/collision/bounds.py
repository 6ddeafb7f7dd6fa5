"""Bounds on the arm's collision geometry: bounding spheres, lever arms, pair distance bounds.

Every link geometry lies inside the sphere around its local axis-aligned bounding box
(:func:`bounding_sphere`). Two bounds rest on those spheres: :func:`lever_arms`, how fast any
collision point can move per unit of joint motion (the motion checks' sampling density), and
:class:`PairBounds`, a vectorised lower bound on every link–obstacle distance of a batch of
configurations (which lets :class:`~swarmplan.collision.arm.ArmChecker` skip the pairs that
cannot be the closest).
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

BOUND_SLACK = 1e-9
"""Subtracted from every bounding-sphere lower bound [m], so rounding never skips a pair."""


def bounding_sphere(geometry_object: pin.GeometryObject) -> tuple[np.ndarray, float]:
    """Centre (parent joint frame) [m] and radius [m] of a sphere around a geometry.

    The sphere around the geometry's local axis-aligned bounding box, computed on a copy (the
    geometry is not changed). Every point of the geometry lies inside it; :class:`PairBounds`
    and :func:`lever_arms` build their bounds on it.
    """
    geometry = geometry_object.geometry.clone()
    geometry.computeLocalAABB()
    centre = geometry_object.placement.act(np.asarray(geometry.aabb_center, dtype=float))
    return np.asarray(centre, dtype=float), float(geometry.aabb_radius)


def lever_arms(robot) -> np.ndarray:
    """Per moving joint, a bound on any collision point's distance from its axis [m/rad].

    A point ``x`` rigidly attached downstream of joint ``j`` moves with velocity
    ``Σ_j q̇_j ω_j × (x − o_j)`` (revolute) or ``q̇_j u_j`` (prismatic), so its speed is at most
    ``Σ_j L_j |q̇_j|`` where ``L_j`` bounds the distance of any collision-geometry point
    downstream of ``j`` from joint ``j``'s origin (hence from its axis)::

        L_j = max over geometries g moved by j of
              Σ_{joints m strictly between j and g's joint, and g's joint} |placement_m.translation|
              (+ the largest |q_m| for a prismatic m in that chain)
              + |c_g| + r_g,

    with ``c_g`` and ``r_g`` the centre (in its joint's frame) and radius of g's
    :func:`bounding_sphere`. ``L_j = 1`` for a prismatic ``j`` (a point moves exactly as far as
    the joint). This holds at every configuration (triangle inequality along the chain); see
    :mod:`swarmplan.collision.motion` for how the motion checks use it.
    """
    model = robot.model
    parents = list(model.parents)
    kinds = robot.joint_kinds
    reach = np.array(
        [max(abs(lo), abs(hi)) for lo, hi in zip(robot.lower, robot.upper, strict=True)]
    )
    levers = np.zeros(model.nq)
    for g in robot.collision_model.geometryObjects:
        centre, radius = bounding_sphere(g)
        offset = float(np.linalg.norm(centre)) + radius
        k = g.parentJoint
        chain = 0.0
        while k > 0:
            idx = model.joints[k].idx_q
            if kinds[idx] == "prismatic":
                levers[idx] = 1.0
            else:
                levers[idx] = max(levers[idx], chain + offset)
            chain += float(np.linalg.norm(model.jointPlacements[k].translation))
            if kinds[idx] == "prismatic":
                chain += float(reach[idx])
            k = parents[k]
    return levers


def _signed_distance_function(geometry):
    """Vectorised lower bound on the signed distance of points to a coal geometry [m].

    Exact for boxes, cylinders and spheres; the distance to the bounding sphere otherwise.
    Points are in the geometry's frame, shape (..., 3).
    """
    if isinstance(geometry, coal.Box):
        half = np.asarray(geometry.halfSide, dtype=float).copy()

        def sdf(X):
            d = np.abs(X) - half
            return np.linalg.norm(np.maximum(d, 0.0), axis=-1) + np.minimum(d.max(axis=-1), 0.0)

    elif isinstance(geometry, coal.Cylinder):
        radius, half_length = float(geometry.radius), float(geometry.halfLength)

        def sdf(X):
            radial = np.hypot(X[..., 0], X[..., 1]) - radius
            axial = np.abs(X[..., 2]) - half_length
            outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
            return outside + np.minimum(np.maximum(radial, axial), 0.0)

    elif isinstance(geometry, coal.Sphere):
        radius = float(geometry.radius)

        def sdf(X):
            return np.linalg.norm(X, axis=-1) - radius

    else:
        copy = geometry.clone()
        copy.computeLocalAABB()
        centre = np.asarray(copy.aabb_center, dtype=float).copy()
        radius = float(copy.aabb_radius)

        def sdf(X):
            return np.linalg.norm(X - centre, axis=-1) - radius

    return sdf


def _slabs(length: float, width: float) -> np.ndarray:
    """Centres, along an axis of ``length`` centred on 0, of slabs about ``width`` long."""
    m = max(1, int(np.ceil(length / max(width, 1e-9))))
    return (np.arange(m) + 0.5) * (length / m) - 0.5 * length


def _hull_slab_spheres(points: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """Spheres covering the convex hull of ``points``, one per slab along its longest extent.

    A slab of the hull is the convex hull of the hull's points inside it and the points where
    the hull's edges cross the slab's two planes; the sphere around those points (centred on
    their bounding box) contains it.
    """
    from scipy.spatial import ConvexHull

    lo, hi = points.min(axis=0), points.max(axis=0)
    extent = hi - lo
    axis = int(np.argmax(extent))
    width = max(float(np.sort(extent)[-2]), 1e-3)
    try:
        simplices = ConvexHull(points).simplices
    except Exception:  # flat or degenerate: one sphere around the points
        centre = 0.5 * (lo + hi)
        return [(centre, float(np.max(np.linalg.norm(points - centre, axis=1))))]
    edges = np.unique(
        np.sort(
            np.concatenate([simplices[:, [0, 1]], simplices[:, [1, 2]], simplices[:, [0, 2]]]),
            axis=1,
        ),
        axis=0,
    )
    a, b = points[edges[:, 0]], points[edges[:, 1]]
    m = max(1, int(np.ceil(extent[axis] / width)))
    planes = lo[axis] + extent[axis] * np.arange(m + 1) / m
    out = []
    for k in range(m):
        z0, z1 = planes[k], planes[k + 1]
        inside = points[(points[:, axis] >= z0 - 1e-12) & (points[:, axis] <= z1 + 1e-12)]
        crossings = [inside]
        for z in (z0, z1):
            da, db = a[:, axis] - z, b[:, axis] - z
            cross = da * db < 0
            f = (da[cross] / (da[cross] - db[cross]))[:, None]
            crossings.append(a[cross] + f * (b[cross] - a[cross]))
        P = np.vstack(crossings)
        if not len(P):
            continue
        centre = 0.5 * (P.min(axis=0) + P.max(axis=0))
        out.append((centre, float(np.max(np.linalg.norm(P - centre, axis=1)))))
    return out


def sphere_cover(geometry_object: pin.GeometryObject) -> list[tuple[np.ndarray, float]]:
    """Spheres whose union contains a geometry: centres in the parent joint's frame, radii [m].

    Tighter than the :func:`bounding_sphere` for long shapes. Cylinders and capsules are cut
    along their axis into pieces about as long as their radius, boxes into near-cubes along
    their longest edge, convex hulls (and meshes, by the hull of their vertices) into slabs
    along their longest extent; a sphere stays a sphere. Anything else gets its bounding sphere.
    """
    g = geometry_object.geometry
    local: list[tuple[np.ndarray, float]]
    if isinstance(g, coal.Sphere):
        local = [(np.zeros(3), float(g.radius))]
    elif isinstance(g, coal.Cylinder):
        r, h = float(g.radius), float(g.halfLength)
        z = _slabs(2 * h, r)
        piece = 2 * h / len(z)
        local = [(np.array([0.0, 0.0, zk]), float(np.hypot(r, 0.5 * piece))) for zk in z]
    elif isinstance(g, coal.Capsule):
        r, h = float(g.radius), float(g.halfLength)
        z = _slabs(2 * h, 0.5 * r) if h > 0 else np.zeros(1)
        piece = 2 * h / len(z)
        local = [(np.array([0.0, 0.0, zk]), 0.5 * piece + r) for zk in z]
    elif isinstance(g, coal.Box):
        half = np.asarray(g.halfSide, dtype=float).copy()
        axis = int(np.argmax(half))
        others = np.delete(half, axis)
        z = _slabs(2 * half[axis], 2 * others.max())
        piece = 2 * half[axis] / len(z)
        radius = float(np.sqrt((0.5 * piece) ** 2 + float(others @ others)))
        local = []
        for zk in z:
            c = np.zeros(3)
            c[axis] = zk
            local.append((c, radius))
    elif isinstance(g, (coal.ConvexBase, coal.BVHModelBase)):
        points = _convex_points(g)
        local = _hull_slab_spheres(points) if points is not None else []
        if not local:
            return [bounding_sphere(geometry_object)]
    else:
        return [bounding_sphere(geometry_object)]
    placement = geometry_object.placement
    return [(np.asarray(placement.act(c), dtype=float), r) for c, r in local]


def _convex_points(g) -> np.ndarray | None:
    """The vertices of a coal convex or mesh, shape (n, 3), or ``None``."""
    try:
        if isinstance(g, coal.ConvexBase):
            return np.asarray(g.points(), dtype=float).reshape(-1, 3)
        return np.asarray(g.vertices(), dtype=float).reshape(-1, 3)
    except Exception:  # an API without vertex access: fall back to the bounding sphere
        return None


class PairBounds:
    """Lower bounds on every link–obstacle distance of many configurations, vectorised.

    Each link geometry lies inside the union of its :func:`sphere_cover` (centres ``c_s``,
    radii ``r_s``), so its signed distance to a convex obstacle is at least
    ``min_s sd(c_s) − r_s`` (separated: the triangle inequality; penetrating: the geometry's
    penetration depth is at most that of the sphere it is in). ``sd`` is exact for boxes,
    cylinders and spheres and the distance to a bounding sphere for other obstacles. Sphere
    centres come from the robot's batched joint frames
    (:meth:`~swarmplan.robot.Robot.joint_frames`).
    """

    def __init__(self, robot, objects, obstacles, pairs) -> None:
        self._robot = robot
        covers = [sphere_cover(g) for g in objects]
        self._owner = np.concatenate([np.full(len(c), k) for k, c in enumerate(covers)])
        self._starts = np.concatenate([[0], np.cumsum([len(c) for c in covers])[:-1]])
        self._joint = np.array([objects[k].parentJoint for k in self._owner])
        self._centre = np.array([c for cover in covers for c, _ in cover])
        self._radius = np.array([r for cover in covers for _, r in cover])
        self._obstacles = [
            (
                o.placement.rotation.copy(),
                o.placement.translation.copy(),
                _signed_distance_function(o.geometry),
            )
            for o in obstacles
        ]
        self._pairs = pairs  # (link geometry index, obstacle index) per distance pair

    @classmethod
    def build(cls, robot, objects, obstacles, pairs) -> PairBounds | None:
        """The bounds, or ``None`` (every pair is then computed).

        ``None`` when the batched kinematics disagree with Pinocchio's at a test configuration
        (a guard; it has never triggered).
        """
        bounds = cls(robot, objects, obstacles, pairs)
        model = robot.model
        q = 0.3 + 0.37 * np.arange(model.nq)  # any values: 1-dof joints only
        data = model.createData()
        pin.forwardKinematics(model, data, q)
        expected = [
            data.oMi[int(j)].act(c) for j, c in zip(bounds._joint, bounds._centre, strict=True)
        ]  # every sphere of every cover
        if not np.allclose(bounds.centres(q[None])[0], expected, rtol=0, atol=1e-9):
            return None
        return bounds

    def centres(self, Q: np.ndarray) -> np.ndarray:
        """World centres of the link spheres, shape (N, links, 3) [m]."""
        R, t = self._robot.joint_frames(Q)
        return np.einsum("gnij,gj->ngi", R[self._joint], self._centre) + t[self._joint].transpose(
            1, 0, 2
        )

    def lower(self, Q: np.ndarray) -> np.ndarray:
        """Lower bound of each distance pair's signed distance, shape (N, pairs) [m]."""
        C = self.centres(Q)
        per_sphere = np.stack(
            [sdf((C - tp) @ Rp) for Rp, tp, sdf in self._obstacles], axis=-1
        )  # (N, spheres, obstacles)
        per_sphere -= self._radius[None, :, None] + BOUND_SLACK
        per_link = np.minimum.reduceat(per_sphere, self._starts, axis=1)
        links, obstacles = self._pairs
        return per_link[:, links, obstacles]

    def clearance(self, Q: np.ndarray) -> np.ndarray:
        """Lower bound of each configuration's link–obstacle clearance, shape (N,) [m]."""
        return self.lower(Q).min(axis=1)


def ee_lever_arms(robot) -> np.ndarray:
    """Per moving joint, a bound on the end-effector point's distance from its axis [m/rad].

    The end-effector point moves with speed at most ``Σ_j L_j |q̇_j|``: ``L_j`` is the length of
    the kinematic chain from joint ``j``'s origin to the end-effector frame (the norms of the
    joint placements downstream of ``j`` plus the frame's offset, plus the largest travel of any
    prismatic joint in between), which bounds that distance at every configuration. ``L_j = 1``
    for a prismatic ``j``.
    """
    model = robot.model
    kinds = robot.joint_kinds
    reach = np.maximum(np.abs(robot.lower), np.abs(robot.upper))
    frame = model.frames[robot.ee_frame_id]
    chain = float(np.linalg.norm(frame.placement.translation))
    levers = np.zeros(model.nq)
    k = frame.parentJoint
    while k > 0:
        idx = model.joints[k].idx_q
        levers[idx] = 1.0 if kinds[idx] == "prismatic" else chain
        chain += float(np.linalg.norm(model.jointPlacements[k].translation))
        if kinds[idx] == "prismatic":
            chain += float(reach[idx])
        k = model.parents[k]
    return levers
