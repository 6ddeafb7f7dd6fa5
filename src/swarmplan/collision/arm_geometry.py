"""The geometry model behind :class:`~swarmplan.collision.arm.ArmChecker`: links, obstacles, pairs.

One Pinocchio ``GeometryModel`` holds a copy of the robot's collision geometry (BVH meshes
replaced by their convex hulls unless asked otherwise), then every obstacle on the universe joint
at its world pose. Its pairs are the self pairs (:func:`add_self_pairs`) followed by every
link–obstacle pair (:func:`add_obstacle_pairs`); a second model with only the link–obstacle pairs
measures the clearances (:func:`clearance_model`, :func:`clearance_data`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import coal
import numpy as np
import pinocchio as pin

from swarmplan.collision.obstacles import CoalObstacle

ARM_GJK_TOLERANCE = 1e-9
"""GJK tolerance of the link–obstacle clearances [m] (coal's default, 1e-6, is 15 % faster)."""


def convex_hull(mesh: coal.BVHModelBase) -> coal.ConvexBase:
    """The convex hull of a coal BVH mesh, as a coal convex (qhull; the mesh is not modified).

    The hull's vertices are a subset of the mesh's, so it has the same bounding box; it
    contains the mesh, so its distance to any obstacle is at most the mesh's.
    """
    copy = mesh.clone()
    copy.buildConvexHull(False, "Qt")
    return copy.convex


FLAT_RATIO = 1e-9
"""A mesh whose thinnest extent (smallest singular value of its centred vertices) is below this
fraction of its largest is flat: qhull cannot build its hull (coal crashes with signal 11)."""


def is_flat(mesh: coal.BVHModelBase) -> bool:
    """Whether a BVH mesh's vertices lie in a plane or on a line (or it has fewer than 4)."""
    vertices = np.asarray(mesh.vertices(), dtype=float)
    if len(vertices) < 4:
        return True
    spread = np.linalg.svd(vertices - vertices.mean(axis=0), compute_uv=False)
    return bool(spread[-1] <= FLAT_RATIO * max(spread[0], 1e-300))


def robot_geometry(robot, convex_hulls: bool) -> pin.GeometryModel:
    """A copy of the robot's collision geometry without collision pairs.

    Args:
        robot: The robot (``robot.collision_model`` is never mutated).
        convex_hulls: Replace every BVH mesh by its :func:`convex_hull` on the copy (a flat
            mesh, :func:`is_flat`, stays a mesh).
    """
    gm = robot.collision_model.copy()
    gm.removeAllCollisionPairs()
    if convex_hulls:
        for g in gm.geometryObjects:
            # a flat mesh (a plate, a single face) has no hull: it is checked as the mesh itself
            if isinstance(g.geometry, coal.BVHModelBase) and not is_flat(g.geometry):
                g.geometry = convex_hull(g.geometry)
    return gm


def add_obstacles(gm: pin.GeometryModel, obstacles: Sequence[CoalObstacle]) -> list[str]:
    """Append the obstacles to ``gm`` (universe joint, world pose); return their names."""
    for o in obstacles:
        gm.addGeometryObject(
            pin.GeometryObject(f"obstacle/{o.name}", 0, 0, o.placement, o.geometry)
        )
    return [o.name for o in obstacles]


def add_self_pairs(gm: pin.GeometryModel, robot, n_robot: int) -> None:
    """Pair the first ``n_robot`` geometries (the links) for self-collision.

    Two geometries are paired unless they hang on the same joint or on a parent and its child
    (several geometry objects may hang on one joint through fixed joints); then the pairs the
    robot's SRDF disables (``robot.srdf_path``, if any) are removed.
    """
    joints = [g.parentJoint for g in gm.geometryObjects]
    parents = list(robot.model.parents)
    for a in range(n_robot):
        for b in range(a + 1, n_robot):
            ja, jb = joints[a], joints[b]
            if ja != jb and parents[ja] != jb and parents[jb] != ja:
                gm.addCollisionPair(pin.CollisionPair(a, b))
    if robot.srdf_path:
        pin.removeCollisionPairs(robot.model, gm, str(robot.srdf_path))


def add_obstacle_pairs(gm: pin.GeometryModel, n_robot: int) -> None:
    """Pair every link (the first ``n_robot`` geometries) with every obstacle (the rest)."""
    for a in range(n_robot):
        for b in range(n_robot, gm.ngeoms):
            gm.addCollisionPair(pin.CollisionPair(a, b))


def clearance_model(gm: pin.GeometryModel, n_robot: int) -> pin.GeometryModel:
    """A copy of ``gm`` with only the link–obstacle pairs: the model the clearances use."""
    dm = gm.copy()
    dm.removeAllCollisionPairs()
    add_obstacle_pairs(dm, n_robot)
    return dm


def clearance_data(dm: pin.GeometryModel) -> pin.GeometryData:
    """Data of the :func:`clearance_model`, its distance requests at :data:`ARM_GJK_TOLERANCE`.

    No warm start from the previous query: a pair's distance then depends on the placements
    alone, so skipping pairs (and the call order) changes nothing.
    """
    dd = pin.GeometryData(dm)
    with warnings.catch_warnings():  # the flag is deprecated, yet Pinocchio sets it
        warnings.simplefilter("ignore", DeprecationWarning)
        for request in dd.distanceRequests:
            request.gjk_tolerance = ARM_GJK_TOLERANCE
            request.enable_cached_gjk_guess = False
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    return dd
