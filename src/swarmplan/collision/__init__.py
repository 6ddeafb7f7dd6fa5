"""Collision checking with coal: end-effector segments, the distance matrix, the whole arm.

- :func:`segment_clear`: exact distance of a straight segment to the obstacles.
- :func:`distance_matrix`: the scene's pairwise segment lengths, blocked pairs at infinity.
- :class:`ArmChecker`: the whole arm against obstacles and itself, one configuration
  (:meth:`~ArmChecker.config_clear`), many (:meth:`~ArmChecker.configs_clear`) or a motion
  (:meth:`~ArmChecker.motion_clear`).
"""

from swarmplan.collision.arm import ArmChecker, ConfigCheck, ConfigsCheck
from swarmplan.collision.distance_matrix import (
    DistanceMatrix,
    TargetClearance,
    TargetObstacleError,
    check_targets,
    distance_matrix,
    distance_matrix_from,
    target_clearance,
)
from swarmplan.collision.motion import (
    MotionCheck,
    MotionCollision,
    lever_arms,
    motion_samples,
    motion_step,
)
from swarmplan.collision.segments import (
    CONTACT_TOLERANCE,
    SegmentCheck,
    segment_clear,
    segment_distances,
)

__all__ = [
    "CONTACT_TOLERANCE",
    "ArmChecker",
    "ConfigCheck",
    "ConfigsCheck",
    "DistanceMatrix",
    "MotionCheck",
    "MotionCollision",
    "SegmentCheck",
    "TargetClearance",
    "TargetObstacleError",
    "check_targets",
    "distance_matrix",
    "distance_matrix_from",
    "lever_arms",
    "motion_samples",
    "motion_step",
    "segment_clear",
    "segment_distances",
    "target_clearance",
]
