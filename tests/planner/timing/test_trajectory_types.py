"""Trajectory and MotionTiming: motions chained with dwells, the cycle, sampling the cycle.

A trajectory is assembled here from three timed motions that join end to start (a joint line, a
motion that does not move, a smooth polyline) with dwells after the first and the last; every
expected number (start times, the cycle, the sample times) is recomputed from the motions'
durations and the dwells.
"""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.planner.timing.methods import time_parametrize, trapezoid_direct
from swarmplan.planner.timing.timed_motion import JointLimits
from swarmplan.planner.timing.trajectory import MotionTiming, Trajectory

LIMITS = JointLimits(
    np.deg2rad([180.0, 180.0, 180.0, 225.0, 225.0]), np.deg2rad([360.0, 360.0, 360.0, 450.0, 450.0])
)
DWELLS = (0.5, 0.0, 0.25)


def chained(timed, dwells, rate_hz: float = 250.0) -> Trajectory:
    """The timed motions one after the other, each after the previous one's dwell."""
    steps = [m.duration_s + w for m, w in zip(timed, dwells, strict=True)]
    starts = np.concatenate([[0.0], np.cumsum(steps)])
    motions = tuple(
        MotionTiming(m, float(s), w, (), 1e-3, np.nan)
        for m, s, w in zip(timed, starts[:-1], dwells, strict=True)
    )
    return Trajectory(LIMITS, motions, 0.5, rate_hz, 5e-5, 0.0, 0.0)


@pytest.fixture(scope="module")
def legs():
    """Waypoints of the three motions: q0 → q1, rest at q1, q1 → ... → q3."""
    rng = np.random.default_rng(5)
    q0 = rng.uniform(-1.0, 1.0, 5)
    q1 = q0 + rng.uniform(-0.5, 0.5, 5)
    W = np.cumsum(np.vstack([q1, rng.uniform(-0.4, 0.4, (3, 5))]), axis=0)
    return [np.array([q0, q1]), np.array([q1, q1]), W]


@pytest.fixture(scope="module")
def trajectory(legs) -> Trajectory:
    timed = [
        trapezoid_direct(legs[0][0], legs[0][1], LIMITS),
        time_parametrize(legs[1], LIMITS),
        time_parametrize(legs[2], LIMITS, method="toppra-blend", max_deviation=0.02),
    ]
    return chained(timed, DWELLS)


def test_the_cycle_is_the_motions_and_the_dwells(trajectory):
    durations = [m.timed.duration_s for m in trajectory.motions]
    assert durations[1] == 0.0 and min(durations[0], durations[2]) > 0
    assert trajectory.cycle_time_s == pytest.approx(sum(durations) + sum(DWELLS), rel=1e-12)
    assert trajectory.motion_time_s == pytest.approx(sum(durations), rel=1e-12)
    assert trajectory.dwell_time_s == pytest.approx(sum(DWELLS), rel=1e-12)
    for m in trajectory.motions:
        assert m.end_s == m.start_s + m.timed.duration_s
        assert (m.duration_s, m.method) == (m.timed.duration_s, m.timed.method)
    assert Trajectory(LIMITS, (), 0.0, 250.0, 5e-5, 0.0, 0.0).cycle_time_s == 0.0


def test_sampling_finds_each_motion_and_rests_through_the_dwells(trajectory, legs):
    for k, (m, W) in enumerate(zip(trajectory.motions, legs, strict=True)):
        t = np.array([m.start_s, m.end_s, m.end_s + 0.5 * m.dwell_s])
        q, qd, _, index = trajectory.sample(t)
        np.testing.assert_allclose(q[0], W[0], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(q[1:], [W[-1], W[-1]])
        assert not qd[1:].any()
        if m.duration_s > 0:
            assert index[0] == k
    q, qd, qdd, index = trajectory.sample(np.array([-1.0, trajectory.cycle_time_s + 1.0]))
    np.testing.assert_array_equal(q, [legs[0][0], legs[-1][-1]])
    assert not (qd.any() or qdd.any())
    assert index.tolist() == [0, len(legs) - 1]


def test_the_chained_motions_keep_the_limits_across_their_joins(trajectory):
    dt = 1e-3
    t = np.arange(int(trajectory.cycle_time_s / dt) + 2) * dt
    q, _, _, index = trajectory.sample(t)
    assert (np.abs(np.diff(q, axis=0)) / dt <= LIMITS.velocity * (1 + 1e-6)).all()  # no jump
    assert (np.abs(np.diff(q, 2, axis=0)) / dt**2 <= LIMITS.acceleration * (1 + 1e-6) + 1e-6).all()
    assert (np.diff(index) >= 0).all()


@pytest.mark.parametrize("rate", [250.0, 30.0, 7.3])
def test_sample_uniform_every_period_to_just_past_the_cycle(trajectory, legs, rate):
    cycle = trajectory.cycle_time_s
    t, q, qd, qdd, index = trajectory.sample_uniform(rate)
    np.testing.assert_array_equal(t, np.arange(len(t)) / rate)
    n = len(t) - 1  # the least whole number of periods that covers the cycle (to 1 ns)
    assert n - 1 < cycle * rate - 1e-9 <= n
    np.testing.assert_array_equal(q[-1], legs[-1][-1])
    assert not (qd[-1].any() or qdd[-1].any()) and index[-1] == len(legs) - 1
    for got, want in zip((q, qd, qdd, index), trajectory.sample(t), strict=True):
        np.testing.assert_array_equal(got, want)


def test_sample_uniform_defaults_to_the_trajectory_rate_and_refuses_others(legs):
    timed = [trapezoid_direct(legs[0][0], legs[0][1], LIMITS)]
    trajectory = chained(timed, (0.0,), rate_hz=40.0)
    np.testing.assert_array_equal(trajectory.sample_uniform()[0], trajectory.sample_uniform(40)[0])
    for bad in (0.0, -5.0):
        with pytest.raises(ValueError, match="rate_hz must be positive"):
            trajectory.sample_uniform(bad)


@pytest.mark.parametrize("dwell, n", [(0.5, 5), (0.3, 3), (0.35, 4)])
def test_a_cycle_of_whole_periods_ends_on_its_last_sample(legs, dwell, n):
    # one motion that does not move and a dwell: the cycle is the dwell; at 10 Hz it ends on a
    # sample when the dwell is a whole number of periods (0.3 · 10 rounds to 3.0000000000000004)
    trajectory = chained([time_parametrize(legs[1], LIMITS)], (dwell,))
    t = trajectory.sample_uniform(10.0)[0]
    np.testing.assert_array_equal(t, np.arange(n + 1) / 10.0)
