"""`IKProblem`: one position target, the previous configuration and the cost of the paper's Eq. 5.

Eq. 5 of the paper is ``Y(q) = ‖t − p(q)‖ + w · Σ|Δθ|`` with ``Δθ = q − q_prev``. The position
error is measured in the scene's length unit (mm for the paper) and ``Δθ`` in radians with
``w = 10`` (with degrees the movement term would swamp the error term; see the seed's NOTES.md).

Variants (all switchable on the problem):

* ``movement_norm="l1"`` (the paper's Σ|Δθ|) or ``"l2"`` (‖Δθ‖₂),
* ``joint_weights``: a per-joint factor on |Δθ_i| (default 1 for every joint),
* ``clearance``: any callable ``clearance(Q (N, nq)) -> (N,)`` minimum distance [m] between
  the arm and the obstacles (e.g. ``swarmplan.collision.ArmChecker(...).configs_clear(Q)
  .min_distance``); configurations closer than ``link_margin`` pay
  ``clearance_weight · (margin − d)`` in the scene unit per scene unit of intrusion.

Which minimiser is "the" solution. Because Eq. 5 adds movement to a (non-squared) error norm,
its exact minimiser need not lie at zero error: where the arm's position Jacobian is weak (near
singularities, ``σ_min(J) < w·√n`` in scene-unit/rad) Eq. 5 prefers a little error and less
movement. swarmplan's decision (see :mod:`swarmplan.ik.refine`): the swarm minimises Eq. 5 to
find the least-movement *basin*, and the refinement then solves the constrained problem
"minimum movement subject to error ≤ ``tolerance``" (1e-6 mm by default). The reported ``cost``
is Eq. 5 evaluated at the returned configuration.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from swarmplan.errors import InputError
from swarmplan.robot import Robot

MovementNorm = Literal["l1", "l2"]
ClearanceFn = Callable[[np.ndarray], np.ndarray]
"""Whole-arm clearance of configurations: ``Q (N, nq) -> (N,)`` [m] (negative: penetration)."""
MarginTest = Callable[[np.ndarray], np.ndarray]
"""``keeps_margin(Q (N, nq)) -> (N,) bool``: True where a configuration keeps ``link_margin``
(a collision test, no distance)."""

DEFAULT_TOLERANCE = 1e-9
"""Position tolerance that counts as reached [m] (1e-6 mm)."""


@dataclass(frozen=True)
class IKCost:
    """The cost of Eq. 5 and what counts as reached, shared by every target of a sequence.

    Attributes:
        movement_weight: ``w`` of Eq. 5 [cost per rad].
        movement_norm: ``"l1"`` (Σ|Δθ|, the paper) or ``"l2"``.
        joint_weights: Per-joint factors on |Δθ_i| (``None``: all 1).
        tolerance: Position error counted as reached [m].
    """

    movement_weight: float = 10.0
    movement_norm: MovementNorm = "l1"
    joint_weights: tuple[float, ...] | None = None
    tolerance: float = DEFAULT_TOLERANCE


@dataclass(frozen=True)
class IKProblem:
    """A position-IK problem with the paper's least-movement cost (Eq. 5) and its variants.

    Build it with :meth:`build` (which validates and normalises the inputs); solvers trust it.

    Attributes:
        robot: The arm.
        target: Target position of the end effector in the world frame, shape (3,) [m].
        previous: The configuration the arm comes from, shape (nq,) [rad or m].
        lower: Lower joint limits used by the solvers, shape (nq,) [rad or m].
        upper: Upper joint limits, shape (nq,) [rad or m].
        unit_scale: Metres per length unit of the error term (1e-3: errors in mm).
        movement_weight: ``w`` of Eq. 5 (cost per radian of movement).
        movement_norm: ``"l1"`` (Σ|Δθ|, the paper) or ``"l2"`` (‖Δθ‖₂).
        joint_weights: Per-joint factors on |Δθ_i|, shape (nq,).
        tolerance: Position error that counts as reached [m].
        clearance: Optional whole-arm clearance callable (see the module docstring).
        link_margin: Clearance below which the penalty applies [m].
        clearance_weight: Penalty per unit of intrusion (cost units per scene length unit).
        keeps_margin: Optional cheap test of the configurations that keep ``link_margin``; with
            it the penalty asks ``clearance`` only for the others (the same penalty: theirs is
            zero; profile: the distances of whole swarms were most of a clutter scene's
            clearance rescue).
    """

    robot: Robot
    target: np.ndarray
    previous: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    unit_scale: float = 1e-3
    movement_weight: float = 10.0
    movement_norm: MovementNorm = "l1"
    joint_weights: np.ndarray = field(default_factory=lambda: np.ones(0))
    tolerance: float = DEFAULT_TOLERANCE
    clearance: ClearanceFn | None = None
    link_margin: float = 0.0
    clearance_weight: float = 1000.0
    keeps_margin: MarginTest | None = None

    @classmethod
    def build(
        cls,
        robot: Robot,
        target: np.ndarray,
        previous: np.ndarray,
        *,
        unit_scale: float = 1e-3,
        movement_weight: float = 10.0,
        movement_norm: MovementNorm = "l1",
        joint_weights: np.ndarray | None = None,
        tolerance: float = DEFAULT_TOLERANCE,
        clearance: ClearanceFn | None = None,
        link_margin: float = 0.0,
        clearance_weight: float = 1000.0,
        lower: np.ndarray | None = None,
        upper: np.ndarray | None = None,
        keeps_margin: MarginTest | None = None,
    ) -> IKProblem:
        """Validate the inputs and build a problem.

        Args:
            robot: The arm.
            target: Target position, shape (3,) [m].
            previous: Previous configuration, shape (nq,) [rad or m]; must lie inside the limits.
            unit_scale: Metres per length unit of the error term (1e-3 for mm).
            movement_weight: ``w`` of Eq. 5 [cost per rad].
            movement_norm: ``"l1"`` or ``"l2"``.
            joint_weights: Per-joint weights on |Δθ_i| (default all 1).
            tolerance: Position error counted as reached [m].
            clearance: Optional clearance callable ``Q (N, nq) -> (N,)`` [m].
            link_margin: Clearance the arm should keep [m].
            clearance_weight: Penalty weight per scene unit of intrusion.
            lower: Joint limits to use instead of the robot's (must be finite).
            upper: Joint limits to use instead of the robot's (must be finite).
            keeps_margin: Optional ``Q -> bool (N,)``: which configurations keep
                ``link_margin`` (see the class).

        Raises:
            InputError: On a bad shape, a non-finite value or a start outside the limits.
        """
        lo, hi = _checked_limits(robot, lower, upper)
        t = np.asarray(target, dtype=float).reshape(-1).copy()
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"target must be 3 finite numbers, got {t.tolist()}", field="target")
        q0 = _checked_start(robot, previous, lo, hi)
        weights = _checked_weights(robot.nq, joint_weights)
        _check_cost_terms(movement_norm, unit_scale, tolerance, movement_weight)
        return cls(
            robot=robot,
            target=t,
            previous=q0,
            lower=lo,
            upper=hi,
            unit_scale=float(unit_scale),
            movement_weight=float(movement_weight),
            movement_norm=movement_norm,
            joint_weights=weights.copy(),
            tolerance=float(tolerance),
            clearance=clearance,
            link_margin=float(link_margin),
            clearance_weight=float(clearance_weight),
            keeps_margin=keeps_margin,
        )

    @property
    def nq(self) -> int:
        """Number of joints."""
        return self.robot.nq

    # -- cost terms, batched over configurations Q (N, nq) ----------------------------------
    def movement(self, Q: np.ndarray) -> np.ndarray:
        """Weighted movement from :attr:`previous`, L1 or L2, shape (N,) [rad]."""
        D = np.abs(np.atleast_2d(Q) - self.previous) * self.joint_weights
        if self.movement_norm == "l1":
            return D.sum(axis=1)
        return np.sqrt((D * D).sum(axis=1))

    def errors(self, Q: np.ndarray) -> np.ndarray:
        """Position error of each configuration, shape (N,) [m] (one ``fk_batch`` call)."""
        P = self.robot.fk_batch(np.atleast_2d(Q))
        return np.linalg.norm(P - self.target, axis=1)

    def penalty(self, Q: np.ndarray) -> np.ndarray:
        """Clearance penalty, shape (N,) [cost units]; zeros without a clearance callable."""
        Q = np.atleast_2d(Q)
        if self.clearance is None:
            return np.zeros(len(Q))
        if self.keeps_margin is None:
            d = np.asarray(self.clearance(Q), dtype=float).reshape(len(Q))
        else:
            d = np.full(len(Q), np.inf)
            near = ~np.asarray(self.keeps_margin(Q), dtype=bool).reshape(len(Q))
            if near.any():
                d[near] = np.asarray(self.clearance(Q[near]), dtype=float).reshape(-1)
        intrusion = np.maximum(self.link_margin - d, 0.0) / self.unit_scale
        return self.clearance_weight * intrusion

    def evaluate(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. 5 cost and position error of a whole swarm at once.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].

        Returns:
            ``(cost (N,), error (N,) [m])``; the cost is in scene-unit-equivalents.
        """
        Q = np.atleast_2d(Q)
        err = self.errors(Q)
        cost = err / self.unit_scale + self.movement_weight * self.movement(Q)
        if self.clearance is not None:
            cost = cost + self.penalty(Q)
        return cost, err

    def cost(self, Q: np.ndarray) -> np.ndarray:
        """Eq. 5 cost (plus the optional clearance penalty), shape (N,)."""
        return self.evaluate(Q)[0]

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` configurations drawn uniformly inside the limits, shape (n, nq)."""
        return rng.uniform(self.lower, self.upper, size=(n, self.nq))

    def keep_inside(self, Q: np.ndarray, mode: str = "reflect") -> np.ndarray:
        """Bring configurations back inside the limits (in place and returned).

        ``"reflect"`` mirrors an overshoot at the violated limit (a particle that leaves by
        δ re-enters by δ), then clips whatever is still outside (an overshoot larger than the
        range); ``"clip"`` clips to the limit.
        """
        lo, hi = self.lower, self.upper
        if mode == "reflect":
            Q = np.where(np.greater(Q, hi), 2 * hi - Q, Q)
            Q = np.where(np.less(Q, lo), 2 * lo - Q, Q)
        return np.clip(Q, lo, hi, out=Q)


def _checked_limits(
    robot: Robot, lower: np.ndarray | None, upper: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """The joint limits to solve within: ``lower`` and ``upper``, or the robot's [rad or m].

    Returns:
        Copies ``(lower, upper)``, shape (nq,) each.

    Raises:
        InputError: A wrong shape, a non-finite limit (a continuous joint) or lower > upper.
    """
    nq = robot.nq
    lo = np.asarray(robot.lower if lower is None else lower, dtype=float).copy()
    hi = np.asarray(robot.upper if upper is None else upper, dtype=float).copy()
    if lo.shape != (nq,) or hi.shape != (nq,):
        raise InputError(f"joint limits must have {nq} values each", field="limits")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
        raise InputError(
            "joint limits must be finite with lower ≤ upper (give continuous joints limits)",
            field="limits",
        )
    return lo, hi


def _checked_start(
    robot: Robot, previous: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """The configuration the arm comes from, shape (nq,) [rad or m], clipped into the limits.

    Values up to 1e-12 outside a limit (rounding) are accepted and clipped.

    Raises:
        InputError: A wrong shape, a non-finite value, or a joint outside its limits (named).
    """
    nq = robot.nq
    q0 = np.asarray(previous, dtype=float).reshape(-1).copy()
    if q0.shape != (nq,) or not np.all(np.isfinite(q0)):
        raise InputError(
            f"start configuration must have {nq} finite values, got shape {q0.shape}",
            field="start",
        )
    outside = np.flatnonzero((q0 < lo - 1e-12) | (q0 > hi + 1e-12))
    if outside.size:
        i = int(outside[0])
        raise InputError(
            f"start configuration is outside joint {robot.joint_names[i]!r}'s limits: "
            f"{q0[i]:.6g} not in [{lo[i]:.6g}, {hi[i]:.6g}] (rad or m)",
            field=f"start[{i}]",
        )
    return np.clip(q0, lo, hi)


def _checked_weights(nq: int, joint_weights: np.ndarray | None) -> np.ndarray:
    """Per-joint factors on |Δθ_i|, shape (nq,) (default: all 1).

    Raises:
        InputError: A wrong shape, a negative or a non-finite weight.
    """
    weights = np.ones(nq) if joint_weights is None else np.asarray(joint_weights, float)
    if weights.shape != (nq,) or np.any(weights < 0) or not np.all(np.isfinite(weights)):
        raise InputError(f"joint_weights must be {nq} numbers ≥ 0", field="joint_weights")
    return weights


def _check_cost_terms(
    movement_norm: str, unit_scale: float, tolerance: float, movement_weight: float
) -> None:
    """Refuse an unknown movement norm, a scale or tolerance [m] ≤ 0, or a weight < 0.

    Raises:
        InputError: The first bad one, named.
    """
    if movement_norm not in ("l1", "l2"):
        raise InputError(
            f"unknown movement norm {movement_norm!r}",
            field="movement_norm",
            choices=["l1", "l2"],
        )
    for name, value in (
        ("unit_scale", unit_scale),
        ("tolerance", tolerance),
    ):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive number, got {value!r}", field=name)
    if not (np.isfinite(movement_weight) and movement_weight >= 0):
        raise InputError("movement_weight must be ≥ 0", field="movement_weight")
