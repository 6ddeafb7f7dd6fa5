"""TimedMotion and JointLimits: a rest-to-rest ``q(t)`` sampled, against references made here.

The motions come from the timing methods on a seeded 5-joint polyline under the paper arm's
limits (180/225 deg/s, 360/450 deg/s²). References: divided differences of the sampled positions
(their speeds and accelerations must keep the limits, since a divided difference is an average of
the derivative), the closed-form time-optimal trapezoid on a straight joint line, the per-joint
lower bound on any rest-to-rest duration, and point-to-polyline distances in numpy.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from swarmplan.planner.timing.methods import (
    time_parametrize,
    trapezoid_direct,
    trapezoid_waypoints,
)
from swarmplan.planner.timing.timed_motion import JointLimits, TimedMotion, sample_uniform

LIMITS = JointLimits(
    np.deg2rad([180.0, 180.0, 180.0, 225.0, 225.0]), np.deg2rad([360.0, 360.0, 360.0, 450.0, 450.0])
)
BUDGET = 0.05  # rad: how far a smooth path may leave the polyline
METHODS = ("polyline-rest", "trapezoid-waypoints", "toppra-blend", "toppra-spline", "auto")


def polyline(seed: int, m: int = 4) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(np.vstack([rng.uniform(-0.5, 0.5, 5), rng.uniform(-0.6, 0.6, (m - 1, 5))]), 0)


W = polyline(2)


def timed(method: str) -> TimedMotion:
    if method == "trapezoid-waypoints":
        return trapezoid_waypoints(W, LIMITS)
    return time_parametrize(W, LIMITS, method=method, max_deviation=BUDGET)


@pytest.fixture(scope="module")
def motions() -> dict[str, TimedMotion]:
    return {method: timed(method) for method in METHODS}


def rest_to_rest_time(distance: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Least time to move ``distance`` from rest to rest at speed ≤ v, acceleration ≤ a."""
    distance = np.abs(distance)
    return np.where(
        distance >= v**2 / a, distance / v + v / a, 2.0 * np.sqrt(distance / np.maximum(a, 1e-300))
    )


def line_time(qa: np.ndarray, qb: np.ndarray) -> float:
    """The synchronised trapezoid's duration on the joint line qa → qb (closed form)."""
    d = qb - qa
    L = float(np.linalg.norm(d))
    e = np.abs(d) / L
    with np.errstate(divide="ignore"):
        v = float(np.min(LIMITS.velocity / e))
        a = float(np.min(LIMITS.acceleration / e))
    return float(rest_to_rest_time(np.array(L), np.array(v), np.array(a)))


