"""`Robot`: a Pinocchio model of a serial arm, its geometry, its end-effector frame and FK.

A robot loads from a URDF path, an example-robot-data name (``ur5``, ``panda``, ...) or a DH table
file (see :mod:`swarmplan.dh`). Joints held fixed (``locked``) and every joint that does not move
the end-effector frame (Panda's fingers, say) are removed with Pinocchio's reduced-model builder,
so solvers see only the joints that move the arm. The caller's models are never mutated.

Joint vectors ``q`` hold one value per moving joint: radians for revolute joints, metres for
prismatic ones. Positions are metres in the robot's base (world) frame.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from swarmplan.errors import FrameError, RobotError

_REVOLUTE = "revolute"
_PRISMATIC = "prismatic"


@dataclass(frozen=True)
class _ChainStep:
    """One joint of the FK chain in a frame where its axis is z: ``v ← R · J(q) v + t``."""

    rotation: np.ndarray  # (3, 3) constant rotation applied after the joint motion
    translation: np.ndarray  # (3,) constant translation [m]
    kind: str
    index: int  # column of q
    affine: np.ndarray  # (4, 4): [vᵀ 1] · affine = [(R v + t)ᵀ 1]


def _chain_step(rotation: np.ndarray, translation: np.ndarray, kind: str, index: int) -> _ChainStep:
    affine = np.zeros((4, 4))
    affine[:3, :3] = rotation.T
    affine[3, :3] = translation
    affine[3, 3] = 1.0
    return _ChainStep(rotation, translation, kind, index, affine)


def _basis_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation matrix B whose third column is the unit vector ``axis`` (B e_z = axis)."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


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

    Raises:
        FrameError: If ``ee_frame`` is not a frame of the model (the message lists them).
        RobotError: If a locked joint does not exist or a moving joint is not a 1-DoF
            revolute or prismatic joint.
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
    ) -> None:
        self.name = name
        self.source = source or name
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
        self.ee_frame = ee_frame
        self.ee_frame_id = self.model.getFrameId(ee_frame)
        self._data = self.model.createData()
        self._chain = self._build_chain()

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

    def _build_chain(self) -> list[_ChainStep]:
        model = self.model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        kinds, bases = [], []
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise RobotError(
                    f"joint {model.names[jid]!r} of robot {self.source} is a "
                    f"{joint.shortname()} with {joint.nq} coordinates; swarmplan handles 1-DoF "
                    "revolute and prismatic joints (lock it, or give a continuous joint limits)"
                )
            if model.parents[jid] != jid - 1:
                raise RobotError(
                    f"robot {self.source} is not a serial chain at joint {model.names[jid]!r}"
                )
            S = np.asarray(data.joints[jid].S).reshape(6)
            linear, angular = S[:3], S[3:]
            if np.linalg.norm(angular) > 1e-12 and np.linalg.norm(linear) < 1e-12:
                kinds.append(_REVOLUTE)
                bases.append(_basis_with_z(angular))
            elif np.linalg.norm(angular) < 1e-12:
                kinds.append(_PRISMATIC)
                bases.append(_basis_with_z(linear))
            else:
                raise RobotError(
                    f"joint {model.names[jid]!r} ({joint.shortname()}) is neither revolute nor "
                    "prismatic"
                )
        # p = M_1 B_1 J(q_1) B_1ᵀ M_2 B_2 J(q_2) … B_nᵀ F, grouped as affine maps G_k around J.
        steps = []
        frame = model.frames[self.ee_frame_id]
        tip = frame.placement
        for k in range(model.njoints - 1, 0, -1):
            placement = model.jointPlacements[k]
            B = bases[k - 1]
            after = bases[k - 2].T if k > 1 else np.eye(3)
            rotation = after @ placement.rotation @ B
            translation = after @ placement.translation
            steps.append(_chain_step(rotation, translation, kinds[k - 1], model.joints[k].idx_q))
        self._tip = bases[-1].T @ tip.translation if bases else tip.translation.copy()
        return steps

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
        )

    def full_joint_kinds(self) -> dict[str, str]:
        """Joint name → ``revolute``, ``prismatic`` or a shortname, for the full model."""
        model = self.full_model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        kinds = {}
        for jid in range(1, model.njoints):
            S = np.asarray(data.joints[jid].S).reshape(6, -1)
            if S.shape[1] != 1:
                kinds[model.names[jid]] = model.joints[jid].shortname()
            elif np.linalg.norm(S[3:, 0]) > 1e-12:
                kinds[model.names[jid]] = _REVOLUTE
            else:
                kinds[model.names[jid]] = _PRISMATIC
        return kinds

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        ee_frame: str | None = None,
        locked: dict[str, float] | None = None,
        package_dirs: list[str] | None = None,
    ) -> Robot:
        """Load a robot from a URDF file (meshes resolved relative to it or ``package_dirs``)."""
        path = Path(path)
        if not path.is_file():
            raise RobotError("URDF file not found", file=str(path))
        dirs = [str(path.parent), *(package_dirs or [])]
        try:
            model = pin.buildModelFromUrdf(str(path))
            collision = pin.buildGeomFromUrdf(model, str(path), pin.COLLISION, package_dirs=dirs)
            visual = pin.buildGeomFromUrdf(model, str(path), pin.VISUAL, package_dirs=dirs)
        except (RuntimeError, ValueError) as exc:
            raise RobotError(f"Pinocchio cannot load this URDF: {exc}", file=str(path)) from None
        return cls(
            model,
            collision,
            visual,
            ee_frame,
            locked,
            name=model.name,
            source=str(path),
            urdf_path=str(path),
        )

    @classmethod
    def from_example_robot_data(
        cls, name: str, ee_frame: str | None = None, locked: dict[str, float] | None = None
    ) -> Robot:
        """Load a stock robot from example-robot-data (e.g. ``ur5``, ``panda``)."""
        import example_robot_data as erd
        from example_robot_data.robots_loader import ROBOTS

        if name not in ROBOTS:
            close = difflib.get_close_matches(name, list(ROBOTS), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise RobotError(f"unknown example-robot-data robot {name!r}{hint}", choices=ROBOTS)
        loader = ROBOTS[name]()
        wrapper = erd.load(name)
        return cls(
            wrapper.model,
            wrapper.collision_model,
            wrapper.visual_model,
            ee_frame,
            locked,
            name=name,
            source=name,
            srdf_path=getattr(loader, "srdf_path", None),
            urdf_path=getattr(loader, "df_path", None),
        )

    @classmethod
    def from_dh(
        cls, path: str | Path, ee_frame: str | None = None, locked: dict[str, float] | None = None
    ) -> Robot:
        """Build a robot from a DH table file through its generated URDF (in memory)."""
        from swarmplan.dh import load_dh_table, urdf_string

        table = load_dh_table(path)
        xml = urdf_string(table)
        model = pin.buildModelFromXML(xml)
        collision = pin.buildGeomFromUrdfString(model, xml, pin.COLLISION)
        visual = pin.buildGeomFromUrdfString(model, xml, pin.VISUAL)
        return cls(
            model,
            collision,
            visual,
            ee_frame or table.ee_frame,
            locked,
            name=table.name,
            source=str(path),
        )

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
        return [step.kind for step in reversed(self._chain)]

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits [rad or m]."""
        return self.model.lowerPositionLimit.copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits [rad or m]."""
        return self.model.upperPositionLimit.copy()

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

    def fk_batch(self, Q: np.ndarray) -> np.ndarray:
        """End-effector positions of many configurations at once, shape (N, 3) [m].

        Vectorised over N with numpy, generic for serial chains of revolute and prismatic
        joints read from the Pinocchio model (each joint's axis comes from its motion
        subspace; no DH assumption). Each joint's axis is turned onto z by a constant basis
        change folded into the neighbouring placements, so one step costs a few array ops.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].
        """
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise ValueError(f"expected configurations of shape (N, {self.nq}), got {Q.shape}")
        n = Q.shape[0]
        # Rows of the buffers are homogeneous points [x, y, z, 1]; (x, y) doubles as the complex
        # number x + iy, so a turn about z is one complex multiply by e^{iq}, and the constant
        # placement to the next joint one (N×4)·(4×4) matrix product.
        E = np.empty(Q.shape, dtype=complex)  # e^{iq} (contiguous trig: 3x faster than strided)
        E.real = np.cos(Q)
        E.imag = np.sin(Q)
        buffers = np.ones((2, n, 4))
        planes = [b[:, 0:2].view(complex) for b in buffers]  # (N, 1) complex views on x, y
        buffers[0, :, :3] = self._tip
        for k, step in enumerate(self._chain):
            src = k % 2
            if step.kind == _REVOLUTE:
                np.multiply(planes[src], E[:, step.index : step.index + 1], out=planes[src])
            else:
                buffers[src, :, 2] += Q[:, step.index]
            np.dot(buffers[src], step.affine, out=buffers[1 - src])
        return buffers[len(self._chain) % 2, :, :3]  # a view on a fresh buffer

    def __repr__(self) -> str:
        return f"Robot({self.source!r}, nq={self.nq}, ee_frame={self.ee_frame!r})"
