"""`Robot`: a Pinocchio model of a serial arm, its geometry, its end-effector frame and FK.

A robot loads from a URDF path, an example-robot-data name (``ur5``, ``panda``, ...) or a DH
table file (see :mod:`swarmplan.robot.dh`); :mod:`swarmplan.robot.sources` reads the models.
Joints held fixed (``locked``) and every joint that does not move the end-effector frame (Panda's
fingers, say) are removed with Pinocchio's reduced-model builder, so solvers see only the joints
that move the arm. The caller's models are never mutated.

Joint vectors ``q`` hold one value per moving joint: radians for revolute joints, metres for
prismatic ones. Positions are metres in the robot's base (world) frame.
"""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np
import pinocchio as pin

from swarmplan.errors import FrameError, RobotError
from swarmplan.robot.chain import REVOLUTE, ChainArrays, SerialChain, joint_kind_and_axis
from swarmplan.robot.sources import ModelSource, read_dh, read_example_robot_data, read_urdf
from swarmplan.robot.urdf_check import UrdfFacts, check_mimic


def joint_unit_factor(kind: str, metres_per_unit: float, to_si: bool = False) -> float:
    """Display units per SI unit of one joint (with ``to_si``, the inverse).

    Degrees per radian for a revolute joint, file units per metre for a prismatic one; with
    ``to_si``, radians per degree or metres per file unit.

    Args:
        kind: ``"revolute"`` or ``"prismatic"``.
        metres_per_unit: Size of the file's length unit [m].
        to_si: Return the file → SI factor instead.
    """
    if kind == REVOLUTE:
        return float(np.deg2rad(1.0)) if to_si else float(np.rad2deg(1.0))
    return metres_per_unit if to_si else 1.0 / metres_per_unit


MAX_JOINTS = 64
"""Most joints a robot's model may have (locked ones included; 7-DoF arms and mobile manipulators
have far fewer). Decision: ``pin.Model.createData`` allocates about 68 MB at 100 joints and
1.7 GB at 300 (measured, growing as n³), and a robot makes several; a 300-joint URDF chain took
3.6 GB in ``swarmplan check``."""


