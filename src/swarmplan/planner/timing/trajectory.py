"""The timed plan: every motion at rest at both ends, dwells at the targets, the cycle time.

:class:`Trajectory` is what the trajectory stage (:mod:`~swarmplan.planner.timing.timed_plan`)
returns and :class:`~swarmplan.planner.result.Plan` carries; :class:`MotionTiming` is one
motion of it, :class:`Rejected` a smooth path that failed its check.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from swarmplan.planner.timing.timed_motion import JointLimits, TimedMotion


@dataclass(frozen=True)
class Rejected:
    """A smooth timed path that failed its check.

    Attributes:
        method: ``toppra-spline`` or ``toppra-blend``.
        budget_rad: The deviation budget it was made with [rad].
        duration_s: Its duration [s].
        reason: Why it was rejected, one line.
    """

    method: str
    budget_rad: float
    duration_s: float
    reason: str


@dataclass(frozen=True)
class MotionTiming:
    """One motion of the plan, timed.

    Attributes:
        timed: The timed motion (rest to rest).
        start_s: When it starts within the cycle [s].
        dwell_s: Rest after it [s] (``[plan] dwell`` after a first arrival at a target, else 0).
        rejected: Smooth paths tried before it that failed their check, in the order tried.
        clearance_bound: Proven link–obstacle clearance along the executed path [m] (the
            motion's own for an exact method).
        line_error: Proven bound of the end effector's distance from its segment or target
            along the executed path [m]; ``nan`` for a free motion.
        checked_samples: Configurations of the smooth path re-checked (0: exact method).
    """

    timed: TimedMotion
    start_s: float
    dwell_s: float
    rejected: tuple[Rejected, ...]
    clearance_bound: float
    line_error: float
    checked_samples: int = 0

    @property
    def duration_s(self) -> float:
        """Duration of the motion [s]."""
        return self.timed.duration_s

    @property
    def method(self) -> str:
        """The timing method used (:mod:`swarmplan.planner.timing.methods`)."""
        return self.timed.method

    @property
    def end_s(self) -> float:
        """When the motion ends (its dwell starts) [s]."""
        return self.start_s + self.timed.duration_s


@dataclass(frozen=True)
class Trajectory:
    """The whole plan, timed: motions at rest at both ends, dwells at the targets.

    Attributes:
        limits: The joint limits it keeps.
        motions: The motions' timings, in execution order (the plan's motions).
        dwell_s: ``[plan] dwell`` [s].
        rate_hz: ``[plan] rate_hz``, the rate ``trajectory.csv`` is sampled at [Hz].
        allowance: ``δ`` of the smooth paths' checks [m] (module docstring).
        compute_time_s: Wall time of the parametrisation alone (every TOPP-RA and closed-form
            timing, the rejected ones included) [s].
        check_time_s: Wall time of the smooth paths' checks [s].
    """

    limits: JointLimits
    motions: tuple[MotionTiming, ...]
    dwell_s: float
    rate_hz: float
    allowance: float
    compute_time_s: float
    check_time_s: float

    @property
    def cycle_time_s(self) -> float:
        """Motions plus dwells [s]."""
        if not self.motions:
            return 0.0
        last = self.motions[-1]
        return last.end_s + last.dwell_s

    @property
    def motion_time_s(self) -> float:
        """Σ of the motions' durations [s]."""
        return float(sum(m.duration_s for m in self.motions))

    @property
    def dwell_time_s(self) -> float:
        """Σ of the dwells [s]."""
        return float(sum(m.dwell_s for m in self.motions))

    @cached_property
    def _starts(self) -> np.ndarray:
        return np.array([m.start_s for m in self.motions])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities, accelerations and motion index at cycle times ``t``.

        Args:
            t: Times from the start of the cycle [s]; before 0 the arm is at the first motion's
                start, after the cycle at the last motion's end, at rest.

        Returns:
            ``(q, qd, qdd, motion)``: (len(t), nq) each [rad, rad/s, rad/s² or m, m/s, m/s²]
            and the index of the motion being executed (or whose end the arm rests at).
        """
        t = np.asarray(t, dtype=float).ravel()
        k = np.clip(np.searchsorted(self._starts, t, side="right") - 1, 0, len(self.motions) - 1)
        nq = self.limits.nq
        q, qd, qdd = np.empty((len(t), nq)), np.empty((len(t), nq)), np.empty((len(t), nq))
        for index in np.unique(k):
            rows = k == index
            m = self.motions[index]
            q[rows], qd[rows], qdd[rows] = m.timed.sample(t[rows] - m.start_s)
        return q, qd, qdd, k

    def sample_uniform(
        self, rate_hz: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The trajectory at ``t = i / rate_hz``, ``i = 0 … ⌈cycle · rate_hz⌉``.

        The last sample is at or just after the end of the cycle (the arm at rest at its final
        configuration), so every sample is one period after the previous one.

        Args:
            rate_hz: Sampling rate [Hz] (default: :attr:`rate_hz`).

        Returns:
            ``(t, q, qd, qdd, motion)`` (see :meth:`sample`).
        """
        rate = self.rate_hz if rate_hz is None else float(rate_hz)
        t = np.arange(self.uniform_rows(rate)) / rate
        return (t, *self.sample(t))

    def uniform_rows(self, rate_hz: float | None = None) -> int:
        """Samples :meth:`sample_uniform` returns, ``⌈cycle · rate_hz⌉ + 1``, without making them.

        Args:
            rate_hz: Sampling rate [Hz] (default: :attr:`rate_hz`).
        """
        rate = self.rate_hz if rate_hz is None else float(rate_hz)
        if not rate > 0:
            raise ValueError(f"rate_hz must be positive, got {rate}")
        return int(np.ceil(self.cycle_time_s * rate - 1e-9)) + 1
