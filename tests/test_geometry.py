"""The one point–segment distance (swarmplan.geometry.point_segment_distance)."""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.geometry import point_segment_distance


def test_projection_inside_and_beyond_the_ends():
    a, b = np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0])
    points = np.array([[1.0, 3.0, 0.0], [-1.0, 0.0, 0.0], [5.0, 0.0, 4.0], [0.5, 0.0, 0.0]])
    np.testing.assert_allclose(point_segment_distance(points, a, b), [3.0, 1.0, 5.0, 0.0])


def test_a_segment_of_zero_length_is_a_point():
    a = np.array([1.0, 2.0])
    points = np.array([[4.0, 6.0], [1.0, 2.0]])
    np.testing.assert_array_equal(point_segment_distance(points, a, a), [5.0, 0.0])
    A = np.array([[0.0, 0.0], [1.0, 1.0]])
    np.testing.assert_array_equal(point_segment_distance(points, A, A), [np.hypot(4, 6), 1.0])


def test_one_segment_per_point_in_any_dimension():
    rng = np.random.default_rng(0)
    P, A, B = (rng.normal(size=(50, 6)) for _ in range(3))
    rows = point_segment_distance(P, A, B)
    each = [point_segment_distance(P[k : k + 1], A[k], B[k])[0] for k in range(len(P))]
    np.testing.assert_allclose(rows, each, rtol=1e-12, atol=1e-15)
    # brute force along each segment
    t = np.linspace(0.0, 1.0, 20001)[:, None]
    brute = [np.linalg.norm(A[k] + t * (B[k] - A[k]) - P[k], axis=1).min() for k in range(len(P))]
    assert np.all(rows <= np.array(brute) + 1e-12)
    np.testing.assert_allclose(rows, brute, atol=1e-6)


def test_direction_instead_of_ends_gives_the_same_bits():
    rng = np.random.default_rng(1)
    P, A, B = (rng.normal(size=(40, 3)) for _ in range(3))
    np.testing.assert_array_equal(
        point_segment_distance(P, A, B), point_segment_distance(P, A, direction=B - A)
    )
    a, b = A[0], B[0]
    np.testing.assert_array_equal(
        point_segment_distance(P, a, b), point_segment_distance(P, a, direction=b - a)
    )


def test_ends_or_direction_exactly_one():
    p = np.zeros((1, 3))
    with pytest.raises(TypeError, match="ends b or their direction"):
        point_segment_distance(p, np.zeros(3))
    with pytest.raises(TypeError, match="ends b or their direction"):
        point_segment_distance(p, np.zeros(3), np.ones(3), direction=np.ones(3))
