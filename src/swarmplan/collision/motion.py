"""Joint-space motions: interpolation with a proven sampling density, checked with the whole arm.

Density bound. Between two configurations the joints move linearly, ``q(s) = q_a + s Δq``, and
no point of any link moves faster than ``Σ_j L_j |q̇_j|``, with ``L_j`` the joint's lever arm
(:func:`swarmplan.collision.arm.lever_arms`, which derives the bound). So between two samples
``Δs`` apart no point of any link travels more than ``Δs Σ_j L_j |Δq_j|``.
:func:`motion_samples` picks ``n = ⌈Σ_j L_j |Δq_j| / step⌉`` intervals per segment with
``step = link_margin / 2`` (1 mm when the margin is 0), so no point moves more than ``step``
between samples.

Consequence: every point between two samples is within ``step / 2`` of where it is at one of them,
so the clearance anywhere along the motion is at least ``min_clearance − step / 2``
(:attr:`MotionCheck.clearance_bound`); with all samples more than ``link_margin`` clear the arm
keeps at least ``¾ link_margin`` everywhere and cannot tunnel through an obstacle, however thin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_STEP = 1e-3
"""Largest point displacement between samples when ``link_margin`` is 0 [m]."""


@dataclass(frozen=True)
class MotionCollision:
    """The first sample of a motion that is not clear.

    Attributes:
        segment: Index of the polyline segment (waypoint ``segment`` → ``segment + 1``).
        t: Interpolation parameter on that segment, in [0, 1].
        q: The configuration [rad or m].
        link: The colliding (or closest) link.
        obstacle: The obstacle; for a self-collision, the other link.
        self_collision: Whether both are links of the arm.
    """

    segment: int
    t: float
    q: np.ndarray
    link: str
    obstacle: str
    self_collision: bool


@dataclass(frozen=True)
class MotionCheck:
    """Whole-arm check of a joint-space polyline.

    Attributes:
        clear: Every sample is clear (see :class:`~swarmplan.collision.arm.ConfigCheck`).
        min_clearance: Smallest link–obstacle clearance over the samples [m].
        clearance_bound: Proven lower bound on the clearance between samples,
            ``min_clearance − step / 2`` [m].
        first_collision: The first sample that is not clear, or ``None``.
        samples: Number of configurations checked.
        step: Largest displacement of any link point between consecutive samples [m].
    """

    clear: bool
    min_clearance: float
    clearance_bound: float
    first_collision: MotionCollision | None
    samples: int
    step: float


def motion_samples(
    waypoints: np.ndarray, levers: np.ndarray, step: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples of a joint-space polyline so no link point moves more than ``step`` between two.

    Args:
        waypoints: Configurations, shape (M, nq), M ≥ 1 [rad or m].
        levers: :func:`~swarmplan.collision.arm.lever_arms` of the robot, shape (nq,).
        step: Largest point displacement between consecutive samples [m].

    Returns:
        ``(Q, segment, t)``: the samples (K, nq), each sample's segment index (K,) and its
        parameter on that segment (K,). The first waypoint is sample 0 (segment 0, t = 0).
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    if step <= 0:
        raise ValueError(f"step must be positive, got {step}")
    Qs, segs, ts = [W[:1]], [np.zeros(1, int)], [np.zeros(1)]
    for s in range(len(W) - 1):
        dq = W[s + 1] - W[s]
        travel = float(np.abs(dq) @ levers)
        n = max(1, int(np.ceil(travel / step)))
        t = np.arange(1, n + 1) / n
        Qs.append(W[s] + t[:, None] * dq)
        segs.append(np.full(n, s))
        ts.append(t)
    return np.concatenate(Qs), np.concatenate(segs), np.concatenate(ts)


def motion_step(link_margin: float) -> float:
    """The sampling step of the issue's rule: ``link_margin / 2``, or 1 mm for a zero margin [m]."""
    return link_margin / 2.0 if link_margin > 0 else DEFAULT_STEP


def motion_clear(checker, waypoints: np.ndarray) -> MotionCheck:
    """Check the whole arm along a joint-space polyline (linear interpolation between waypoints).

    Args:
        checker: An :class:`~swarmplan.collision.arm.ArmChecker`.
        waypoints: Configurations, shape (M, nq) [rad or m].

    Returns:
        The check: first colliding sample (segment, parameter, link, obstacle) and the minimum
        clearance along the motion.
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    if W.ndim != 2 or W.shape[1] != checker.robot.nq:
        raise ValueError(f"expected waypoints of shape (M, {checker.robot.nq}), got {W.shape}")
    step = motion_step(checker.link_margin)
    Q, seg, t = motion_samples(W, checker.lever_arms, step)
    result = checker.check_batch(Q)
    bad = np.flatnonzero(~result.clear)
    first = None
    if bad.size:
        i = int(bad[0])
        c = checker.check(Q[i])
        first = MotionCollision(
            int(seg[i]), float(t[i]), Q[i].copy(), c.link, c.obstacle, c.self_collision
        )
    min_clearance = float(np.min(result.min_distance))
    return MotionCheck(
        clear=not bad.size,
        min_clearance=min_clearance,
        clearance_bound=min_clearance - step / 2.0,
        first_collision=first,
        samples=len(Q),
        step=step,
    )
