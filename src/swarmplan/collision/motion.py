"""Joint-space motions checked with the whole arm, with a clearance bound proven between samples.

A motion is a polyline of configurations executed as straight joint-space lines,
``q(t) = q_a + t Δq``. No point of any link moves faster than ``Σ_j L_j |q̇_j|``, with ``L_j``
the joint's lever arm (:func:`swarmplan.collision.bounds.lever_arms`, which derives the bound),
so between two samples of one line no point travels more than ``D = Δt Σ_j L_j |Δq_j|``.

**Proven clearance.** The clearance ``c(t)`` (smallest link–obstacle distance) changes no faster
than the points move, so on an interval with end clearances ``c_a``, ``c_b`` and travel ``D``,

    c(t) ≥ max(c_a − x, c_b − (D − x)) ≥ (c_a + c_b − D) / 2      (x: travel from the a end)

(:func:`interval_bounds`). :func:`motion_clear` samples every line so that ``D ≤ step``
(``step = link_margin / 2``, 1 mm for a zero margin; :func:`motion_samples`), checks every sample
with the whole arm, and then splits every interval whose bound is below ``link_margin`` at its
midpoint, up to :data:`MAX_BISECTIONS` times. A motion is clear only when every sample is clear
and every interval's bound reaches ``link_margin``: the clearance is then at least
``link_margin`` at *every* point of the motion, not only at the samples, so a check at any other
density finds no point closer (:attr:`MotionCheck.clearance_bound` is that proven minimum).
A motion whose bound cannot be proven within the bisections is reported as not clear.

**Self-collision.** The arm checker gives its self pairs a margin of ``step``
(:class:`~swarmplan.collision.arm.ArmChecker`), and samples are at most ``step`` of travel
apart. Two points of the arm move at most ``step`` relative to each other from the nearer
sample, so links more than ``step`` apart at every sample never touch in between.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_STEP = 1e-3
"""Largest point displacement between samples when ``link_margin`` is 0 [m]."""

MAX_BISECTIONS = 12
"""How many times an interval whose clearance bound is below ``link_margin`` may be halved."""

BOUND_TOLERANCE = 1e-9
"""A bound this far below ``link_margin`` still counts as reaching it [m] (coal's collision test
with a security margin and its distance query agree to about this)."""


@dataclass(frozen=True)
class MotionCollision:
    """The first place of a motion that is not clear.

    Attributes:
        segment: Index of the polyline segment (waypoint ``segment`` → ``segment + 1``).
        t: Interpolation parameter on that segment, in [0, 1].
        q: The configuration [rad or m].
        link: The colliding (or closest) link.
        obstacle: The obstacle; for a self-collision, the other link.
        self_collision: Whether both are links of the arm.
        proven: ``False`` when no sample collides but the clearance between two samples could
            not be proven to reach ``link_margin`` (then ``q`` is the closer end).
    """

    segment: int
    t: float
    q: np.ndarray
    link: str
    obstacle: str
    self_collision: bool
    proven: bool = True


@dataclass(frozen=True)
class MotionCheck:
    """Whole-arm check of a joint-space polyline.

    Attributes:
        clear: Every point of the motion keeps ``link_margin`` from the obstacles (proven, see
            the module docstring) and the arm never touches itself.
        min_clearance: Smallest link–obstacle clearance over the samples [m].
        clearance_bound: Proven lower bound on the clearance at every point of the motion [m].
        first_collision: The first place that is not clear, or ``None``.
        samples: Number of configurations checked.
        step: Largest displacement of any link point between consecutive initial samples [m].
    """

    clear: bool
    min_clearance: float
    clearance_bound: float
    first_collision: MotionCollision | None
    samples: int
    step: float


def segment_travel(waypoints: np.ndarray, levers: np.ndarray) -> np.ndarray:
    """Bound on how far any point moves along each joint-space line, shape (M − 1,) [m].

    Args:
        waypoints: Configurations, shape (M, nq) [rad or m].
        levers: Per-joint lever arms [m/rad] (or 1 for a prismatic joint), shape (nq,).
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    return np.abs(np.diff(W, axis=0)) @ levers


