"""Lane tracking of the ladder, compiled (numba): damped least squares along a line of points.

Every lane starts at a configuration ``s`` and follows the points ``p_k`` one at a time: a
damped-least-squares step to ``p_k`` with a null-space drift towards the joint-space
interpolation ``s + f_k (e − s)`` (``f_k = min(k / rungs, 1)``; the drift capped at
``max_joint_step`` per joint), then a second step to ``p_k`` without drift. Jacobians are forward
differences of :func:`~swarmplan.robot.kernels.fk_point` (step :data:`FD_STEP`). After the last
rung, when no lane moved more than ``snap`` [rad] on a point, the remaining nodes repeat the last
one. The numbers are the ladder's, lane by lane (:mod:`swarmplan.planner.motions.ladder` explains
the
graph); compiled, the loop over points and lanes costs a few microseconds per step, where numpy
spends most of its time in per-call overhead on these small batches.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarmplan.robot.kernels import fk_point

FD_STEP = 1e-7
"""Finite-difference step of the tracking Jacobians [rad] (their relative error is ~1e-7: the
tracking converges all the same, and every node is checked exactly afterwards)."""


@njit(cache=True)
def _dls(q, p_ref, z, drift, lower, upper, damping, rev, idx, aff, tip, P, Ph, J, out):
    """One damped-least-squares step of ``q`` to ``p_ref``, into ``out``.

    With ``drift``, ``z`` moves the arm in the Jacobian's null space; the result is clipped to
    the joint limits.
    """
    nq = q.shape[0]
    fk_point(q, rev, idx, aff, tip, P)
    qh = q.copy()
    for j in range(nq):
        qh[j] = q[j] + FD_STEP
        fk_point(qh, rev, idx, aff, tip, Ph)
        qh[j] = q[j]
        for r in range(3):
            J[r, j] = (Ph[r] - P[r]) / FD_STEP
    A = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            acc = 0.0
            for j in range(nq):
                acc += J[r, j] * J[c, j]
            A[r, c] = acc + (damping * damping if r == c else 0.0)
    # Inverse of the symmetric 3x3 A by cofactors.
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    inv = np.empty((3, 3))
    inv[0, 0] = c00 / det
    inv[1, 0] = c01 / det
    inv[2, 0] = c02 / det
    inv[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) / det
    inv[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) / det
    inv[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) / det
    inv[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) / det
    inv[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) / det
    inv[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) / det
    e = np.empty(3)  # task-space vector the pseudo-inverse is applied to: error − J z
    for r in range(3):
        e[r] = p_ref[r] - P[r]
        if drift:
            acc = 0.0
            for j in range(nq):
                acc += J[r, j] * z[j]
            e[r] -= acc
    w = np.empty(3)
    for r in range(3):
        w[r] = inv[r, 0] * e[0] + inv[r, 1] * e[1] + inv[r, 2] * e[2]
    for j in range(nq):
        dq = J[0, j] * w[0] + J[1, j] * w[1] + J[2, j] * w[2]
        if drift:
            dq += z[j]
        out[j] = min(max(q[j] + dq, lower[j]), upper[j])


@njit(cache=True)
def track_lanes(
    S, E, points, rungs, max_joint_step, damping, snap, lower, upper, rev, idx, aff, tip
):
    """Track every lane (row of ``S`` towards the same row of ``E``) along ``points``.

    Args:
        S: Start configurations, (L, nq) [rad or m].
        E: End configurations the lanes drift towards, (L, nq).
        points: The points to follow, (K, 3) [m]; ``points[0]`` is where ``S`` already is.
        rungs: Index of the segment's last point (drift complete from there on).
        max_joint_step: Largest drift per joint and point [rad or m].
        damping: Damping of the least-squares steps [m].
        snap: Settling threshold after the last rung [rad or m].
        lower: Lower joint limits (nq,).
        upper: Upper joint limits (nq,).
        rev: :class:`~swarmplan.robot.chain.ChainArrays` ``revolute``.
        idx: Its ``index``.
        aff: Its ``affine``.
        tip: Its ``tip``.

    Returns:
        The nodes, (K, L, nq).
    """
    L, nq = S.shape
    K = points.shape[0]
    nodes = np.empty((K, L, nq))
    Q = S.copy()
    nodes[0] = Q
    P, Ph, J = np.empty(3), np.empty(3), np.empty((3, nq))
    z, mid, new = np.empty(nq), np.empty(nq), np.empty(nq)
    for k in range(1, K):
        f = min(k / rungs, 1.0)
        moved = 0.0
        for lane in range(L):
            q = Q[lane]
            biggest = 0.0
            for j in range(nq):
                z[j] = S[lane, j] + f * (E[lane, j] - S[lane, j]) - q[j]
                biggest = max(biggest, abs(z[j]))
            scale = min(1.0, max_joint_step / max(biggest, 1e-300))
            for j in range(nq):
                z[j] *= scale
            _dls(q, points[k], z, True, lower, upper, damping, rev, idx, aff, tip, P, Ph, J, mid)
            _dls(mid, points[k], z, False, lower, upper, damping, rev, idx, aff, tip, P, Ph, J, new)
            for j in range(nq):
                moved = max(moved, abs(new[j] - q[j]))
                q[j] = new[j]
        nodes[k] = Q
        if k > rungs and moved < snap:
            for rest in range(k + 1, K):
                nodes[rest] = Q
            break
    return nodes
