"""Compiled (numba) kinematics of a serial chain, for loops over one configuration at a time.

:meth:`~swarmplan.robot.chain.SerialChain.fk_batch` is fast on big batches; the ladder's lane
tracking calls it thousands of times on small ones, where numpy's per-call overhead dominates.
This kernel evaluates the same chain (:class:`~swarmplan.robot.chain.ChainArrays`, the same
steps in the same order) one configuration at a time, compiled; the lane tracking
(:mod:`swarmplan.planner.motions.tracking`) calls it from its own compiled loop. A test
(``tests/robot/test_kinematics.py``) compares it with Pinocchio's FK.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def fk_point(q, revolute, index, affine, tip, out):
    """The tip position of one configuration ``q`` (nq,) into ``out`` (3,) [m]."""
    x, y, z = tip[0], tip[1], tip[2]
    for k in range(len(index)):
        v = q[index[k]]
        if revolute[k]:
            c, s = np.cos(v), np.sin(v)
            x, y = c * x - s * y, s * x + c * y
        else:
            z += v
        A = affine[k]
        nx = x * A[0, 0] + y * A[1, 0] + z * A[2, 0] + A[3, 0]
        ny = x * A[0, 1] + y * A[1, 1] + z * A[2, 1] + A[3, 1]
        nz = x * A[0, 2] + y * A[1, 2] + z * A[2, 2] + A[3, 2]
        x, y, z = nx, ny, nz
    out[0], out[1], out[2] = x, y, z
