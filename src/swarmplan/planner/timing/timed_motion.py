"""The values of the timing stage: joint limits and a timed motion ``q(t)``.

:class:`JointLimits` (symmetric per-joint speed and acceleration) is what every timing method
takes; :class:`TimedMotion` is what it returns: a rest-to-rest ``q(t)`` along the checked
polyline (the exact methods) or along a smooth path near it (TOPP-RA), sampled by
:meth:`~TimedMotion.sample`, re-checked through :meth:`~TimedMotion.path_samples`, and written
at a fixed rate by :func:`sample_uniform`. How the methods build it and why:
:mod:`swarmplan.planner.timing.methods`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from swarmplan.planner.timing.law import PathTiming

if TYPE_CHECKING:  # toppra (2 s to import) loads only with the timing that uses it
    from swarmplan.planner.timing.toppra_paths import Geometry


def _limit(name: str, given: np.ndarray) -> np.ndarray:
    """A read-only float copy of one limit, or :class:`ValueError` naming what is wrong."""
    value = np.array(given, dtype=float)
    if value.ndim != 1 or value.size == 0:
        raise ValueError(f"JointLimits.{name} must be a 1-D array (nq,), got {value.shape}")
    bad = ~(np.isfinite(value) & (value > 0))
    if bad.any():
        raise ValueError(
            f"JointLimits.{name} must be positive and finite; joint(s) "
            f"{np.flatnonzero(bad).tolist()} have {value[bad].tolist()}"
        )
    value.flags.writeable = False
    return value


@dataclass(frozen=True)
class _JointLimitFields:
    """What :class:`JointLimits` stores, normalised by its constructor before it is built."""

    velocity: np.ndarray
    acceleration: np.ndarray


class JointLimits(_JointLimitFields):
    """Symmetric per-joint limits (frozen; the constructor keeps read-only float copies).

    Attributes:
        velocity: Maximum joint speed ``vmax`` [rad/s or m/s], shape (nq,), positive and finite.
        acceleration: Maximum joint acceleration ``amax`` [rad/s² or m/s²], shape (nq,),
            positive and finite.

    Raises:
        ValueError: If a limit is not a 1-D array of positive finite numbers, or the shapes
            differ.
    """

    def __init__(self, velocity: np.ndarray, acceleration: np.ndarray) -> None:
        v, a = _limit("velocity", velocity), _limit("acceleration", acceleration)
        if v.shape != a.shape:
            raise ValueError(
                f"JointLimits: velocity has shape {v.shape} but acceleration has {a.shape}"
            )
        super().__init__(v, a)

    @property
    def nq(self) -> int:
        """Number of joints."""
        return self.velocity.size

    def scaled(self, factor: float) -> JointLimits:
        """Both limits multiplied by ``factor``."""
        return JointLimits(self.velocity * factor, self.acceleration * factor)


@dataclass(frozen=True)
class TimedMotion:
    """A timed motion from rest to rest.

    Attributes:
        duration_s: Duration [s].
        method: How it was timed (see the module docstring).
        max_deviation_rad: Largest joint-space distance of the timed path from the polyline
            [rad]; 0 for methods that follow the polyline exactly (sampled for the spline).
        max_waypoint_error_rad: Largest distance from an interior waypoint to the timed path
            [rad]: ~1e-16 for the spline and the exact methods (they pass through every
            waypoint); for the blend the distance from each corner to its arc, which is larger
            than the deviation (``r (1/cos(θ/2) − 1)`` against ``r (1 − cos(θ/2))``).
        compute_time_s: Wall time spent timing the motion [s].
        n_gridpoints: TOPP-RA gridpoints of the final run (0 for closed-form methods).
    """

    duration_s: float
    method: str
    max_deviation_rad: float
    max_waypoint_error_rad: float
    compute_time_s: float
    n_gridpoints: int
    _timing: PathTiming = field(repr=False, compare=False)
    _corners: np.ndarray = field(repr=False, compare=False)
    _geometry: Geometry | None = field(default=None, repr=False, compare=False)

    @property
    def exact(self) -> bool:
        """Whether the timed path is the polyline itself (its lines were checked)."""
        return self._geometry is None

    @property
    def in_polyline_hull(self) -> bool:
        """Whether the timed path stays in the convex hull of consecutive waypoints.

        True for the exact methods and the blend; not for the spline, which may overshoot.
        """
        return self._geometry is None or self._geometry.in_hull

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities and accelerations at times ``t``.

        Args:
            t: Times [s] (flattened); outside ``[0, duration_s]`` the motion holds its start or
                end at rest.

        Returns:
            ``(q, qd, qdd)``, each (len(t), nq) [rad, rad/s, rad/s²]: exactly the first (last)
            waypoint with zero velocity and acceleration at ``t ≤ 0`` (``t ≥ duration_s``).
        """
        return self._timing.sample(t)

    def path_samples(self, weights: np.ndarray, allowance: float) -> tuple[np.ndarray, np.ndarray]:
        """Configurations along the timed path, close enough that its chords stand for it.

        For the exact methods these are the polyline's corners (the chords *are* the path).
        For a TOPP-RA path: samples such that every configuration of the path is within
        ``err`` (per joint) of the matching point of a chord between consecutive samples, with
        ``err @ weights ≤ allowance``
        (:func:`~swarmplan.planner.timing.toppra_paths.chord_samples`).

        Args:
            weights: Per joint, how far a point of the arm moves per unit of joint motion
                [m/rad] (lever arms).
            allowance: Largest such distance in the workspace [m].

        Returns:
            ``(Q, err)``: samples (K, nq) from the first waypoint to the last, and per chord
            the joint-wise bound (K − 1, nq) [rad] (zeros for the exact methods).
        """
        if self._geometry is None:
            C = self._corners
            return C.copy(), np.zeros((max(len(C) - 1, 0), C.shape[1]))
        from swarmplan.planner.timing.toppra_paths import chord_samples

        Q, err = chord_samples(self._geometry, weights, allowance)
        Q[0], Q[-1] = self._corners[0], self._corners[-1]
        return Q, err


def sample_uniform(
    motion: TimedMotion, rate_hz: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sample a motion at a fixed rate, including both ends.

    Args:
        motion: The timed motion.
        rate_hz: Sampling rate [Hz].

    Returns:
        ``(t, q, qd, qdd)``: times ``0, 1/rate_hz, 2/rate_hz, …`` and ``duration_s`` (appended
        unless it is within 1e-9 s of the last one, which it then replaces) [s], and the
        samples, each (len(t), nq).
    """
    if not rate_hz > 0:
        raise ValueError(f"rate_hz must be positive, got {rate_hz}")
    T = motion.duration_s
    t = np.arange(int(np.floor(T * rate_hz)) + 1) / rate_hz
    if T - t[-1] > 1e-9:
        t = np.append(t, T)
    else:
        t[-1] = T
    return (t, *motion.sample(t))
