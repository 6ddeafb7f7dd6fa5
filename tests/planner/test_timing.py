"""Tests of the time parametrisation (swarmplan.planner.timing.methods and its path modules)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import toppra
from scipy.interpolate import CubicSpline

from swarmplan.planner.timing import law as timing_law
from swarmplan.planner.timing import toppra_paths, toppra_run
from swarmplan.planner.timing.methods import (
    JointLimits,
    TimedMotion,
    ToppraError,
    sample_uniform,
    time_parametrize,
    trapezoid_direct,
    trapezoid_waypoints,
)

DEG = np.pi / 180
LIMITS = JointLimits(
    velocity=np.array([180, 180, 180, 225, 225]) * DEG,
    acceleration=np.array([360, 360, 360, 450, 450]) * DEG,
)


def dense_path(seed: int) -> np.ndarray:
    """A line-like polyline: a smooth joint curve sampled every 0.5° of the fastest joint."""
    rng = np.random.default_rng(seed)
    controls = np.cumsum(rng.uniform(-40, 40, (4, 5)), axis=0) * DEG
    curve = CubicSpline(np.linspace(0, 1, 4), controls, bc_type="natural")
    fine = curve(np.linspace(0, 1, 20001))
    travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(fine, axis=0)).max(axis=1))])
    m = int(np.ceil(travel[-1] / (0.5 * DEG))) + 1
    return curve(np.interp(np.linspace(0, travel[-1], m), travel, np.linspace(0, 1, 20001)))


def sparse_path(seed: int) -> np.ndarray:
    """A free-motion polyline: 5–10 waypoints, joints jumping up to ±60°."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 11))
    start = rng.uniform(-90, 90, (1, 5)) * DEG
    return np.concatenate([start, start + np.cumsum(rng.uniform(-60, 60, (n - 1, 5)) * DEG, 0)])


