"""Batched numpy kinematics of a serial chain of revolute and prismatic joints.

A :class:`SerialChain` is read once from a Pinocchio model (joint placements and each joint's
axis from its motion subspace; no DH assumption) and then evaluates many configurations at once:
the end-effector position (:meth:`SerialChain.fk_batch`, the swarms' and the ladder's hot path)
and every joint frame (:meth:`SerialChain.joint_frames`, the arm checker's bounds).
:class:`~swarmplan.robot.Robot` holds one and is the only way the rest of swarmplan reaches it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from swarmplan.errors import RobotError
from swarmplan.geometry import basis_with_z

REVOLUTE = "revolute"
PRISMATIC = "prismatic"


def joint_kind_and_axis(model: pin.Model, data: pin.Data, jid: int) -> tuple[str, np.ndarray]:
    """Kind of a 1-DoF joint and its unit axis in the joint frame, from its motion subspace.

    Args:
        model: The model.
        data: Data after ``pin.forwardKinematics`` at any configuration (the joint's motion
            subspace does not depend on it for revolute and prismatic joints).
        jid: The joint index.

    Returns:
        ``("revolute", ω)`` or ``("prismatic", u)``; the kind is the joint's shortname when it
        is neither (more than one coordinate, or a helical motion).
    """
    joint = model.joints[jid]
    S = np.asarray(data.joints[jid].S).reshape(6, -1)
    if S.shape[1] != 1 or joint.nq != 1:
        return joint.shortname(), np.zeros(3)
    linear, angular = S[:3, 0], S[3:, 0]
    if np.linalg.norm(angular) > 1e-12 and np.linalg.norm(linear) < 1e-12:
        return REVOLUTE, angular / np.linalg.norm(angular)
    if np.linalg.norm(angular) < 1e-12 and np.linalg.norm(linear) > 1e-12:
        return PRISMATIC, linear / np.linalg.norm(linear)
    return joint.shortname(), np.zeros(3)


@dataclass(frozen=True)
class _Step:
    """One joint of the FK chain in a frame where its axis is z: ``v ← R · J(q) v + t``.

    ``affine`` (4, 4) is that map on row vectors: ``[vᵀ 1] · affine = [(R v + t)ᵀ 1]``.
    """

    kind: str
    index: int  # column of q
    affine: np.ndarray


@dataclass(frozen=True)
class ChainArrays:
    """:meth:`SerialChain.fk_batch`'s steps as arrays, tip to base.

    Attributes:
        revolute: Per step, whether the joint turns about z (else it slides along z), (K,).
        index: Per step, the column of ``q`` it reads, (K,).
        affine: Per step, the constant map on row vectors ``[vᵀ 1]`` after the joint, (K, 4, 4).
        tip: The tip point in the last joint's turned frame [m], (3,).
    """

    revolute: np.ndarray
    index: np.ndarray
    affine: np.ndarray
    tip: np.ndarray


class SerialChain:
    """The batched kinematics of a serial Pinocchio model up to one frame.

    Args:
        model: The model: a serial chain of 1-DoF revolute and prismatic joints.
        tip_frame: Index of the frame whose position :meth:`fk_batch` returns.
        source: The robot's name, for messages.

    Raises:
        RobotError: A joint with more than one coordinate, a joint that is neither revolute
            nor prismatic, or a model that is not a serial chain.
    """

    def __init__(self, model: pin.Model, tip_frame: int, source: str = "robot") -> None:
        self.model = model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        kinds, axes = [], []
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise RobotError(
                    f"joint {model.names[jid]!r} of robot {source} is a "
                    f"{joint.shortname()} with {joint.nq} coordinates; swarmplan handles 1-DoF "
                    "revolute and prismatic joints (lock it, or give a continuous joint limits)"
                )
            if model.parents[jid] != jid - 1:
                raise RobotError(
                    f"robot {source} is not a serial chain at joint {model.names[jid]!r}"
                )
            kind, axis = joint_kind_and_axis(model, data, jid)
            if kind not in (REVOLUTE, PRISMATIC):
                raise RobotError(
                    f"joint {model.names[jid]!r} ({joint.shortname()}) is neither revolute nor "
                    "prismatic"
                )
            kinds.append(kind)
            axes.append(axis)
        self.kinds: tuple[str, ...] = tuple(kinds)
        """``"revolute"`` or ``"prismatic"`` per joint, base to tip."""
        self.axes: tuple[np.ndarray, ...] = tuple(axes)
        """Each joint's unit axis in its own frame."""
        # p = M_1 B_1 J(q_1) B_1ᵀ M_2 B_2 J(q_2) … B_nᵀ F, grouped as affine maps around each J,
        # where B_k turns joint k's axis onto z (so every joint motion is about or along z).
        bases = [basis_with_z(axis) for axis in axes]
        steps = []
        for k in range(model.njoints - 1, 0, -1):
            placement = model.jointPlacements[k]
            after = bases[k - 2].T if k > 1 else np.eye(3)
            affine = np.zeros((4, 4))
            affine[:3, :3] = (after @ placement.rotation @ bases[k - 1]).T
            affine[3, :3] = after @ placement.translation
            affine[3, 3] = 1.0
            steps.append(_Step(kinds[k - 1], model.joints[k].idx_q, affine))
        self._steps = steps
        self.arrays = ChainArrays(
            np.array([st.kind == REVOLUTE for st in steps], dtype=np.bool_),
            np.array([st.index for st in steps], dtype=np.int64),
            np.ascontiguousarray(np.array([st.affine for st in steps]).reshape(-1, 4, 4)),
            np.zeros(3),
        )
        """The FK chain as plain arrays, for compiled kernels (:mod:`swarmplan.robot.kernels`)."""
        # joint_frames: placement_k · J_k(q) = A + sin q · B + (1 − cos q) · C for a revolute
        # joint (Rodrigues' formula with K the axis' cross-product matrix), precomputed.
        self._frame_terms = []
        for k in range(1, model.njoints):
            placement = model.jointPlacements[k]
            Rp, tp = np.array(placement.rotation), np.array(placement.translation)
            w = axes[k - 1]
            K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
            self._frame_terms.append((Rp, Rp @ K, Rp @ K @ K, tp, Rp @ w))
        tip = model.frames[tip_frame].placement.translation
        self._tip = bases[-1].T @ tip if bases else tip.copy()
        self.arrays.tip[:] = self._tip

    def _check(self, Q: np.ndarray) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.model.nq:
            raise ValueError(
                f"expected configurations of shape (N, {self.model.nq}), got {Q.shape}"
            )
        return Q

    def fk_batch(self, Q: np.ndarray) -> np.ndarray:
        """Tip-frame positions of many configurations at once, shape (N, 3) [m].

        Each joint's axis is turned onto z by a constant basis change folded into the
        neighbouring placements, so one step costs a few array operations.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].
        """
        Q = self._check(Q)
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
        for k, step in enumerate(self._steps):
            src = k % 2
            if step.kind == REVOLUTE:
                np.multiply(planes[src], E[:, step.index : step.index + 1], out=planes[src])
            else:
                buffers[src, :, 2] += Q[:, step.index]
            np.dot(buffers[src], step.affine, out=buffers[1 - src])
        return buffers[len(self._steps) % 2, :, :3]  # a view on a fresh buffer

    def joint_frames(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World placement of every joint frame for many configurations at once.

        ``frame_k = frame_{k−1} · placement_k · J_k(q_k)``, with a revolute ``J`` by Rodrigues'
        formula and a prismatic one a translation along its axis.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].

        Returns:
            ``(R, t)``: rotations (njoints, N, 3, 3) and translations (njoints, N, 3) [m] of the
            joint frames in the world (``oMi`` of Pinocchio); index 0 is the universe (identity).
        """
        Q = self._check(Q)
        model, n = self.model, len(Q)
        R = np.empty((model.njoints, n, 3, 3))
        t = np.empty((model.njoints, n, 3))
        R[0], t[0] = np.eye(3), 0.0
        for k in range(1, model.njoints):
            Rp, RK, RKK, tp, axis = self._frame_terms[k - 1]
            q = Q[:, model.joints[k].idx_q]
            tk = t[k - 1] + R[k - 1] @ tp
            if self.kinds[k - 1] == REVOLUTE:
                local = Rp + np.sin(q)[:, None, None] * RK + (1 - np.cos(q))[:, None, None] * RKK
                R[k] = R[k - 1] @ local
            else:
                R[k] = R[k - 1] @ Rp
                tk = tk + (R[k - 1] @ axis) * q[:, None]
            t[k] = tk
        return R, t

    def jacobian_batch(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tip positions and position Jacobians of many configurations at once.

        Column ``j`` is ``ω_j × (p − o_j)`` for a revolute joint (axis ``ω_j`` and origin ``o_j``
        in the world, from :meth:`joint_frames`) and ``u_j`` for a prismatic one.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].

        Returns:
            ``(P, J)``: positions (N, 3) [m] and Jacobians (N, 3, nq) [m/rad] in world axes.
        """
        Q = self._check(Q)
        R, t = self.joint_frames(Q)
        P = self.fk_batch(Q).copy()
        J = np.empty((len(Q), 3, self.model.nq))
        for k in range(1, self.model.njoints):
            w = R[k] @ self.axes[k - 1]  # (N, 3) the joint's axis in the world
            idx = self.model.joints[k].idx_q
            if self.kinds[k - 1] == REVOLUTE:
                r = P - t[k]
                J[:, 0, idx] = w[:, 1] * r[:, 2] - w[:, 2] * r[:, 1]
                J[:, 1, idx] = w[:, 2] * r[:, 0] - w[:, 0] * r[:, 2]
                J[:, 2, idx] = w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]
            else:
                J[:, :, idx] = w
        return P, J
