"""simplify_path in a toy 2-D joint space: a disk of radius 0.5 at the origin is the obstacle.

The checks are exact (a segment is valid when its distance from the origin exceeds the radius);
the references are closed forms: the shortest path around the disk from (-1, 0) to (1, 0) is two
tangents and an arc, 2·√(1 − r²) + r·(π − 2·acos r), which no valid path can beat.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from swarmplan.planner.motions.free_settings import FreeMotionSettings
from swarmplan.planner.motions.shortcut import simplify_path

R = 0.5
A, B = np.array([-1.0, 0.0]), np.array([1.0, 0.0])
GEODESIC = 2 * np.sqrt(1 - R**2) + R * (np.pi - 2 * np.arccos(R))  # around the disk, A to B


def segment_distance_from_origin(a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    s = 0.0 if not d @ d else float(np.clip(-(a @ d) / (d @ d), 0.0, 1.0))
    return float(np.linalg.norm(a + s * d))


class DiskQuery:
    """The query simplify_path reads: exact checks around the disk; it records what it accepts."""

    def __init__(self, attempts: int = 100):
        self.settings = FreeMotionSettings(shortcut_attempts=attempts)
        self.accepted: list[tuple[np.ndarray, np.ndarray]] = []
        self.edge_checks = 0

    def valid(self, q: np.ndarray) -> bool:
        return bool(np.linalg.norm(q) > R)

    def edge_ok(self, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
        assert resolution == self.settings.resolution
        self.edge_checks += 1
        ok = self.valid(b) and segment_distance_from_origin(a, b) > R
        if ok:
            self.accepted.append((np.array(a), np.array(b)))
        return ok


def on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float = 1e-12) -> bool:
    return segment_distance_from_origin(a - p, b - p) <= tol


def length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def detour(rng: np.random.Generator | None = None, n: int = 20) -> np.ndarray:
    """A valid path from A up, across and down to B (the box |x| ≤ 1, 0 ≤ y ≤ 1), ``n`` points
    per side, optionally jittered by up to 0.15 (still valid)."""
    s = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
    corners = [A, np.array([-1.0, 1.0]), np.array([1.0, 1.0]), B]
    sides = [a + s * (b - a) for a, b in itertools.pairwise(corners)]
    path = np.vstack([*sides, B[None]])
    if rng is not None:
        path[1:-1] += rng.uniform(-0.15, 0.15, path[1:-1].shape)
    return path


def valid_path(path: np.ndarray) -> bool:
    return all(segment_distance_from_origin(a, b) > R for a, b in itertools.pairwise(path))


@pytest.mark.parametrize("seed", range(5))
def test_a_detour_is_shortened_but_not_through_the_disk(seed):
    path = detour(np.random.default_rng(seed))
    assert valid_path(path)
    query = DiskQuery()
    out = simplify_path(path, query, np.random.default_rng(100 + seed))
    np.testing.assert_array_equal(out[0], path[0])
    np.testing.assert_array_equal(out[-1], path[-1])
    assert length(out) <= length(path) + 1e-12
    assert valid_path(out)  # every edge clear of the disk, by the closed form
    assert length(out) >= GEODESIC - 1e-12  # a valid path cannot beat the geodesic
    assert length(out) < 1.1 * GEODESIC  # and the shortcuts came close to it
    # every edge lies on an edge of the input or on one the query accepted (a shortcut keeps
    # the parts of the two edges it leaves from and joins)
    known = [*itertools.pairwise(path), *query.accepted]
    for a, b in itertools.pairwise(out):
        assert any(on_segment(a, c, d) and on_segment(b, c, d) for c, d in known)
    assert (np.linalg.norm(np.diff(out, axis=0), axis=1) > 0).all()  # no repeated waypoint


def test_the_same_generator_seed_gives_the_same_path():
    path = detour(np.random.default_rng(7))
    runs = [simplify_path(path, DiskQuery(), np.random.default_rng(42)) for _ in range(2)]
    np.testing.assert_array_equal(runs[0], runs[1])
    other = simplify_path(path, DiskQuery(), np.random.default_rng(43))
    assert valid_path(other) and length(other) <= length(path)


def test_without_shortcuts_it_only_drops_vertices():
    path = detour()  # 3 straight sides of 20 points each
    out = simplify_path(path, DiskQuery(attempts=0), np.random.default_rng(0))
    assert len(out) < len(path) and valid_path(out)
    assert {tuple(p) for p in out} <= {tuple(p) for p in path}  # only input vertices kept
    assert GEODESIC <= length(out) <= length(path)


def test_a_straight_path_in_free_space_becomes_its_two_ends():
    a, b = np.array([-1.0, 0.8]), np.array([1.0, 0.9])
    path = a + np.linspace(0.0, 1.0, 15)[:, None] * (b - a)
    path = np.vstack([path[:5], path[4:]])  # a repeated waypoint too
    out = simplify_path(path, DiskQuery(), np.random.default_rng(1))
    np.testing.assert_array_equal(out, np.array([a, b]))