def distance_to_polyline(P: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Independent check: distance of each point to the nearest of all segments (brute force)."""
    best = np.full(len(P), np.inf)
    for a, b in itertools.pairwise(W):
        d = b - a
        lam = np.clip((P - a) @ d / (d @ d), 0, 1)
        best = np.minimum(best, np.linalg.norm(P - a - lam[:, None] * d, axis=1))
    return best


def worst_ratio(motion: TimedMotion, limits: JointLimits, rate_hz: float) -> float:
    """Largest |q̇|/vmax or |q̈|/amax when sampled at ``rate_hz``."""
    _, _, qd, qdd = sample_uniform(motion, rate_hz)
    return max((np.abs(qd) / limits.velocity).max(), (np.abs(qdd) / limits.acceleration).max())


CASES = [("dense", s) for s in (1, 2, 3)] + [("sparse", s) for s in (1, 2, 3, 4, 5)]


def path_of(kind: str, seed: int) -> np.ndarray:
    """The dense or sparse test path of that seed."""
    return dense_path(seed) if kind == "dense" else sparse_path(seed)


# --- limits -------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [np.nan, -1.0, 0.0, np.inf])
@pytest.mark.parametrize("which", ["velocity", "acceleration"])
def test_bad_limits_raise(bad, which):
    good = np.ones(3)
    values = {"velocity": good.copy(), "acceleration": good.copy()}
    values[which][1] = bad
    with pytest.raises(ValueError, match=rf"JointLimits\.{which} must be positive and finite"):
        JointLimits(**values)


def test_limits_shape_errors():
    with pytest.raises(ValueError, match="1-D"):
        JointLimits(np.ones((2, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError, match="shape"):
        JointLimits(np.ones(3), np.ones(4))


def test_limits_are_read_only_copies():
    v = np.ones(2)
    limits = JointLimits(v, np.ones(2))
    v[0] = 5
    assert limits.velocity[0] == 1
    with pytest.raises(ValueError):
        limits.velocity[0] = 2


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match=r"shape \(M, 5\)"):
        time_parametrize(np.zeros((3, 4)), LIMITS)
    with pytest.raises(ValueError, match="finite"):
        time_parametrize(np.array([[0, 0, 0, 0, np.nan], [1, 1, 1, 1, 1.0]]), LIMITS)
    with pytest.raises(ValueError, match="unknown method"):
        time_parametrize(np.zeros((2, 5)), LIMITS, method="magic")
    with pytest.raises(ValueError, match="safety"):
        time_parametrize(np.zeros((2, 5)), LIMITS, safety=1.0)
    with pytest.raises(ValueError, match="max_deviation"):
        time_parametrize(np.zeros((2, 5)), LIMITS, max_deviation=0.0)


# --- degenerate motions -------------------------------------------------------------------


@pytest.mark.parametrize("W", [np.full((1, 5), 0.3), np.full((4, 5), -0.2)])
def test_zero_motion_has_zero_duration(W):
    for motion in (
        time_parametrize(W, LIMITS),
        trapezoid_waypoints(W, LIMITS),
        trapezoid_direct(W[0], W[-1], LIMITS),
    ):
        assert motion.duration_s == 0.0
        assert motion.method == "rest"
        q, qd, qdd = motion.sample(np.array([-1.0, 0.0, 2.0]))
        assert np.array_equal(q, np.tile(W[0], (3, 1)))
        assert not qd.any() and not qdd.any()
        t, q, _, _ = sample_uniform(motion, 250)
        assert np.array_equal(t, [0.0]) and q.shape == (1, 5)


def test_duplicates_are_removed():
    W = sparse_path(7)
    doubled = np.repeat(W, 2, axis=0)
    a, b = time_parametrize(W, LIMITS), time_parametrize(doubled, LIMITS)
    assert b.duration_s == pytest.approx(a.duration_s, rel=1e-12)
    assert trapezoid_waypoints(doubled, LIMITS).duration_s == pytest.approx(
        trapezoid_waypoints(W, LIMITS).duration_s, rel=1e-12
    )


# --- closed-form baselines ----------------------------------------------------------------


def trapezoid_time(d: float, v: float, a: float) -> float:
    """Closed-form rest-to-rest time over distance d with speed v and acceleration a."""
    return d / v + v / a if d >= v * v / a else 2 * np.sqrt(d / a)


@pytest.mark.parametrize("d", [0.05, 0.5, 1.0, 3.0])  # v²/a = 0.5: triangles and trapezoids
def test_single_joint_trapezoid_closed_form(d):
    limits = JointLimits([1.0], [2.0])
    motion = trapezoid_direct(np.array([0.2]), np.array([0.2 - d]), limits)
    assert motion.duration_s == pytest.approx(trapezoid_time(d, 1.0, 2.0), rel=1e-12)
    assert motion.method == "trapezoid-direct"
    _, q, qd, qdd = sample_uniform(motion, 10_000)
    assert np.abs(qd).max() == pytest.approx(min(1.0, np.sqrt(2.0 * d)), rel=1e-3)
    assert np.abs(qdd).max() == pytest.approx(2.0, rel=1e-12)
    assert q[-1, 0] == 0.2 - d


def test_synchronised_line_closed_form():
    # joint 0 limits the speed, joint 1 the acceleration: the line's scalar limits are
    # v_s = min_j v_j/|e_j| and a_s = min_j a_j/|e_j| with e the unit direction
    limits = JointLimits(np.array([1.0, 5.0]), np.array([10.0, 1.0]))
    delta = np.array([3.0, 1.5])
    e = delta / np.linalg.norm(delta)
    v_s = min(limits.velocity / np.abs(e))
    a_s = min(limits.acceleration / np.abs(e))
    expected = trapezoid_time(np.linalg.norm(delta), v_s, a_s)
    assert trapezoid_direct(np.zeros(2), delta, limits).duration_s == pytest.approx(expected)


def test_waypoint_trapezoid_is_the_sum_of_its_lines():
    W = sparse_path(3)
    expected = sum(trapezoid_direct(a, b, LIMITS).duration_s for a, b in itertools.pairwise(W))
    motion = trapezoid_waypoints(W, LIMITS)
    assert motion.duration_s == pytest.approx(expected, rel=1e-12)
    assert motion.max_deviation_rad == 0.0
    # at rest at every waypoint
    corner_times = np.cumsum(
        [trapezoid_direct(a, b, LIMITS).duration_s for a, b in itertools.pairwise(W)]
    )
    q, qd, _ = motion.sample(corner_times[:-1])
    assert np.allclose(q, W[1:-1], atol=1e-12)
    assert np.allclose(qd, 0, atol=1e-9)


def test_collinear_waypoints_are_one_line():
    a, b = np.zeros(5), np.array([1.0, -0.5, 0.3, 0.2, 0.8])
    W = a + np.linspace(0, 1, 7)[:, None] * (b - a)
    motion = time_parametrize(W, LIMITS)
    assert motion.method == "polyline-rest"
    assert motion.duration_s == pytest.approx(trapezoid_direct(a, b, LIMITS).duration_s)
    assert trapezoid_waypoints(W, LIMITS).duration_s > 1.5 * motion.duration_s


def test_toppra_on_a_straight_line_is_the_trapezoid():
    a, b = np.zeros(5), np.array([1.0, -0.5, 0.3, 0.2, 0.8])
    closed_form = trapezoid_direct(a, b, LIMITS).duration_s
    motion = time_parametrize(np.stack([a, b]), LIMITS, method="toppra-spline")
    # TOPP-RA runs at 0.995 of the limits and on a grid: within 1 % of the closed form
    assert closed_form <= motion.duration_s <= closed_form * 1.01
    assert motion.max_deviation_rad < 1e-12


# --- TOPP-RA results: limits, rest, endpoints, deviation -----------------------------------


@pytest.mark.parametrize(("kind", "seed"), CASES)
@pytest.mark.parametrize("method", ["auto", "toppra-spline", "toppra-blend"])
def test_limits_hold_when_sampled(kind, seed, method):
    motion = time_parametrize(path_of(kind, seed), LIMITS, method=method)
    for rate in (250, 1000):
        assert worst_ratio(motion, LIMITS, rate) <= 1.01


@pytest.mark.parametrize(("kind", "seed"), CASES)
@pytest.mark.parametrize(
    "method", ["auto", "toppra-spline", "toppra-blend", "polyline-rest", "trapezoid-waypoints"]
)
def test_rest_and_exact_endpoints(kind, seed, method):
    W = path_of(kind, seed)
    motion = time_parametrize(W, LIMITS, method=method)
    T = motion.duration_s
    q, qd, qdd = motion.sample(np.array([0.0, T]))
    assert np.array_equal(q[0], W[0]) and np.array_equal(q[1], W[-1])
    assert not qd.any() and not qdd.any()
    # continuous at the ends: just inside, still (almost) there and (almost) at rest
    q, qd, _ = motion.sample(np.array([1e-6, T - 1e-6]))
    assert np.linalg.norm(q - W[[0, -1]], axis=1).max() < 1e-9
    assert np.abs(qd).max() < 1e-4
    t, q, _, _ = sample_uniform(motion, 250)
    assert t[0] == 0.0 and t[-1] == T and np.all(np.diff(t) > 0)
    assert np.array_equal(q[0], W[0]) and np.array_equal(q[-1], W[-1])


@pytest.mark.parametrize(("kind", "seed"), CASES)
@pytest.mark.parametrize("method", ["toppra-spline", "toppra-blend", "polyline-rest"])
def test_deviation_matches_an_independent_projection(kind, seed, method):
    W = path_of(kind, seed)
    motion = time_parametrize(W, LIMITS, method=method, max_deviation=0.02)
    t = np.linspace(0, motion.duration_s, 40_001)
    measured = distance_to_polyline(motion.sample(t)[0], W).max()
    assert measured == pytest.approx(motion.max_deviation_rad, rel=0.02, abs=1e-9)


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_blend_deviation_is_the_budget(seed):
    for budget in (1e-3, 1e-2, 1e-1):
        motion = time_parametrize(
            sparse_path(seed), LIMITS, method="toppra-blend", max_deviation=budget
        )
        assert motion.max_deviation_rad <= budget * (1 + 1e-12)
        assert motion.max_deviation_rad >= 0.5 * budget  # arcs shrink only at short segments


@pytest.mark.parametrize(("kind", "seed"), CASES)
def test_interior_waypoint_error(kind, seed):
    W = path_of(kind, seed)
    for method in ("toppra-spline", "toppra-blend"):
        motion = time_parametrize(W, LIMITS, method=method)
        q = motion.sample(np.linspace(0, motion.duration_s, 40_001))[0]
        misses = [np.linalg.norm(q - w, axis=1).min() for w in W[1:-1]]
        if method == "toppra-spline":
            assert motion.max_waypoint_error_rad < 1e-12  # it interpolates the waypoints
        else:  # the arc passes a corner at r (1/cos(θ/2) − 1)
            assert max(misses) == pytest.approx(motion.max_waypoint_error_rad, rel=0.02, abs=1e-4)


@pytest.mark.parametrize("budget", [1e-3, 1e-2, 1e-1])
@pytest.mark.parametrize(("kind", "seed"), CASES)
def test_auto_is_within_budget_and_never_slower(kind, seed, budget):
    W = path_of(kind, seed)
    motion = time_parametrize(W, LIMITS, max_deviation=budget)
    assert motion.max_deviation_rad <= budget * (1 + 1e-12)
    exact = time_parametrize(W, LIMITS, method="polyline-rest")
    assert motion.duration_s <= exact.duration_s
    assert motion.duration_s <= trapezoid_waypoints(W, LIMITS).duration_s


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5, 6])
def test_toppra_never_slower_than_waypoint_trapezoids_on_dense_paths(seed):
    W = dense_path(seed)
    baseline = trapezoid_waypoints(W, LIMITS).duration_s
    for method in ("auto", "toppra-spline", "toppra-blend"):
        motion = time_parametrize(W, LIMITS, method=method)
        assert motion.method.startswith("toppra")
        assert motion.duration_s <= baseline
        # measured: about a tenth of it (the baseline stops at every waypoint)
        assert motion.duration_s < 0.2 * baseline


@pytest.mark.parametrize(("kind", "seed"), CASES)
def test_auto_is_the_shortest_candidate_within_budget(kind, seed):
    W = path_of(kind, seed)
    motion = time_parametrize(W, LIMITS)
    candidates = [
        time_parametrize(W, LIMITS, method=m)
        for m in ("toppra-spline", "toppra-blend", "polyline-rest")
    ]
    within = [c for c in candidates if c.max_deviation_rad <= 1e-2 * (1 + 1e-9)]
    best = min(within, key=lambda c: c.duration_s)
    assert motion.method == best.method
    assert motion.duration_s == pytest.approx(best.duration_s, rel=1e-12)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_auto_blends_the_corners_of_sparse_paths(seed):
    W = sparse_path(seed)
    exact = time_parametrize(W, LIMITS, method="polyline-rest").duration_s
    motion = time_parametrize(W, LIMITS)  # budget 0.01 rad
    assert motion.method == "toppra-blend"
    assert motion.duration_s < 0.99 * exact  # measured: 2–9 % faster


# --- geometry and toppra details ----------------------------------------------------------


def test_blend_path_is_continuous_with_unit_speed():
    C = timing_law.merge_collinear(sparse_path(2))
    geometry = toppra_paths.blend_geometry(C, 0.05)
    path = geometry.path
    joints = geometry.breaks[1:-1]
    for order in (0, 1):
        assert np.allclose(path.left(joints, order), path(joints, order), atol=1e-12)
    s = np.linspace(0, geometry.breaks[-1], 5001)
    assert np.allclose(np.linalg.norm(path(s, 1), axis=1), 1.0)
    assert np.array_equal(path(np.array([0.0]))[0], C[0])
    assert np.allclose(path(np.array([geometry.breaks[-1]]))[0], C[-1], atol=1e-12)


def test_one_sided_constraint_matches_toppra_on_smooth_paths():
    # guards the reliance on toppra's layout of the Interpolation coefficients
    geometry = toppra_paths.spline_geometry(dense_path(1), None)
    grid = toppra_run.gridpoints(geometry, 200)
    ours = toppra_run.OneSidedJointAcceleration(LIMITS.acceleration).compute_constraint_params(
        geometry.path, grid
    )
    stock = toppra.constraint.JointAccelerationConstraint(
        LIMITS.acceleration
    ).compute_constraint_params(geometry.path, grid)
    for a, b in zip(ours, stock, strict=True):
        if a is None:
            assert b is None
        else:
            assert np.allclose(a, b, rtol=1e-12, atol=1e-12)


def test_reversal_has_no_blend():
    W = np.array([[0, 0, 0, 0, 0], [1, 0.5, 0, 0, 0], [0, 0, 0, 0, 0.0]])
    with pytest.raises(ToppraError, match="reverses"):
        time_parametrize(W, LIMITS, method="toppra-blend")
    motion = time_parametrize(W, LIMITS)
    assert motion.method == "polyline-rest"


def test_toppra_error_is_a_swarmplan_error_of_exit_1():
    from swarmplan.errors import SwarmplanError
    from swarmplan.errors import ToppraError as Root

    assert ToppraError is Root and issubclass(ToppraError, SwarmplanError)
    assert ToppraError.exit_code == 1


def test_tiny_paths():
    limits = JointLimits(np.full(2, 3.0), np.full(2, 6.0))
    for length in (1e-4, 1e-8):
        W = np.array([[0, 0], [length, 0], [length, length]])
        motion = time_parametrize(W, limits, max_deviation=0.3 * length)
        assert motion.method == "toppra-blend"
        assert worst_ratio(motion, limits, 50 / motion.duration_s) <= 1.0
    # TOPP-RA reports "not controllable" for a 3e-9 rad path: auto falls back to the exact one
    W = np.array([[0, 0], [3e-9, 0], [3e-9, 3e-9]])
    with pytest.raises(ToppraError, match="controllable"):
        time_parametrize(W, limits, method="toppra-spline")
    assert time_parametrize(W, limits, max_deviation=1e-9).method == "polyline-rest"


def test_sample_uniform_spacing():
    motion = time_parametrize(sparse_path(4), LIMITS)
    t, q, qd, qdd = sample_uniform(motion, 250)
    assert np.allclose(np.diff(t[:-1]), 1 / 250)
    assert 0 < t[-1] - t[-2] <= 1 / 250 + 1e-12
    assert q.shape == qd.shape == qdd.shape == (len(t), 5)
    assert motion.compute_time_s > 0


# --- samples of the executed path for the planner's re-check -------------------------------

WEIGHTS = np.array([0.45, 0.4, 0.25, 0.15, 0.08])  # lever-arm-like [m/rad]


@pytest.mark.parametrize(
    ("kind", "seed"), [("dense", 1), ("dense", 2), ("sparse", 1), ("sparse", 3)]
)
@pytest.mark.parametrize("method", ["toppra-spline", "toppra-blend"])
def test_path_samples_chords_stay_within_their_bound(kind, seed, method):
    W = path_of(kind, seed)
    motion = time_parametrize(W, LIMITS, method=method, max_deviation=0.02)
    allowance = 2e-4  # [m] with WEIGHTS
    Q, err = motion.path_samples(WEIGHTS, allowance)
    assert np.array_equal(Q[0], W[0]) and np.array_equal(Q[-1], W[-1])
    assert err.shape == (len(Q) - 1, 5) and (err >= 0).all()
    assert (err @ WEIGHTS).max() <= allowance * (1 + 1e-9)
    # Independent: the timed path sampled finely in time is never farther from the chord
    # polyline than the largest per-chord bound (brute force over every chord).
    P = motion.sample(np.linspace(0, motion.duration_s, 4001))[0]
    assert distance_to_polyline(P, Q).max() <= np.linalg.norm(err, axis=1).max() + 1e-12
    assert distance_to_polyline(Q, P).max() < 1e-4  # and the samples lie on the timed path


def test_path_samples_get_denser_as_the_allowance_shrinks():
    motion = time_parametrize(sparse_path(2), LIMITS, method="toppra-blend", max_deviation=0.05)
    counts = [len(motion.path_samples(WEIGHTS, a)[0]) for a in (1e-3, 1e-4, 1e-5)]
    # chord error ∝ h²: 10× smaller allowance → about √10 × as many samples on the arcs
    assert counts[0] < counts[1] < counts[2]
    assert counts[2] / counts[1] == pytest.approx(np.sqrt(10), rel=0.25)


@pytest.mark.parametrize("method", ["polyline-rest", "trapezoid-waypoints"])
def test_exact_methods_sample_their_polyline(method):
    W = sparse_path(5)
    motion = time_parametrize(W, LIMITS, method=method)
    assert motion.exact and motion.max_deviation_rad == 0.0
    Q, err = motion.path_samples(WEIGHTS, 1e-6)
    assert np.array_equal(Q, W) and not err.any()  # no collinear waypoints in a sparse path
