"""Closed-form self-motion of the Table-1 arm from its DH table.

The arm is a base yaw θ1 (``A_1 = Rz(θ1) Tz(d1) Rx(90°)``) followed by a planar chain: joints
2–5 turn about parallel axes (α2 = α3 = α4 = 0), so the chain lies in the vertical plane through
the base axis at azimuth θ1. In that plane (r along the azimuth, h = z − d1), with complex
numbers ``e(φ) = exp(iφ)``::

    r + i h = a2 e(θ2) + e(θ2 + θ3) · w,    w = a3 + a4 e(θ4) + a5 e(θ4 + θ5)

so for fixed (θ4, θ5) it is a two-link arm of lengths a2 and |w|: θ2 and θ3 in closed form
(elbow up and down). A target at azimuth φ is reached with θ1 = φ (r > 0) or φ + 180° (r < 0).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .robots import dh_matrix, read_dh_table


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


class Table1Arm:
    """DH forward kinematics and the closed-form self-motion of a Table-1-shaped arm."""

    def __init__(self, dh_path: str | Path):
        table = read_dh_table(Path(dh_path))
        rows = table["rows"]
        if len(rows) != 5:
            raise ValueError("the Table-1 arm has 5 joints")
        planar = all(abs(r["alpha"]) < 1e-12 and abs(r["d"]) < 1e-12 for r in rows[1:4])
        if abs(rows[0]["a"]) > 1e-12 or abs(rows[0]["alpha"] - np.pi / 2) > 1e-12 or not planar:
            raise ValueError("not a base yaw + planar chain (a1 = 0, α1 = 90°, α2..4 = 0)")
        if any(abs(r["offset"]) > 0 for r in rows) or abs(rows[4]["d"]) > 1e-12:
            raise ValueError("offsets and d5 must be 0 for the closed form")
        self.rows = rows
        self.d1 = rows[0]["d"]
        self.a = [r["a"] for r in rows]  # a[1..4] = a2..a5
        self.lower = np.array([r["lower"] for r in rows])
        self.upper = np.array([r["upper"] for r in rows])

    def fk(self, Q: np.ndarray) -> np.ndarray:
        """End-effector (DH frame 5 origin) positions [m] of configurations (N, 5) [rad]."""
        out = []
        for q in np.atleast_2d(Q):
            T = np.eye(4)
            for theta, r in zip(q, self.rows, strict=True):
                T = T @ dh_matrix(theta, r["d"], r["a"], r["alpha"])
            out.append(T[:3, 3])
        return np.array(out)

    def solve(self, p: np.ndarray, T4: np.ndarray, T5: np.ndarray) -> list[np.ndarray]:
        """The configurations reaching point p [m] for each (θ4, θ5) pair, in four branches
        (θ1 = φ or φ + 180°, elbow up or down), unfiltered by limits; unreachable rows dropped.
        """
        a2, a3, a4, a5 = self.a[1:]
        T4, T5 = np.asarray(T4, dtype=float), np.asarray(T5, dtype=float)
        w = a3 + a4 * np.exp(1j * T4) + a5 * np.exp(1j * (T4 + T5))
        L2, beta = np.abs(w), np.angle(w)
        phi = np.arctan2(p[1], p[0])
        rho = np.hypot(p[0], p[1])
        h = p[2] - self.d1
        out = []
        for theta1, r in ((phi, rho), (_wrap(phi + np.pi), -rho)):
            z = complex(r, h)
            c = (abs(z) ** 2 - a2**2 - L2**2) / (2 * a2 * L2)
            ok = np.abs(c) <= 1.0
            for sign in (1.0, -1.0):
                gamma = sign * np.arccos(np.clip(c[ok], -1, 1))
                t2 = np.angle(z) - np.arctan2(L2[ok] * np.sin(gamma), a2 + L2[ok] * np.cos(gamma))
                t3 = gamma - beta[ok]
                theta = np.full(ok.sum(), theta1)
                out.append(np.column_stack([theta, _wrap(t2), _wrap(t3), T4[ok], T5[ok]]))
        return out

    def self_motion(self, p: np.ndarray, step_deg: float = 1.5) -> np.ndarray:
        """Every configuration (M, 5) within the limits reaching point p [m], with θ4 and θ5 on
        a grid of ``step_deg`` from their lower limits and θ2, θ3 in closed form."""

        def grid(k: int) -> np.ndarray:
            lo, hi = np.rad2deg(self.lower[k]), np.rad2deg(self.upper[k])
            return np.deg2rad(np.arange(lo, hi + 1e-9, step_deg))

        T4, T5 = (g.ravel() for g in np.meshgrid(grid(3), grid(4), indexing="ij"))
        Q = np.vstack(self.solve(p, T4, T5))
        lo, hi = self.lower - 1e-12, self.upper + 1e-12
        inside = np.all(np.greater_equal(Q, lo) & np.less_equal(Q, hi), axis=1)
        return Q[inside]
