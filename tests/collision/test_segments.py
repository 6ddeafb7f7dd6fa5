"""Exact segment–obstacle distances against analytic answers, and the paper's 18 blocked pairs."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from swarmplan.collision import CONTACT_TOLERANCE, segment_clear
from swarmplan.geometry import rotation_from_rpy
from swarmplan.planner.world import build_obstacles, scene_distance_matrix
from swarmplan.scene import Box, Cylinder, Sphere
from tests.paper_data import PAPER_BLOCKED

TOL = 1e-9  # the acceptance: analytic cases to 1e-9 m

# The paper's cylinders (Section 7.1), in metres.
A = Cylinder("cylinder A", np.array([0.15, 0.21]), 0.02, 0.0, 0.25)
B = Cylinder("cylinder B", np.array([0.25, 0.10]), 0.02, 0.0, 0.20)
AXIS_A = np.array([0.15, 0.21, 0.0])
AXIS_B = np.array([0.25, 0.10, 0.0])


@pytest.fixture(scope="module")
def cyl_a():
    return build_obstacles([A])


@pytest.fixture(scope="module")
def both():
    return build_obstacles([A, B])


def check(p, q, obstacles, margin=0.0):
    return segment_clear(np.asarray(p, float), np.asarray(q, float), margin, obstacles)


# --- cylinder ---------------------------------------------------------------------------------
def test_passes_cylinder_at_known_distance(cyl_a):
    # Horizontal segment along x at z = 0.1, 50 mm from the axis: 30 mm from the surface.
    r = check(AXIS_A + np.array([-0.1, 0.05, 0.1]), AXIS_A + np.array([0.1, 0.05, 0.1]), cyl_a)
    assert r.clear and abs(r.min_distance - 0.03) < TOL
    # Oblique (rising in z) segment whose xy projection passes 90 mm from the axis.
    r = check(AXIS_A + np.array([-0.2, 0.09, 0.05]), AXIS_A + np.array([0.2, 0.09, 0.2]), cyl_a)
    assert r.clear and abs(r.min_distance - 0.07) < TOL
    # Skew segment: direction (1, 1, 0)/√2, closest approach h = 0.06 from the axis.
    u = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    n = np.array([1.0, -1.0, 0.0]) / np.sqrt(2)
    c = AXIS_A + 0.06 * n + [0, 0, 0.12]
    r = check(c - 0.3 * u, c + 0.3 * u, cyl_a)
    assert abs(r.min_distance - 0.04) < TOL


def test_grazing_cylinder_is_blocked(cyl_a):
    r = check(AXIS_A + np.array([-0.1, 0.02, 0.1]), AXIS_A + np.array([0.1, 0.02, 0.1]), cyl_a)
    assert abs(r.min_distance) < TOL
    assert not r.clear  # touching blocks (the paper's rule)
    # 1 µm outside: clear, with the distance exact.
    r = check(
        AXIS_A + np.array([-0.1, 0.020001, 0.1]), AXIS_A + np.array([0.1, 0.020001, 0.1]), cyl_a
    )
    assert r.clear and abs(r.min_distance - 1e-6) < TOL


def test_crossing_top_cap_is_blocked(cyl_a):
    # From above the top cap down into the cylinder through the cap.
    r = check(AXIS_A + np.array([0.005, 0.0, 0.27]), AXIS_A + np.array([-0.005, 0.0, 0.24]), cyl_a)
    assert not r.clear and r.min_distance < 0
    # Crossing the cap from side to side, entering and leaving through it.
    r = check(AXIS_A + np.array([-0.05, 0.0, 0.26]), AXIS_A + np.array([0.05, 0.0, 0.245]), cyl_a)
    assert not r.clear and r.min_distance < 0


def test_over_the_top_cap(cyl_a):
    # Horizontal, 10 mm above the top, right over the axis: distance to the top face.
    r = check(AXIS_A + np.array([-0.1, 0.0, 0.26]), AXIS_A + np.array([0.1, 0.0, 0.26]), cyl_a)
    assert r.clear and abs(r.min_distance - 0.01) < TOL
    # Past the rim: 3 mm out radially and 4 mm above → 5 mm to the rim circle.
    r = check(
        AXIS_A + np.array([0.023, -0.1, 0.254]), AXIS_A + np.array([0.023, 0.1, 0.254]), cyl_a
    )
    assert abs(r.min_distance - 0.005) < TOL


def test_passes_above_shorter_cylinder(both):
    # At z = 0.22 over cylinder B's axis (B is 0.20 tall, A 0.25): 20 mm above B, clear;
    # the same height passing through A's column is blocked.
    r = check(AXIS_B + np.array([0.0, -0.1, 0.22]), AXIS_B + np.array([0.0, 0.1, 0.22]), both)
    assert r.clear and r.obstacle == "cylinder B" and abs(r.min_distance - 0.02) < TOL
    r = check(AXIS_A + np.array([0.0, -0.1, 0.22]), AXIS_A + np.array([0.0, 0.1, 0.22]), both)
    assert not r.clear and r.obstacle == "cylinder A"


def test_segment_along_axis(cyl_a):
    # On the axis inside: blocked; penetration depth is the radius (EPA, ~1e-4 accurate).
    r = check(AXIS_A + np.array([0, 0, 0.05]), AXIS_A + np.array([0, 0, 0.2]), cyl_a)
    assert not r.clear and r.min_distance == pytest.approx(-0.02, abs=2e-4)
    # On the axis line above the top: distance to the top face.
    r = check(AXIS_A + np.array([0, 0, 0.30]), AXIS_A + np.array([0, 0, 0.40]), cyl_a)
    assert r.clear and abs(r.min_distance - 0.05) < TOL
    # Parallel to the axis, 5 mm outside, spanning the height.
    r = check(AXIS_A + np.array([0.025, 0, -0.1]), AXIS_A + np.array([0.025, 0, 0.4]), cyl_a)
    assert r.clear and abs(r.min_distance - 0.005) < TOL


def test_degenerate_segment_is_a_point(cyl_a):
    p = AXIS_A + np.array([0.05, 0.0, 0.1])
    r = check(p, p, cyl_a)
    assert r.clear and abs(r.min_distance - 0.03) < TOL
    p = AXIS_A + np.array([0.0, 0.0, 0.1])  # inside
    r = check(p, p, cyl_a)
    assert not r.clear and r.min_distance < 0
    p = AXIS_A + np.array([0.0, 0.023, 0.254])
    assert abs(check(p, p, cyl_a).min_distance - 0.005) < TOL


def test_margin_is_a_capsule_radius(cyl_a):
    p, q = AXIS_A + np.array([-0.1, 0.05, 0.1]), AXIS_A + np.array([0.1, 0.05, 0.1])  # 30 mm away
    assert check(p, q, cyl_a, margin=0.0299).clear
    assert not check(p, q, cyl_a, margin=0.03).clear  # exactly at the margin: blocked
    assert not check(p, q, cyl_a, margin=0.0301).clear


def test_cylinder_against_independent_reference(cyl_a):
    """Random segments vs a 1-D minimisation of the analytic point–cylinder distance."""
    rng = np.random.default_rng(3)

    def point_distance(x):
        dr = np.hypot(*(x[:2] - AXIS_A[:2])) - A.radius
        dz = abs(x[2] - 0.125) - 0.125
        if dr <= 0 and dz <= 0:
            return max(dr, dz)
        return float(np.hypot(max(dr, 0.0), max(dz, 0.0)))

    n_checked = 0
    for _ in range(150):
        p = AXIS_A + rng.uniform([-0.2, -0.2, -0.1], [0.2, 0.2, 0.4])
        q = AXIS_A + rng.uniform([-0.2, -0.2, -0.1], [0.2, 0.2, 0.4])
        f = lambda t, p=p, q=q: point_distance(p + t * (q - p))  # noqa: E731
        best = minimize_scalar(f, bounds=(0, 1), method="bounded", options={"xatol": 1e-14})
        ref = min(best.fun, f(0.0), f(1.0))
        r = check(p, q, cyl_a)
        if ref > 1e-6:  # separated: coal's GJK distance is exact
            assert abs(r.min_distance - ref) < TOL
            n_checked += 1
        elif ref < -1e-6:
            assert not r.clear
    assert n_checked > 80


# --- box and sphere ---------------------------------------------------------------------------
BOX = Box("box", np.array([0.5, -0.2, 0.3]), np.array([0.1, 0.2, 0.3]), np.deg2rad([10, -20, 30]))


@pytest.mark.parametrize(
    ("local_p", "local_q", "expected"),
    [
        ([0.07, -0.05, 0.0], [0.07, 0.05, 0.0], 0.02),  # parallel to the +x face
        ([0.08, 0.14, -0.1], [0.08, 0.14, 0.1], 0.05),  # beside the x/y edge (3-4-5)
        ([0.08, 0.14, 0.19], [0.08, 0.14, 0.19], np.sqrt(0.03**2 + 0.04**2 + 0.04**2)),  # corner
        ([-0.2, 0.0, 0.16], [0.2, 0.0, 0.16], 0.01),  # over the top face
        ([0.2, 0.0, 0.0], [0.0, 0.0, 0.0], None),  # ends inside: blocked
    ],
)
def test_box_analytic(local_p, local_q, expected):
    obstacles = build_obstacles([BOX])
    R = rotation_from_rpy(BOX.rpy)
    p, q = BOX.center + R @ np.array(local_p), BOX.center + R @ np.array(local_q)
    r = check(p, q, obstacles)
    if expected is None:
        assert not r.clear and r.min_distance < 0
    else:
        assert r.clear and abs(r.min_distance - expected) < TOL


def test_sphere_analytic():
    c = np.array([-0.1, 0.3, 0.2])
    obstacles = build_obstacles([Sphere("ball", c, 0.04)])
    u = np.array([2.0, -1.0, 2.0]) / 3.0
    n = np.array([1.0, 2.0, 0.0]) / np.sqrt(5.0)  # ⟂ u
    r = check(c + 0.07 * n - 0.2 * u, c + 0.07 * n + 0.3 * u, obstacles)
    assert abs(r.min_distance - 0.03) < TOL
    r = check(c + 0.1 * u, c + 0.3 * u, obstacles)  # the closest point is the end p
    assert abs(r.min_distance - 0.06) < TOL
    r = check(c - 0.1 * u, c + 0.1 * u, obstacles)
    assert not r.clear


def test_no_obstacles_is_clear():
    r = segment_clear(np.zeros(3), np.ones(3), 0.0, ())
    assert r.clear and r.min_distance == np.inf and r.obstacle is None


def test_contact_tolerance_is_tiny():
    assert 0 < CONTACT_TOLERANCE <= 1e-9


# --- the paper's distance matrix ---------------------------------------------------------------
def test_paper_scene_blocks_exactly_18_pairs(paper_scene):
    dm = scene_distance_matrix(paper_scene)
    assert dm.pairs == 105
    assert dm.blocked == PAPER_BLOCKED
    n = len(paper_scene.targets)
    for i, j in itertools.combinations(range(n), 2):
        if (i, j) in PAPER_BLOCKED:
            assert dm.lengths[i, j] == np.inf == dm.lengths[j, i]
            assert dm.min_distance[i, j] <= 0
        else:
            d = np.linalg.norm(paper_scene.targets[i] - paper_scene.targets[j])
            assert dm.lengths[i, j] == pytest.approx(d, abs=1e-12)
            assert dm.min_distance[i, j] > 0
    assert np.all(np.diag(dm.lengths) == 0)


def test_paper_blocked_pairs_by_dense_sampling(paper_scene):
    """Independent reference: sample each segment every 0.1 mm, analytic point distances."""
    T = paper_scene.targets

    def clearance(points):
        out = np.inf
        for c in (A, B):
            dr = np.hypot(points[:, 0] - c.center[0], points[:, 1] - c.center[1]) - c.radius
            mid, half = 0.5 * (c.z_min + c.z_max), 0.5 * (c.z_max - c.z_min)
            dz = np.abs(points[:, 2] - mid) - half
            outside = np.hypot(np.maximum(dr, 0), np.maximum(dz, 0))
            inside = np.minimum(np.maximum(dr, dz), 0)
            out = min(out, float(np.min(outside + inside)))
        return out

    blocked = []
    for i, j in itertools.combinations(range(len(T)), 2):
        n = int(np.ceil(np.linalg.norm(T[j] - T[i]) / 1e-4)) + 1
        pts = T[i] + np.linspace(0, 1, n)[:, None] * (T[j] - T[i])
        d = clearance(pts)
        assert abs(d) > 2e-4, "reference ambiguous for this pair"
        if d < 0:
            blocked.append((i, j))
    assert blocked == PAPER_BLOCKED


def test_margin_blocks_more_pairs(paper_scene):
    import dataclasses

    from swarmplan.collision import distance_matrix_from

    obstacles = build_obstacles(paper_scene.obstacles)
    # Pair (0, 5) passes cylinder B 1.599 mm away (it is blocked by A anyway); (0, 3) is
    # unblocked: raising the margin past a pair's clearance blocks it.
    base = distance_matrix_from(paper_scene.targets, obstacles, 0.0)
    free = [(i, j) for i, j in itertools.combinations(range(15), 2) if (i, j) not in base.blocked]
    closest = min(free, key=lambda ij: base.min_distance[ij])
    d = base.min_distance[closest]
    below = distance_matrix_from(paper_scene.targets, obstacles, d - 1e-6)
    above = distance_matrix_from(paper_scene.targets, obstacles, d + 1e-6)
    assert below.blocked == base.blocked
    assert set(above.blocked) == {*base.blocked, closest}
    assert dataclasses.is_dataclass(above)
