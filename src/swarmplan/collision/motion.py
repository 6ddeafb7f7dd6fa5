"""Joint-space motions checked with the whole arm, with a clearance bound proven between samples.

A motion is a polyline of configurations executed as straight joint-space lines,
``q(t) = q_a + t Δq``. No point of any link moves faster than ``Σ_j L_j |q̇_j|``, with ``L_j``
the joint's lever arm (:func:`swarmplan.collision.bounds.lever_arms`, which derives the bound),
so between two samples of one line no point travels more than ``D = Δt Σ_j L_j |Δq_j|``.

**Proven clearance.** The clearance ``c(t)`` (smallest link–obstacle distance) changes no faster
than the points move, so on an interval with end clearances ``c_a``, ``c_b`` and travel ``D``,

    c(t) ≥ max(c_a − x, c_b − (D − x)) ≥ (c_a + c_b − D) / 2      (x: travel from the a end)

(:func:`interval_bounds`). :func:`motion_clear` samples every line so that ``D ≤ step``
(``step = link_margin / 2``, at least :data:`MIN_STEP`, 1 mm for a zero margin;
:func:`motion_samples`), checks every sample
with the whole arm, and then splits every interval whose bound is below ``link_margin`` at its
midpoint, up to :data:`MAX_BISECTIONS` times. A motion is clear only when every sample is clear
and every interval's bound reaches ``link_margin``: the clearance is then at least
``link_margin`` at *every* point of the motion, not only at the samples, so a check at any other
density finds no point closer (:attr:`MotionCheck.clearance_bound` is that proven minimum).
A motion whose bound cannot be proven within the bisections is reported as not clear.

**Without distances.** A sample clear of the obstacles by ``link_margin + step / 2`` (coal's
collision test with that security margin,
:meth:`~swarmplan.collision.arm.ArmChecker.clear_inflated`) keeps ``link_margin`` over the half
step of travel on either side of it; so a polyline whose samples, at most ``step`` of travel
apart, are all clear of the inflated margin is proven clear with no distance computed.
:func:`motion_clear_fast`, for the many checks of candidate motions, does this coarse to fine: at
a step ``2**k`` times larger, with the margins inflated by as much, then again at finer steps
only where the coarse test fails; it falls back to :func:`motion_clear` where the finest test
fails, which is only near the obstacles.

**Self-collision.** The arm checker gives its self pairs a margin of ``step``
(:class:`~swarmplan.collision.arm.ArmChecker`), and samples are at most ``step`` of travel
apart. Two points of the arm move at most ``step`` relative to each other from the nearer
sample, so links more than ``step`` apart at every sample never touch in between.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.errors import InputError
from swarmplan.io.memory import budget_bytes, format_bytes

DEFAULT_STEP = 1e-3
"""Largest point displacement between samples when ``link_margin`` is 0 [m]."""

MIN_STEP = 5e-5
"""Smallest sampling step [m] (a ``link_margin`` under 0.1 mm). Decision: a finer step proves
nothing more (short intervals are bisected anyway), and 1e-9 mm asked 13.8 TiB for one motion;
the self and inflated margins follow the step, so every proof holds."""

MAX_BISECTIONS = 12
"""How many times an interval whose clearance bound is below ``link_margin`` may be halved."""

SAMPLE_COPIES = 4
"""Copies of a motion's samples alive at once in its check (the memory estimate's factor)."""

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
    travels = segment_travel(W, levers)
    counts = np.maximum(1, np.ceil(travels / step))
    _check_samples(float(counts.sum()), W.shape[1], float(travels.sum()), step)
    Qs, segs, ts = [W[:1]], [np.zeros(1, int)], [np.zeros(1)]
    for s, count in enumerate(counts):
        n = int(count)
        t = np.arange(1, n + 1) / n
        Qs.append(W[s] + t[:, None] * (W[s + 1] - W[s]))
        segs.append(np.full(n, s))
        ts.append(t)
    return np.concatenate(Qs), np.concatenate(segs), np.concatenate(ts)


def _check_samples(count: float, nq: int, travel: float, step: float) -> None:
    """Refuse (exit 2) a motion whose samples would not fit in the memory budget."""
    need = count * (nq + 2) * 8.0 * SAMPLE_COPIES
    if need <= budget_bytes():
        return
    raise InputError(
        f"checking a motion that sweeps {travel:.4g} m of link travel at a {step * 1e3:.3g} mm "
        f"step takes {count:.3g} samples, about {format_bytes(need)}, more than the memory "
        f"budget ({format_bytes(budget_bytes())}, --max-memory); raise the link "
        "margin (the step is half of it) or check that the arm's lengths are in the scene's unit",
        field="collision.link_margin",
    )


def motion_step(link_margin: float) -> float:
    """The sampling step [m]: ``link_margin / 2``, at least :data:`MIN_STEP`; 1 mm at margin 0."""
    return max(link_margin / 2.0, MIN_STEP) if link_margin > 0 else DEFAULT_STEP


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

    Work is spent where it decides: every sample is checked with coal's booleans (a collision
    ends the check), every sample gets the vectorised lower bound of its clearance
    (:meth:`~swarmplan.collision.arm.ArmChecker.clearance_bounds`, no GJK), and only the samples
    at the ends of intervals whose bound does not reach ``link_margin`` are measured exactly
    (and, if that is still not enough, the intervals are bisected). Lower bounds in place of
    clearances keep every interval bound valid; the reported minimum is made exact.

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
    clear = checker.check_batch(Q, distances=False).clear
    bad = np.flatnonzero(~clear)
    if bad.size:
        i = int(bad[0])
        first = _collision(checker, Q[i], int(seg[i]), float(t[i]), True)
        c = checker.check_batch(Q[i][None]).min_distance
        return MotionCheck(False, float(c[0]), -np.inf, first, len(Q), step)
    if not checker.obstacles:
        return MotionCheck(True, np.inf, np.inf, None, len(Q), step)
    samples = _Samples(checker, W, Q, seg, t)
    samples.measure(np.flatnonzero(samples.c <= margin + BOUND_TOLERANCE))
    lo, hi = np.arange(len(Q) - 1), np.arange(1, len(Q))
    travel = segment_travel(W, checker.lever_arms)
    for _ in range(2 * MAX_BISECTIONS + 2):
        bound = samples.bounds(lo, hi, travel)
        weak = bound < margin - BOUND_TOLERANCE
        if not weak.any():
            proven = float(bound.min()) if len(bound) else float(samples.c.min())
            return MotionCheck(True, samples.exact_min(), proven, None, samples.count, step)
        ends = np.unique(np.concatenate([lo[weak], hi[weak]]))
        ends = ends[~samples.exact[ends]]
        if ends.size:  # measure the ends first: the bound may have been what was weak
            samples.measure(ends)
            continue
        hit, mids = samples.bisect(lo[weak], hi[weak])
        if hit is not None:
            q, segment, t_hit = hit
            first = _collision(checker, q, segment, t_hit, True)
            return MotionCheck(False, samples.exact_min(), -np.inf, first, samples.count, step)
        keep = ~weak
        lo = np.concatenate([lo[keep], lo[weak], mids])
        hi = np.concatenate([hi[keep], mids, hi[weak]])
    bound = samples.bounds(lo, hi, travel)
    k = int(np.argmin(bound))
    q = samples.Q[lo[k]]
    first = _collision(checker, q, int(samples.seg[hi[k]]), float(samples.t[lo[k]]), False)
    return MotionCheck(False, samples.exact_min(), float(bound.min()), first, samples.count, step)


class _Samples:
    """The samples of one motion check: configurations, where they are, what is known of them."""

    def __init__(self, checker, W, Q, seg, t) -> None:
        self.checker, self.W = checker, W
        self.Q, self.seg, self.t = Q, seg, t
        self.c = checker.clearance_bounds(Q)  # lower bounds until measured
        self.exact = np.zeros(len(Q), dtype=bool)

    @property
    def count(self) -> int:
        return len(self.Q)

    def measure(self, idx: np.ndarray) -> None:
        """Replace the lower bounds of samples ``idx`` by their exact clearances."""
        if idx.size:
            self.c[idx] = self.checker.check_batch(self.Q[idx]).min_distance
            self.exact[idx] = True

    def span(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Parameter length of intervals (lo, hi) on ``hi``'s segment.

        (``lo`` may be the last sample of the previous segment.)
        """
        return self.t[hi] - np.where(self.seg[lo] == self.seg[hi], self.t[lo], 0.0)

    def bounds(self, lo: np.ndarray, hi: np.ndarray, travel: np.ndarray) -> np.ndarray:
        return interval_bounds(self.c[lo], self.c[hi], travel[self.seg[hi]] * self.span(lo, hi))

    def bisect(self, lo: np.ndarray, hi: np.ndarray):
        """Add the midpoints of intervals (lo, hi), measured; the first collision, if any."""
        s = self.seg[hi]
        tm = self.t[hi] - 0.5 * self.span(lo, hi)
        Qm = self.W[s] + tm[:, None] * (self.W[s + 1] - self.W[s])
        check = self.checker.check_batch(Qm)
        hit = np.flatnonzero(~check.clear)
        if hit.size:
            i = int(hit[np.lexsort((tm[hit], s[hit]))[0]])
            return (Qm[i], int(s[i]), float(tm[i])), None
        base = len(self.Q)
        self.Q = np.vstack([self.Q, Qm])
        self.seg, self.t = np.concatenate([self.seg, s]), np.concatenate([self.t, tm])
        self.c = np.concatenate([self.c, check.min_distance])
        self.exact = np.concatenate([self.exact, np.ones(len(Qm), dtype=bool)])
        return None, base + np.arange(len(Qm))

    def exact_min(self) -> float:
        """The smallest clearance over the samples, measured exactly where it could be lower."""
        if not self.exact.any():
            self.measure(np.array([int(np.argmin(self.c))]))
        while True:
            m = float(self.c[self.exact].min())
            below = np.flatnonzero(~self.exact & (self.c < m))
            if not below.size:
                return m
            self.measure(below)


