"""The refined TOPP-RA run along a geometric path: its gridpoints, constraints and check.

:func:`toppra_timing` runs TOPP-RA (toppra 0.6.10, seidel solver) on explicit gridpoints
(:func:`gridpoints`), checks the result inside every grid interval and refines the grid where a
limit is exceeded. It runs on the paths of :mod:`swarmplan.planner.timing.toppra_paths`; the
docstring
of :mod:`swarmplan.planner.timing.methods` records why the set-up is what it is.
"""

from __future__ import annotations

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint

from swarmplan.errors import ToppraError
from swarmplan.planner.timing.law import PathTiming, subdivide
from swarmplan.planner.timing.toppra_paths import BlendPath, Geometry, Spline

ARC_STEP = 0.1
"""Largest turning [rad] of a blend arc between two gridpoints."""

CHECK_FRACTIONS = np.arange(1, 16) / 16
"""Where inside each grid interval the TOPP-RA result is checked against the limits."""

CHECK_TOL = 1e-9
"""Relative tolerance of the check of the limits inside the grid intervals (rounding only)."""

MAX_REFINEMENTS = 6
"""Rounds of splitting the grid intervals that exceed the limits."""


def gridpoints(geometry: Geometry, min_gridpoints: int) -> np.ndarray:
    """Every break, subdivided to ≤ length/min_gridpoints and ≤ :data:`ARC_STEP` of turning."""
    b = geometry.breaks
    gap = np.diff(b)
    n = np.maximum(np.ceil(gap / (b[-1] / min_gridpoints)), np.ceil(geometry.arc_turn / ARC_STEP))
    n = np.maximum(n, 1).astype(int)
    return subdivide(b, n)


class OneSidedJointAcceleration(toppra.constraint.JointAccelerationConstraint):
    """``JointAccelerationConstraint`` (Interpolation scheme) for paths whose curvature jumps.

    The Interpolation scheme constrains ``q̈ = p'(s) u + p''(s) ẋ`` at both ends of every grid
    interval with that interval's ``u``. toppra evaluates ``p''`` once per gridpoint, so at a
    gridpoint where a line meets an arc the interval that ends there would be constrained with
    the next piece's curvature (measured: ``amax`` exceeded by 13–22 %). Here the end of each
    interval is evaluated from inside it (``path.left``). toppra 0.6.10 stores the
    end-of-interval coefficients in columns ``d:`` of ``a`` and ``b``
    (``constraint.linear_constraint.canlinear_colloc_to_interpolate``); a test guards that
    layout.
    """

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        """Coefficients of the constraint, with one-sided ends of the grid intervals."""
        a, b, c, F, g, xbound, ubound = super().compute_constraint_params(path, gridpoints)
        d = path.dof
        ps, pss = path.left(gridpoints[1:], 1), path.left(gridpoints[1:], 2)
        a[:-1, d:] = ps + 2 * np.diff(gridpoints)[:, None] * pss
        b[:-1, d:] = pss
        return a, b, c, F, g, xbound, ubound


def run_toppra(
    path: Spline | BlendPath, grid: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
) -> np.ndarray:
    """Path speeds ``ṡ`` [rad/s] at the gridpoints, rest to rest.

    Raises:
        ToppraError: TOPP-RA returned no parametrisation (its return code is in the message).
    """
    constraints = [
        toppra.constraint.JointVelocityConstraint(velocity),
        OneSidedJointAcceleration(acceleration),
    ]
    algorithm = toppra.algorithm.TOPPRA(constraints, path, gridpoints=grid, solver_wrapper="seidel")
    algorithm.compute_parameterization(0.0, 0.0)
    data = algorithm.problem_data
    if data.return_code != toppra.algorithm.ParameterizationReturnCode.Ok:
        raise ToppraError(f"TOPP-RA: {data.return_code.value}")
    sd = np.array(data.sd_vec, dtype=float)
    if not np.isfinite(sd).all() or (sd[:-1] + sd[1:] <= 0).any():
        raise ToppraError("TOPP-RA: path speed zero inside the path")
    sd[0] = sd[-1] = 0.0
    return sd


def excess(
    path: Spline | BlendPath,
    grid: np.ndarray,
    sd: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
) -> np.ndarray:
    """Largest ratio |q̇|/vmax or |q̈|/amax at :data:`CHECK_FRACTIONS` of each grid interval."""
    ds = np.diff(grid)
    x0 = sd[:-1] ** 2
    u = (sd[1:] ** 2 - x0) / (2 * ds)
    s = grid[:-1, None] + CHECK_FRACTIONS * ds[:, None]
    x = np.maximum(x0[:, None] + 2 * u[:, None] * (s - grid[:-1, None]), 0.0).ravel()
    s = s.ravel()
    s_from = np.repeat(grid[:-1], len(CHECK_FRACTIONS))
    d1, d2 = path.within(s, s_from, 1), path.within(s, s_from, 2)
    qd = d1 * np.sqrt(x)[:, None]
    qdd = d2 * x[:, None] + d1 * np.repeat(u, len(CHECK_FRACTIONS))[:, None]
    ratio = np.maximum(np.abs(qd) / velocity, np.abs(qdd) / acceleration)
    return ratio.max(axis=1).reshape(len(ds), -1).max(axis=1)


def toppra_timing(
    geometry: Geometry,
    W: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    safety: float,
    min_gridpoints: int,
) -> tuple[PathTiming, int]:
    """TOPP-RA along the geometry, refining the grid where the limits are exceeded inside.

    TOPP-RA runs with the limits scaled by ``safety`` and enforces them at the gridpoints only;
    the result is checked at :data:`CHECK_FRACTIONS` of every grid interval against the unscaled
    limits, failing intervals are split in four and TOPP-RA runs again (at most
    :data:`MAX_REFINEMENTS` times).

    Args:
        geometry: The path.
        W: The polyline (its first and last waypoints are the motion's ends).
        velocity: Joint speed limits (nq,) [rad/s].
        acceleration: Joint acceleration limits (nq,) [rad/s²].
        safety: Factor in (0, 1) on the limits given to TOPP-RA.
        min_gridpoints: Grid intervals are at most path length / min_gridpoints.

    Returns:
        The timing law and the number of gridpoints of the final run.

    Raises:
        ToppraError: No parametrisation, or the limits still exceeded after the refinements.
    """
    grid = gridpoints(geometry, min_gridpoints)
    path = geometry.path
    for _ in range(MAX_REFINEMENTS + 1):
        sd = run_toppra(path, grid, velocity * safety, acceleration * safety)
        bad = excess(path, grid, sd, velocity, acceleration) > 1.0 + CHECK_TOL
        if not bad.any():
            break
        lo, gap = grid[:-1][bad], np.diff(grid)[bad]
        grid = np.sort(np.concatenate([grid, *(lo + f * gap for f in (0.25, 0.5, 0.75))]))
    else:
        raise ToppraError("TOPP-RA: limits exceeded between gridpoints after refinement")
    t = np.concatenate([[0.0], np.cumsum(2 * np.diff(grid) / (sd[:-1] + sd[1:]))])

    def evaluate(s: np.ndarray, k: np.ndarray, order: int) -> np.ndarray:
        return path.within(s, grid[k], order)

    return PathTiming(evaluate, t, grid, sd, W[0], W[-1]), len(grid)
