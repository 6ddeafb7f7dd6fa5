"""Collision checking with coal: end-effector segments, the distance matrix, the whole arm.

- :mod:`~swarmplan.collision.obstacles`: obstacles as coal geometries at their world pose.
- :func:`segment_clear`: exact distance of a straight segment to the obstacles.
- :func:`distance_matrix_from`: pairwise segment lengths of targets, blocked pairs at infinity.
- :class:`ArmChecker`: the whole arm against obstacles and itself, one configuration
  (:meth:`~ArmChecker.check`), many (:meth:`~ArmChecker.check_batch`) or a motion
  (:meth:`~ArmChecker.motion_clear`).
"""

from swarmplan.collision.arm import ArmChecker, ConfigCheck, ConfigsCheck
from swarmplan.collision.bounds import lever_arms
from swarmplan.collision.distance_matrix import (
    DistanceMatrix,
    TargetClearance,
    check_targets,
    distance_matrix_from,
    target_clearance,
)
from swarmplan.collision.motion import (
    MotionCheck,
    MotionCollision,
    motion_samples,
    motion_step,
)
from swarmplan.collision.obstacles import (
    CoalObstacle,
    box_obstacle,
    cylinder_obstacle,
    mesh_obstacle,
    sphere_obstacle,
)
from swarmplan.collision.segments import (
    CONTACT_TOLERANCE,
    SegmentCheck,
    segment_clear,
    segment_distances,
)
from swarmplan.errors import TargetObstacleError

__all__ = [
    "CONTACT_TOLERANCE",
    "ArmChecker",
    "CoalObstacle",
    "ConfigCheck",
    "ConfigsCheck",
    "DistanceMatrix",
    "MotionCheck",
    "MotionCollision",
    "SegmentCheck",
    "TargetClearance",
    "TargetObstacleError",
    "box_obstacle",
    "check_targets",
    "cylinder_obstacle",
    "distance_matrix_from",
    "lever_arms",
    "mesh_obstacle",
    "motion_samples",
    "motion_step",
    "segment_clear",
    "segment_distances",
    "sphere_obstacle",
    "target_clearance",
]