COARSEST_FAST_STEP = 0.032
"""The coarsest sampling step :func:`motion_clear_fast` starts from, about [m]."""

FAST_LEVEL_STRIDE = 3
"""Levels between two passes of :func:`motion_clear_fast` (each refines the step 2**3 times)."""


def fast_levels(step: float) -> tuple[int, ...]:
    """Sampling levels of :func:`motion_clear_fast`, coarse to fine, ending at 0.

    Level ``k`` samples at ``step · 2**k``; the first is the largest not above
    :data:`COARSEST_FAST_STEP`, then every :data:`FAST_LEVEL_STRIDE` down to ``step`` itself.
    """
    top = max(0, int(np.floor(np.log2(COARSEST_FAST_STEP / step))))
    return (*range(top, 0, -FAST_LEVEL_STRIDE), 0)


def motion_clear_fast(checker, waypoints: np.ndarray) -> tuple[bool, int]:
    """Whether a polyline is proven clear, and the first segment that is not (-1 if none).

    Coarse to fine (:func:`fast_levels`): the polyline is sampled at a coarse step ``S`` and
    every sample tested with margins inflated for it
    (:meth:`~swarmplan.collision.arm.ArmChecker.clear_inflated`); an interval between two
    samples that both pass is proven (every point of it is within ``S / 2`` of travel of one of
    them), and only the others are sampled again at the next, finer step. Far from obstacles a
    motion is proven with a few per cent of the samples. At every level the failing samples get
    the plain test too (margins not inflated): one that fails it is a configuration of the
    motion closer than the margins, so the motion is not clear, and its segment is returned at
    once (a failing segment, not necessarily the first). A blocked motion is thus rejected at
    the coarsest level that lands a sample in the obstacle, without the finer levels (profile,
    2026-12-21: on five paper targets, where shortcutting tries many blocked edges, the order
    and selection stages went from 5.5 and 6.0 s to 3.1 and 3.7 s, the same plan). Where the
    finest level still has unproven intervals and every sample passes the plain test, the exact
    check (:func:`motion_clear`) decides, so a motion that only comes close is not rejected.

    Args:
        checker: An :class:`~swarmplan.collision.arm.ArmChecker`.
        waypoints: Configurations, shape (M, nq) [rad or m].
    """
    W = np.atleast_2d(np.asarray(waypoints, dtype=float))
    # polylines still to prove, each point with the segment of W it lies on (a point ending a
    # piece's line k is labelled with that line's segment)
    pieces = [(W, np.concatenate(([0], np.arange(len(W) - 1))))]
    for level in fast_levels(checker.inflated_step(0)):
        step = checker.inflated_step(level)
        sampled = []
        for P, label in pieces:
            Q, line, _ = motion_samples(P, checker.lever_arms, step)
            new = label[np.minimum(line + 1, len(P) - 1)]
            new[0] = label[0]
            sampled.append((Q, new))
        Q_all = np.concatenate([Q for Q, _ in sampled])
        ok = checker.clear_inflated(Q_all, level)
        failed = np.flatnonzero(~ok)
        if failed.size:  # a failing sample that fails the plain margins too rejects at once
            plain = checker.check_batch(Q_all[failed], distances=False).clear
            if not plain.all():
                labels = np.concatenate([label for _, label in sampled])
                return False, int(labels[failed[np.argmin(plain)]])
        pieces, start = [], 0
        for Q, label in sampled:
            good = ok[start : start + len(Q)]
            start += len(Q)
            pieces += _unproven_runs(Q, label, good)
        if not pieces:
            return True, -1
    check = motion_clear(checker, W)
    return check.clear, -1 if check.first_collision is None else check.first_collision.segment


def _unproven_runs(
    Q: np.ndarray, label: np.ndarray, good: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Runs of samples joined by unproven intervals (an end failed), with their labels."""
    if len(Q) == 1:
        return [] if good[0] else [(Q, label)]
    bad = ~(good[:-1] & good[1:])  # per interval
    runs, k = [], 0
    while k < len(bad):
        if not bad[k]:
            k += 1
            continue
        end = k
        while end + 1 < len(bad) and bad[end + 1]:
            end += 1
        runs.append((Q[k : end + 2], label[k : end + 2]))
        k = end + 1
    return runs