def distance_to_polyline(P: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Euclidean distance of every row of P from the polyline V [rad]."""
    best = np.full(len(P), np.inf)
    for a, b in itertools.pairwise(V):
        d = b - a
        s = np.clip((P - a) @ d / (d @ d), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(P - (a + s[:, None] * d), axis=1))
    return best


@pytest.mark.parametrize("method", METHODS)
def test_the_motion_starts_and_ends_at_the_waypoints_at_rest(motions, method):
    motion = motions[method]
    T = motion.duration_s
    assert T > 0
    q, qd, qdd = motion.sample(np.array([-1.0, 0.0, T, T + 1.0]))
    np.testing.assert_array_equal(q, [W[0], W[0], W[-1], W[-1]])
    assert not qd.any() and not qdd.any()


@pytest.mark.parametrize("method", METHODS)
def test_divided_differences_keep_the_joint_limits(motions, method):
    motion = motions[method]
    dt = 1e-4
    t = np.arange(int(motion.duration_s / dt) + 2) * dt  # one step past the end, at rest
    q, qd, qdd = motion.sample(t)
    speed = np.diff(q, axis=0) / dt
    acceleration = np.diff(q, 2, axis=0) / dt**2
    assert (np.abs(speed) <= LIMITS.velocity * (1 + 1e-6)).all()
    assert (np.abs(acceleration) <= LIMITS.acceleration * (1 + 1e-6) + 1e-6).all()
    # the sampled rates are those of the sampled positions, and keep the limits too
    mean_rate = 0.5 * (qd[1:] + qd[:-1])  # |q̈| ≤ amax: within amax·dt of the divided difference
    assert (np.abs(speed - mean_rate) <= LIMITS.acceleration * dt).all()
    assert (np.abs(qd) <= LIMITS.velocity * (1 + 1e-9)).all()
    assert (np.abs(qdd) <= LIMITS.acceleration * (1 + 1e-6)).all()
    # no rest-to-rest motion can be faster than its slowest joint alone
    alone = rest_to_rest_time(W[-1] - W[0], LIMITS.velocity, LIMITS.acceleration)
    assert motion.duration_s >= alone.max() * (1 - 1e-9)


def test_stopping_at_every_corner_takes_the_sum_of_the_line_trapezoids(motions):
    expected = sum(line_time(a, b) for a, b in itertools.pairwise(W))
    assert motions["polyline-rest"].duration_s == pytest.approx(expected, rel=1e-12)
    assert motions["trapezoid-waypoints"].duration_s == pytest.approx(expected, rel=1e-12)
    assert motions["auto"].duration_s <= expected * (1 + 1e-12)  # never slower than stopping


@pytest.mark.parametrize("distance", [0.05, 1.5], ids=["triangle", "trapezoid"])
def test_one_joint_line_is_the_closed_form_trapezoid(distance):
    qa = np.zeros(5)
    qb = qa.copy()
    qb[3] = distance
    v, a = LIMITS.velocity[3], LIMITS.acceleration[3]
    expected = 2 * np.sqrt(distance / a) if distance < v**2 / a else distance / v + v / a
    for motion in (trapezoid_direct(qa, qb, LIMITS), time_parametrize(np.array([qa, qb]), LIMITS)):
        assert motion.duration_s == pytest.approx(expected, rel=1e-12)
        t = np.linspace(0.0, motion.duration_s, 2001)
        q, qd, _ = motion.sample(t)
        assert not np.delete(q - qa, 3, axis=1).any()  # the other joints stay put
        assert np.abs(qd[:, 3]).max() == pytest.approx(min(v, np.sqrt(a * distance)), rel=1e-3)


@pytest.mark.parametrize("method", METHODS)
def test_the_timed_path_stays_near_the_polyline_and_its_samples(motions, method):
    motion = motions[method]
    Q = motion.sample(np.linspace(0.0, motion.duration_s, 5001))[0]
    off = distance_to_polyline(Q, W)
    if motion.exact:
        assert motion.max_deviation_rad == 0.0 and off.max() < 1e-12
    elif motion.method == "toppra-blend":  # exact for the blend's arcs
        assert off.max() <= motion.max_deviation_rad * (1 + 1e-9) <= BUDGET * (1 + 1e-9)
    else:  # the spline's is sampled: 0.1 % below the dense maximum here
        assert off.max() == pytest.approx(motion.max_deviation_rad, rel=1e-2)
    # the chords of path_samples stand for the path: within their joint-wise bound of it
    levers = np.array([0.5, 0.44, 0.24, 0.12, 0.06])  # m/rad, the paper arm's order of size
    samples, err = motion.path_samples(levers, 1e-4)
    np.testing.assert_array_equal(samples[0], W[0])
    np.testing.assert_array_equal(samples[-1], W[-1])
    assert err.shape == (len(samples) - 1, 5) and (err >= 0).all()
    assert (err @ levers <= 1e-4 * (1 + 1e-9)).all()
    assert distance_to_polyline(Q, samples).max() <= np.linalg.norm(err, axis=1).max() + 1e-9


@pytest.mark.parametrize("rate", [250.0, 7.0, 1000.0])
def test_sample_uniform_every_period_and_the_end(motions, rate):
    motion = motions["toppra-blend"]
    T = motion.duration_s
    t, q, qd, qdd = sample_uniform(motion, rate)
    # every period from 0, then the end itself: one more sample unless a period ends within 1 ns
    np.testing.assert_allclose(t[:-1], np.arange(len(t) - 1) / rate, rtol=1e-15, atol=0)
    assert t[-1] == T
    assert 1e-9 < T - t[-2] <= 1.0 / rate + 1e-9
    whole = np.floor(T * rate)  # periods that fit in the motion
    assert len(t) == whole + 1 + (T - whole / rate > 1e-9)
    for got, want in zip((q, qd, qdd), motion.sample(t), strict=True):
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(q[-1], W[-1])
    with pytest.raises(ValueError, match="rate_hz must be positive"):
        sample_uniform(motion, 0.0)


def test_sample_uniform_of_a_motion_that_does_not_move():
    motion = time_parametrize(np.array([W[0], W[0]]), LIMITS)
    assert (motion.method, motion.duration_s) == ("rest", 0.0)
    t, q, qd, _ = sample_uniform(motion, 100.0)
    np.testing.assert_array_equal(t, [0.0])
    np.testing.assert_array_equal(q, [W[0]])
    assert not qd.any()


@pytest.mark.parametrize(
    "velocity, acceleration, message",
    [
        ([1.0, 0.0], [1.0, 1.0], "velocity must be positive and finite; joint.s. \\[1\\]"),
        ([1.0, 1.0], [1.0, np.inf], "acceleration must be positive and finite"),
        ([1.0, np.nan], [1.0, 1.0], "velocity must be positive and finite"),
        ([[1.0, 1.0]], [1.0, 1.0], "velocity must be a 1-D array"),
        ([], [], "velocity must be a 1-D array"),
        ([1.0, 1.0], [1.0, 1.0, 1.0], "velocity has shape \\(2,\\) but acceleration has"),
    ],
)
def test_joint_limits_refuse_bad_values(velocity, acceleration, message):
    with pytest.raises(ValueError, match=message):
        JointLimits(np.array(velocity), np.array(acceleration))


def test_joint_limits_are_read_only_copies_and_scale():
    given = np.array([1.0, 2.0])
    limits = JointLimits(given, np.array([3.0, 4.0]))
    given[0] = 9.0
    assert limits.velocity[0] == 1.0 and limits.nq == 2
    with pytest.raises(ValueError):
        limits.velocity[0] = 5.0
    half = limits.scaled(0.5)
    np.testing.assert_array_equal(half.velocity, [0.5, 1.0])
    np.testing.assert_array_equal(half.acceleration, [1.5, 2.0])
