"""The robot layer: a serial arm on Pinocchio, its batched kinematics, DH-table arms.

:class:`Robot` (:mod:`~swarmplan.robot.model`) holds the model, its geometry and the
end-effector frame; :mod:`~swarmplan.robot.chain` evaluates many configurations at once;
:mod:`~swarmplan.robot.dh` turns a Denavit–Hartenberg table into a URDF.
"""

from swarmplan.robot.chain import SerialChain, joint_kind_and_axis
from swarmplan.robot.model import Robot, joint_unit_factor

__all__ = ["Robot", "SerialChain", "joint_kind_and_axis", "joint_unit_factor"]