def motion_samples(
    waypoints: np.ndarray, levers: np.ndarray, step: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples of a joint-space polyline so no link point moves more than ``step`` between two.

    Args:
        waypoints: Configurations, shape (M, nq), M ≥ 1 [rad or m].
        levers: :func:`~swarmplan.collision.bounds.lever_arms` of the robot, shape (nq,).
        step: Largest point displacement between consecutive samples [m].

    Returns:
        ``(Q, segment, t)``: the samples (K, nq), each sample's segment index (K,) and its
        parameter on that segment (K,). The first waypoint is sample 0 (segment 0, t = 0); every
        waypoint is a sample.
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    if step <= 0:
        raise ValueError(f"step must be positive, got {step}")
    Qs, segs, ts = [W[:1]], [np.zeros(1, int)], [np.zeros(1)]
    for s, travel in enumerate(segment_travel(W, levers)):
        n = max(1, int(np.ceil(travel / step)))
        t = np.arange(1, n + 1) / n
        Qs.append(W[s] + t[:, None] * (W[s + 1] - W[s]))
        segs.append(np.full(n, s))
        ts.append(t)
    return np.concatenate(Qs), np.concatenate(segs), np.concatenate(ts)


def motion_step(link_margin: float) -> float:
    """The sampling step: ``link_margin / 2``, or 1 mm for a zero margin [m]."""
    return link_margin / 2.0 if link_margin > 0 else DEFAULT_STEP


def interval_bounds(c_a: np.ndarray, c_b: np.ndarray, travel: np.ndarray) -> np.ndarray:
    """Lower bound of a 1-Lipschitz quantity on intervals from its end values and the travel.

    ``min over the interval ≥ (c_a + c_b − travel) / 2`` for any quantity that changes no faster
    than the points move (a distance to an obstacle, say).
    """
    return 0.5 * (np.asarray(c_a) + np.asarray(c_b) - np.asarray(travel))


def _collision(checker, q: np.ndarray, segment: int, t: float, proven: bool) -> MotionCollision:
    c = checker.check(q)
    return MotionCollision(segment, t, q.copy(), c.link, c.obstacle, c.self_collision, proven)


def motion_clear(checker, waypoints: np.ndarray) -> MotionCheck:
    """Check the whole arm along a joint-space polyline (straight lines between waypoints).

    Args:
        checker: An :class:`~swarmplan.collision.arm.ArmChecker`.
        waypoints: Configurations, shape (M, nq) [rad or m].

    Returns:
        The check: clear only when the clearance is proven to reach ``link_margin`` everywhere;
        otherwise the first colliding sample (segment, parameter, link, obstacle), or the first
        interval whose bound stays below ``link_margin``.
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    if W.ndim != 2 or W.shape[1] != checker.robot.nq:
        raise ValueError(f"expected waypoints of shape (M, {checker.robot.nq}), got {W.shape}")
    margin = checker.link_margin
    step = motion_step(margin)
    Q, seg, t = motion_samples(W, checker.lever_arms, step)
    result = checker.check_batch(Q)
    samples = len(Q)
    min_clearance = float(np.min(result.min_distance))
    bad = np.flatnonzero(~result.clear)
    if bad.size:
        i = int(bad[0])
        first = _collision(checker, Q[i], int(seg[i]), float(t[i]), True)
        return MotionCheck(False, min_clearance, -np.inf, first, samples, step)
    if len(Q) == 1 or not checker.obstacles:
        return MotionCheck(True, min_clearance, min_clearance, None, samples, step)
    travel = segment_travel(W, checker.lever_arms)
    # Intervals between consecutive samples lie in one segment: (segment, t_a, t_b, c_a, c_b).
    s_iv, ta, tb = seg[1:], np.where(seg[1:] == seg[:-1], t[:-1], 0.0), t[1:]
    ca, cb = result.min_distance[:-1], result.min_distance[1:]
    proven = np.inf
    for _ in range(MAX_BISECTIONS + 1):
        bound = interval_bounds(ca, cb, travel[s_iv] * (tb - ta))
        weak = bound < margin - BOUND_TOLERANCE
        proven = min(proven, float(bound[~weak].min(initial=np.inf)))
        if not weak.any():
            return MotionCheck(True, min_clearance, proven, None, samples, step)
        s_iv, ta, tb, ca, cb = s_iv[weak], ta[weak], tb[weak], ca[weak], cb[weak]
        tm = 0.5 * (ta + tb)
        Qm = W[s_iv] + tm[:, None] * (W[s_iv + 1] - W[s_iv])
        mid = checker.check_batch(Qm)
        samples += len(Qm)
        min_clearance = min(min_clearance, float(np.min(mid.min_distance)))
        hit = np.flatnonzero(~mid.clear)
        if hit.size:
            order = np.lexsort((tm[hit], s_iv[hit]))  # the first along the motion
            i = int(hit[order[0]])
            first = _collision(checker, Qm[i], int(s_iv[i]), float(tm[i]), True)
            return MotionCheck(False, min_clearance, -np.inf, first, samples, step)
        cm = mid.min_distance
        s_iv = np.concatenate([s_iv, s_iv])
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        ca, cb = np.concatenate([ca, cm]), np.concatenate([cm, cb])
    bound = interval_bounds(ca, cb, travel[s_iv] * (tb - ta))
    order = np.lexsort((ta, s_iv))
    i = int(order[0])
    q = W[s_iv[i]] + ta[i] * (W[s_iv[i] + 1] - W[s_iv[i]])
    first = _collision(checker, q, int(s_iv[i]), float(ta[i]), False)
    return MotionCheck(False, min_clearance, float(bound.min()), first, samples, step)