class Robot:
    """A serial arm: reduced Pinocchio model, collision and visual geometry, end-effector frame.

    Args:
        model: The Pinocchio model (copied; the caller's model is never changed).
        collision_model: Its collision geometry.
        visual_model: Its visual geometry.
        ee_frame: Name of the end-effector frame; ``None`` takes the model's last frame.
        locked: Joint name → value held fixed [rad or m]; such joints leave the model.
        name: A display name.
        source: Where the robot came from (a path or an example-robot-data name).
        srdf_path: An SRDF listing collision pairs to disable, if the robot ships one.
        urdf_path: The URDF file, when the robot came from one (the viewer uses it).
        urdf_facts: What :func:`~swarmplan.robot.urdf_check.inspect_urdf` found in the URDF
            (its ``<mimic>`` joints must not be among the moving joints).

    Raises:
        FrameError: If ``ee_frame`` is not a frame of the model (the message lists them).
        RobotError: If a locked joint does not exist, a moving joint is not a 1-DoF
            revolute or prismatic joint, or a moving joint is a ``<mimic>`` joint.
    """

    def __init__(
        self,
        model: pin.Model,
        collision_model: pin.GeometryModel,
        visual_model: pin.GeometryModel,
        ee_frame: str | None = None,
        locked: dict[str, float] | None = None,
        name: str = "robot",
        source: str = "",
        srdf_path: str | None = None,
        urdf_path: str | None = None,
        urdf_facts: UrdfFacts | None = None,
    ) -> None:
        self.name = name
        self.urdf_facts = urdf_facts or UrdfFacts()
        self.source = source or name
        if model.njoints - 1 > MAX_JOINTS:
            raise RobotError(
                f"robot {self.source} has {model.njoints - 1} joints; swarmplan handles at most "
                f"{MAX_JOINTS} (Pinocchio's data for n joints grows as n³: 68 MB at 100 joints, "
                "1.7 GB at 300)"
            )
        self.srdf_path = srdf_path
        self.urdf_path = urdf_path
        locked = dict(locked or {})
        self.full_model = pin.Model(model)
        self.full_collision_model = collision_model.copy()
        self.full_visual_model = visual_model.copy()
        full_frames = [f.name for f in model.frames]
        if ee_frame is None:
            ee_frame = full_frames[-1]
        if not model.existFrame(ee_frame):
            raise FrameError(
                f"unknown frame {ee_frame!r} of robot {self.source}",
                choices=[f for f in full_frames if f != "universe"],
            )
        self.locked = self._lock(model, collision_model, visual_model, ee_frame, locked)
        check_mimic(self.urdf_facts, list(self.model.names)[1:], urdf_path)
        self.ee_frame = ee_frame
        self.ee_frame_id = self.model.getFrameId(ee_frame)
        self._data = self.model.createData()
        self._chain = SerialChain(self.model, self.ee_frame_id, self.source)

    # -- construction ---------------------------------------------------------------------
    def _lock(self, model, collision_model, visual_model, ee_frame, locked) -> dict[str, float]:
        joint_names = list(model.names)[1:]
        for joint in locked:
            if joint not in joint_names:
                close = difflib.get_close_matches(joint, joint_names, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise RobotError(f"unknown joint {joint!r} in locked{hint}", choices=joint_names)
        support = set(model.supports[model.frames[model.getFrameId(ee_frame)].parentJoint])
        q_ref = pin.neutral(model)
        lock_ids, held = [], {}
        for jid in range(1, model.njoints):
            jname = model.names[jid]
            if jname in locked or jid not in support:
                joint = model.joints[jid]
                if jname in locked:
                    if joint.nq != 1:
                        raise RobotError(
                            f"cannot lock joint {jname!r}: it has {joint.nq} coordinates"
                        )
                    q_ref[joint.idx_q] = locked[jname]
                lock_ids.append(jid)
                held[jname] = float(q_ref[joint.idx_q]) if joint.nq == 1 else 0.0
        if lock_ids:
            self.model, (self.collision_model, self.visual_model) = pin.buildReducedModel(
                model, [collision_model, visual_model], lock_ids, q_ref
            )
        else:
            self.model = pin.Model(model)
            self.collision_model = collision_model.copy()
            self.visual_model = visual_model.copy()
        return held

    def rebuild(self, ee_frame: str | None = None, locked: dict[str, float] | None = None) -> Robot:
        """A new robot from the same full model with another end-effector frame or locked set."""
        return Robot(
            self.full_model,
            self.full_collision_model,
            self.full_visual_model,
            ee_frame,
            locked,
            name=self.name,
            source=self.source,
            srdf_path=self.srdf_path,
            urdf_path=self.urdf_path,
            urdf_facts=self.urdf_facts,
        )

    def full_joint_limits(self) -> dict[str, tuple[float, float]]:
        """Joint name → (lower, upper) limit of every 1-coordinate joint of the full model."""
        model = self.full_model
        out = {}
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            if joint.nq == 1:
                i = joint.idx_q
                lower = float(model.lowerPositionLimit[i])
                upper = float(model.upperPositionLimit[i])
                out[model.names[jid]] = (lower, upper)
        return out

    def full_joint_kinds(self) -> dict[str, str]:
        """Joint name → ``revolute``, ``prismatic`` or a shortname, for the full model."""
        model = self.full_model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        return {
            model.names[jid]: joint_kind_and_axis(model, data, jid)[0]
            for jid in range(1, model.njoints)
        }

    @classmethod
    def from_source(
        cls,
        source: ModelSource,
        ee_frame: str | None = None,
        locked: dict[str, float] | None = None,
    ) -> Robot:
        """A robot from models read by :mod:`swarmplan.robot.sources`."""
        return cls(
            source.model,
            source.collision_model,
            source.visual_model,
            ee_frame or source.ee_frame,
            locked,
            name=source.name,
            source=source.source,
            srdf_path=source.srdf_path,
            urdf_path=source.urdf_path,
            urdf_facts=source.urdf_facts,
        )

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        ee_frame: str | None = None,
        locked: dict[str, float] | None = None,
        package_dirs: list[str] | None = None,
    ) -> Robot:
        """Load a robot from a URDF file (meshes resolved relative to it or ``package_dirs``)."""
        return cls.from_source(read_urdf(path, package_dirs), ee_frame, locked)

    @classmethod
    def from_example_robot_data(
        cls, name: str, ee_frame: str | None = None, locked: dict[str, float] | None = None
    ) -> Robot:
        """Load a stock robot from example-robot-data (e.g. ``ur5``, ``panda``)."""
        return cls.from_source(read_example_robot_data(name), ee_frame, locked)

    @classmethod
    def from_dh(
        cls, path: str | Path, ee_frame: str | None = None, locked: dict[str, float] | None = None
    ) -> Robot:
        """Build a robot from a DH table file through its generated URDF (in memory)."""
        return cls.from_source(read_dh(path), ee_frame, locked)

    @classmethod
    def load(
        cls, spec: str | Path, ee_frame: str | None = None, locked: dict[str, float] | None = None
    ) -> Robot:
        """Load a URDF path (``.urdf``), a DH table (``.toml``) or an example-robot-data name."""
        text = str(spec)
        if text.endswith(".urdf"):
            return cls.from_urdf(text, ee_frame, locked)
        if text.endswith(".toml"):
            return cls.from_dh(text, ee_frame, locked)
        return cls.from_example_robot_data(text, ee_frame, locked)

    def require_moving_joints(self) -> None:
        """Raise :class:`RobotError` when no joint moves the end-effector frame."""
        if self.nq == 0:
            raise RobotError(
                f"no joint moves the end-effector frame {self.ee_frame!r} of robot {self.source} "
                "(every joint on its way is fixed or locked); choose a frame beyond a moving "
                "joint or unlock one"
            )

    # -- joints ---------------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of moving joints."""
        return self.model.nq

    @property
    def joint_names(self) -> list[str]:
        """Names of the moving joints, base to tip."""
        return list(self.model.names)[1:]

    @property
    def joint_kinds(self) -> list[str]:
        """``"revolute"`` or ``"prismatic"`` per moving joint, base to tip."""
        return list(self._chain.kinds)

    def display_factors(self, metres_per_unit: float) -> np.ndarray:
        """Per moving joint, output units per SI unit (see :func:`joint_unit_factor`).

        ``q * display_factors(scale)`` is ``q`` as written in a file or a table: degrees for
        revolute joints, the length unit for prismatic ones.

        Args:
            metres_per_unit: Size of the output length unit [m].
        """
        return np.array([joint_unit_factor(k, metres_per_unit) for k in self.joint_kinds])

    def si_factors(self, metres_per_unit: float) -> np.ndarray:
        """Per moving joint, SI units per file unit: radians per degree, metres per length unit."""
        return np.array(
            [joint_unit_factor(k, metres_per_unit, to_si=True) for k in self.joint_kinds]
        )

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits [rad or m]."""
        return self.model.lowerPositionLimit.copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits [rad or m]."""
        return self.model.upperPositionLimit.copy()

    @property
    def velocity_limit(self) -> np.ndarray:
        """The URDF's velocity limit of each moving joint [rad/s or m/s], shape (nq,).

        Pinocchio's ``model.velocityLimit`` (the ``<limit velocity=…>`` attributes): ``inf``
        where a joint has no ``<limit>`` element, ``0`` where the URDF writes 0. Such joints have
        no usable limit; :func:`swarmplan.planner.world.joint_limits` then asks the scene for one.
        """
        return np.asarray(self.model.velocityLimit, dtype=float).copy()

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the (reduced) model."""
        return [f.name for f in self.model.frames]

    def within_limits(self, q: np.ndarray, tol: float = 1e-12) -> bool:
        """Whether ``q`` lies inside the joint limits (with a tolerance)."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def frame_id(self, frame: str) -> int:
        """Return the index of ``frame``; an unknown name raises :class:`FrameError`."""
        if not self.model.existFrame(frame):
            raise FrameError(
                f"unknown frame {frame!r} of robot {self.source}",
                choices=[f for f in self.frame_names if f != "universe"],
            )
        return self.model.getFrameId(frame)

    # -- kinematics -----------------------------------------------------------------------
    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ValueError(f"expected a configuration of {self.nq} values, got shape {q.shape}")
        return q

    def fk(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """Position of ``frame`` (default: the end effector) in the world frame [m]."""
        q = self._check_q(q)
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        pin.forwardKinematics(self.model, self._data, q)
        return pin.updateFramePlacement(self.model, self._data, fid).translation.copy()

    def placement(self, q: np.ndarray, frame: str | None = None) -> pin.SE3:
        """Placement (pose) of ``frame`` (default: the end effector) in the world frame."""
        q = self._check_q(q)
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        pin.forwardKinematics(self.model, self._data, q)
        return pin.SE3(pin.updateFramePlacement(self.model, self._data, fid))

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Position Jacobian of the end effector in world axes, shape (3, nq) [m/rad]."""
        q = self._check_q(q)
        J = pin.computeFrameJacobian(
            self.model, self._data, q, self.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return J[:3].copy()

    def fk_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-effector position [m] and position Jacobian (3, nq) [m/rad], one Pinocchio call."""
        q = self._check_q(q)
        J = pin.computeFrameJacobian(
            self.model, self._data, q, self.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return self._data.oMf[self.ee_frame_id].translation.copy(), J[:3].copy()

    def joint_frames(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World placement of every joint frame, batched: see :meth:`SerialChain.joint_frames`.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].

        Returns:
            Rotations (njoints, N, 3, 3) and translations (njoints, N, 3) [m]; index 0 is the
            universe.
        """
        return self._chain.joint_frames(Q)

    def jacobian_batch(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-effector positions (N, 3) [m] and position Jacobians (N, 3, nq) [m/rad], batched.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].
        """
        return self._chain.jacobian_batch(Q)

    def fk_batch(self, Q: np.ndarray) -> np.ndarray:
        """End-effector positions of many configurations at once, shape (N, 3) [m].

        Vectorised over N with numpy (:meth:`SerialChain.fk_batch`), equal to :meth:`fk` to
        rounding.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].
        """
        return self._chain.fk_batch(Q)

    @property
    def chain_arrays(self) -> ChainArrays:
        """The end-effector chain as arrays for compiled kernels (:mod:`.kernels`)."""
        return self._chain.arrays

    def __repr__(self) -> str:
        return f"Robot({self.source!r}, nq={self.nq}, ee_frame={self.ee_frame!r})"
