"""End-effector paths along joint-space motions: how far the end effector leaves a segment.

A motion executes straight joint-space lines between its waypoints; its end effector then
follows a curve, not the Cartesian segment. :func:`ee_path_check` bounds how far that curve
leaves a segment ``a → b`` (or a point, ``a == b``) at **every** point of the executed lines,
not only at the waypoints: the end-effector point moves at most ``D = Δt Σ_j L_j |Δq_j|`` over
an interval of a line (:func:`~swarmplan.collision.bounds.ee_lever_arms`), and the distance to a
convex set changes no faster than the point moves, so on an interval with end deviations
``e_a``, ``e_b``

    e(t) ≤ min(e_a + x, e_b + D − x) ≤ (e_a + e_b + D) / 2.

Every line is sampled so that ``D ≤ tolerance / 4``, and intervals whose bound exceeds the
tolerance are halved up to :data:`~swarmplan.collision.motion.MAX_BISECTIONS` times; a path is
within tolerance only when every interval's bound is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.collision.motion import MAX_BISECTIONS, motion_samples, segment_travel
from swarmplan.geometry import point_segment_distance


@dataclass(frozen=True)
class EEPathCheck:
    """How far the end effector leaves a segment along a joint-space polyline.

    Attributes:
        within: The end effector stays within ``tolerance`` of the segment at every point of the
            executed joint-space lines (proven; see the module docstring).
        max_deviation: Largest distance from the segment over the samples [m].
        deviation_bound: Proven upper bound on that distance everywhere [m].
        first_violation: ``(segment, t)`` of the first place not proven within tolerance, or
            ``None``.
        length: End-effector path length, the sum of the chords between samples [m] (a lower
            bound that tends to the arc length; the samples are at most ``tolerance / 4`` of
            travel apart).
        samples: Number of configurations evaluated.
    """

    within: bool
    max_deviation: float
    deviation_bound: float
    first_violation: tuple[int, float] | None
    length: float
    samples: int


def ee_path_check(
    robot,
    levers: np.ndarray,
    waypoints: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    tolerance: float,
) -> EEPathCheck:
    """Check that the end effector stays within ``tolerance`` of the segment ``a → b``.

    Args:
        robot: The :class:`~swarmplan.robot.Robot` (its ``fk_batch`` gives the end effector).
        levers: :func:`~swarmplan.collision.bounds.ee_lever_arms` of the robot, shape (nq,).
        waypoints: Configurations, shape (M, nq) [rad or m], executed as straight joint lines.
        a: Start of the segment [m].
        b: End of the segment [m] (``a`` itself for a point: a motion that stays at a target).
        tolerance: Largest distance allowed [m] (positive).
    """
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    a, b = np.asarray(a, float), np.asarray(b, float)
    Q, seg, t = motion_samples(W, levers, tolerance / 4.0)
    P = robot.fk_batch(Q)
    dev = point_segment_distance(P, a, b)
    length = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())
    samples = len(Q)
    max_dev = float(dev.max())
    if max_dev > tolerance:
        i = int(np.flatnonzero(dev > tolerance)[0])
        return EEPathCheck(False, max_dev, np.inf, (int(seg[i]), float(t[i])), length, samples)
    if len(Q) == 1:
        return EEPathCheck(True, max_dev, max_dev, None, length, samples)
    travel = segment_travel(W, levers)
    s_iv, ta, tb = seg[1:], np.where(seg[1:] == seg[:-1], t[:-1], 0.0), t[1:]
    ea, eb = dev[:-1], dev[1:]
    proven = 0.0
    for _ in range(MAX_BISECTIONS + 1):
        bound = 0.5 * (ea + eb + travel[s_iv] * (tb - ta))
        weak = bound > tolerance
        proven = max(proven, float(bound[~weak].max(initial=0.0)))
        if not weak.any():
            return EEPathCheck(True, max_dev, proven, None, length, samples)
        s_iv, ta, tb, ea, eb = s_iv[weak], ta[weak], tb[weak], ea[weak], eb[weak]
        tm = 0.5 * (ta + tb)
        em = point_segment_distance(
            robot.fk_batch(W[s_iv] + tm[:, None] * (W[s_iv + 1] - W[s_iv])), a, b
        )
        samples += len(tm)
        max_dev = max(max_dev, float(em.max()))
        if max_dev > tolerance:
            over = np.flatnonzero(em > tolerance)
            i = int(over[np.lexsort((tm[over], s_iv[over]))[0]])
            return EEPathCheck(
                False, max_dev, np.inf, (int(s_iv[i]), float(tm[i])), length, samples
            )
        s_iv = np.concatenate([s_iv, s_iv])
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        ea, eb = np.concatenate([ea, em]), np.concatenate([em, eb])
    bound = 0.5 * (ea + eb + travel[s_iv] * (tb - ta))
    i = int(np.lexsort((ta, s_iv))[0])
    return EEPathCheck(
        False, max_dev, float(bound.max()), (int(s_iv[i]), float(ta[i])), length, samples
    )


def ee_path_length(robot, levers: np.ndarray, waypoints: np.ndarray, step: float = 1e-3) -> float:
    """The end effector's path length along a joint-space polyline [m].

    The sum of the chords between samples at most ``step`` of end-effector travel apart: a lower
    bound of the arc length, within ``step``-scale chord errors of it.
    """
    Q, _, _ = motion_samples(np.atleast_2d(waypoints), levers, step)
    return float(np.linalg.norm(np.diff(robot.fk_batch(Q), axis=0), axis=1).sum())
