"""The broad-phase distance matrix decides exactly what checking every segment decides."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from swarmplan.collision import CONTACT_TOLERANCE, distance_matrix_from, segment_distances
from swarmplan.collision.broad_phase import (
    obstacle_bounds,
    segment_lower_bounds,
    segment_segment_lower,
)
from swarmplan.collision.segments import segment_obstacle_distances
from swarmplan.planner.world import build_obstacles
from swarmplan.scene import Box, Cylinder, Mesh, Sphere
from tests import helpers

DATA = helpers.DATA / "collision"

SHAPES = [
    Cylinder("post", np.array([0.15, 0.21]), 0.02, 0.0, 0.25),
    Cylinder("stub", np.array([0.30, -0.05]), 0.03, 0.0, 0.12),
    Box("crate", np.array([0.05, -0.2, 0.1]), np.array([0.08, 0.05, 0.2]), np.deg2rad([10, 20, 3])),
    Box("floor", np.array([0.0, 0.0, -0.005]), np.array([1.0, 1.0, 0.01]), np.zeros(3)),
    Sphere("ball", np.array([-0.15, 0.1, 0.2]), 0.04),
    Mesh("stl", DATA / "box_40x60x80mm.stl", 1e-3, np.array([-0.1, -0.1, 0.04]), np.zeros(3)),
]  # fmt: skip


@pytest.fixture(scope="module")
def obstacles():
    return build_obstacles(SHAPES)


def random_targets(obstacles, n, seed, keep=0.0):
    rng = np.random.default_rng(seed)
    points = rng.uniform([-0.3, -0.35, 0.01], [0.4, 0.35, 0.35], (4 * n, 3))
    clear = np.min([o.point_clearance(points) for o in obstacles], axis=0) > keep + 1e-6
    return points[clear][:n]


def brute_force(targets, obstacles):
    n = len(targets)
    per = np.zeros((n, n, len(obstacles)))
    for a in range(n):
        for b in range(a + 1, n):
            per[a, b] = per[b, a] = segment_distances(targets[a], targets[b], obstacles)
    return per


@pytest.mark.parametrize(("seed", "margin"), [(0, 0.0), (1, 0.0), (2, 0.004), (3, 0.015)])
def test_same_decisions_as_checking_every_segment(obstacles, seed, margin):
    targets = random_targets(obstacles, 45, seed, keep=margin)
    dm = distance_matrix_from(targets, obstacles, margin)
    ref = brute_force(targets, obstacles)
    n = len(targets)
    iu = np.triu_indices(n, 1)
    ref_min = ref.min(axis=2)
    expected = [
        (int(a), int(b)) for a, b in zip(*iu, strict=True) if ref_min[a, b] <= margin + 1e-9
    ]
    assert dm.blocked == expected and 30 < len(expected) < len(iu[0]) - 30
    exact = np.isclose(dm.per_obstacle, ref, rtol=0, atol=1e-12)
    off = ~np.eye(n, dtype=bool)
    # Every entry is exact or a lower bound above the margin; blocked pairs are exact.
    assert np.all(
        exact[off] | ((dm.per_obstacle[off] <= ref[off]) & (dm.per_obstacle[off] > margin))
    )
    for a, b in dm.blocked:
        assert exact[a, b].all() or all(
            dm.per_obstacle[a, b, k] > margin for k in np.nonzero(~exact[a, b])[0]
        )
        assert dm.min_distance[a, b] == pytest.approx(ref_min[a, b], abs=1e-12)
        assert dm.nearest[a, b] == np.argmin(ref[a, b])
        names = [o.name for o, v in zip(obstacles, ref[a, b], strict=True) if v <= margin + 1e-9]
        assert dm.blocking(a, b) == names
    # The closest unblocked pair is exact: raising the margin past it blocks it.
    free = np.isfinite(dm.lengths) & off
    assert dm.min_distance[free].min() == pytest.approx(ref_min[free].min(), abs=1e-12)
    # Most entries were never sent to coal (that is the point of the broad phase).
    assert (~exact[off]).mean() > 0.3
    lengths = np.linalg.norm(targets[:, None] - targets[None], axis=2)
    np.testing.assert_array_equal(
        np.isinf(dm.lengths), off & (ref_min <= margin + CONTACT_TOLERANCE)
    )
    np.testing.assert_allclose(
        dm.lengths[np.isfinite(dm.lengths)], lengths[np.isfinite(dm.lengths)]
    )


def test_no_obstacles():
    targets = np.random.default_rng(0).random((5, 3))
    dm = distance_matrix_from(targets, (), 0.0)
    assert dm.blocked == [] and np.all(np.isinf(dm.min_distance)) and dm.per_obstacle.shape[2] == 0


def test_batched_exact_queries_match_one_by_one(obstacles):
    rng = np.random.default_rng(4)
    P = rng.uniform(-0.3, 0.4, (200, 3))
    Q = rng.uniform(-0.3, 0.4, (200, 3))
    Q[:5] = P[:5]  # points
    which = rng.integers(0, len(obstacles), 200)
    got = segment_obstacle_distances(P, Q, which, obstacles)
    ref = [segment_distances(p, q, obstacles)[k] for p, q, k in zip(P, Q, which, strict=True)]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def exact_segment_distance(p, q, a, b):
    """Reference: minimise the (convex) point-to-segment distance along p→q."""

    def point(t):
        x = p + t * (q - p)
        d = b - a
        s = np.clip(np.dot(x - a, d) / np.dot(d, d), 0, 1) if np.dot(d, d) > 0 else 0.0
        return np.linalg.norm(x - a - s * d)

    best = minimize_scalar(point, bounds=(0, 1), method="bounded", options={"xatol": 1e-13})
    return min(best.fun, point(0.0), point(1.0))


def test_segment_distance_is_a_tight_lower_bound():
    rng = np.random.default_rng(5)
    generic = [rng.normal(size=(4, 3)) for _ in range(300)]
    u = rng.normal(size=3)
    special = []
    for _ in range(60):  # parallel and nearly parallel segments, points, shared lines
        p, a = rng.normal(size=(2, 3))
        special.append((p, p + u * rng.uniform(0.1, 2), a, a + u * rng.uniform(-2, 2)))
        special.append((p, p + u + 1e-7 * rng.normal(size=3), a, a + 2 * u))
        special.append((p, p, a, a + u))
        special.append((p, p + u, a, a))
        special.append((p, p + u, p + 3 * u, p + 5 * u))  # collinear, disjoint: exact too
    for cases, share in ((generic, 1.0), (special, 0.6)):
        tight = 0
        for p, q, a, b in cases:
            lower = segment_segment_lower(p[None], q[None], a, b)[0]
            ref = exact_segment_distance(p, q, a, b)
            assert lower <= ref + 1e-12
            tight += abs(lower - ref) < 1e-7
        assert tight >= share * len(cases)


@pytest.mark.parametrize("index", range(len(SHAPES)))
def test_obstacle_bounds_never_exceed_the_exact_distance(obstacles, index):
    rng = np.random.default_rng(10 + index)
    P = rng.uniform(-0.4, 0.5, (400, 3))
    Q = P + rng.normal(scale=0.15, size=(400, 3))
    lower = segment_lower_bounds(P, Q, obstacle_bounds(obstacles[index]))
    exact = np.array(
        [
            segment_distances(p, q, obstacles[index : index + 1])[0]
            for p, q in zip(P, Q, strict=True)
        ]
    )
    separated = exact > 0
    assert np.all(lower[separated] <= exact[separated])
    assert np.all(lower[~separated] <= 1e-9)  # overlapping: never ruled out
