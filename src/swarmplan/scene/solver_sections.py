"""The scene's solver sections, typed, validated and frozen: ``[order]`` and ``[ik]``.

Each section picks a solver and a parameter preset. It is a frozen dataclass in SI units with the
defaults used when the section (or a key) is absent, and a ``parse_*`` function that reads it from
a :class:`~swarmplan.io.fields.Fields` table (lengths in the scene's unit) and reports a bad
value as one line naming the file and the field. Each resolves its preset into the solver's own
settings object (:meth:`OrderSettings.maco`, :meth:`IKSettings.solver_settings`); the algorithms
never see this module.

Example::

    [order]
    solver = "maco"            # maco | exact | two-opt | lkh (pip install 'swarmplan[lkh]')
    preset = "tuned"           # paper | tuned (MACO only)
    groups = 3                 # MACO groups (default: the preset's); also ants, iterations
    seed = 0
    [ik]
    solver = "qpso"            # qpso | pso | dls
    preset = "paper"           # paper (100 particles, 1000 iterations, α = 0.5) | fast
    particles = 100            # override the preset's swarm size; also iterations, patience
    alpha = 0.5                # QPSO α (start value when alpha_end is given)
    alpha_end = 0.5            # QPSO: decrease α linearly to this value
    bounds = "reflect"         # reflect | clip at the joint limits
    movement_weight = 10       # w of Eq. 5, per radian
    movement_norm = "l1"       # l1 (Σ|Δθ|, the paper) | l2
    joint_weights = [1, ...]   # per-joint factors on |Δθ_i|
    tolerance = 1e-6           # position error counted as reached (default 1e-9 m)
    refine = true              # local refinement after the swarm
    minimize_movement = true   # SLSQP minimum-movement stage of the refinement
    restarts = 40              # random restarts when no swarm candidate converges
    seed = 0

The command line's options (``--solver``, ``--seed``, …) override these.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from swarmplan.errors import InputError
from swarmplan.ik import DLSSettings, IKCost, PSOSettings, QPSOSettings
from swarmplan.ik.problem import DEFAULT_TOLERANCE
from swarmplan.io.fields import Fields
from swarmplan.scene.limits import ik_limits, order_limits, read_size
from swarmplan.tour.colony.maco import PRESETS as MACO_PRESETS
from swarmplan.tour.colony.maco import MacoSettings
from swarmplan.tour.exact import MAX_EXACT_NODES

# -- [order] ---------------------------------------------------------------------------------

OrderSolver = Literal["maco", "exact", "two-opt", "lkh"]
ORDER_SOLVERS: tuple[str, ...] = ("maco", "exact", "two-opt", "lkh")


@dataclass(frozen=True)
class OrderSettings:
    """How the targets are ordered.

    Attributes:
        solver: ``maco`` (ACS/MACO), ``exact`` (Held–Karp), ``two-opt`` (baseline) or ``lkh``
            (LKH-3 through the optional ``elkai`` package: ``pip install 'swarmplan[lkh]'``).
        preset: MACO parameter preset (``paper`` or ``tuned``).
        groups: MACO groups; ``None`` keeps the preset's.
        ants: MACO ants per iteration; ``None`` keeps the preset's.
        iterations: MACO iterations; ``None`` keeps the preset's.
        seed: Seed of the random generator.
    """

    solver: OrderSolver = "maco"
    preset: str = "tuned"
    groups: int | None = None
    ants: int | None = None
    iterations: int | None = None
    seed: int = 0

    def with_overrides(self, **values: object) -> OrderSettings:
        """A copy with the given (not ``None``) values replaced."""
        return replace(self, **{k: v for k, v in values.items() if v is not None})  # type: ignore[arg-type]

    def maco(self) -> MacoSettings:
        """The MACO parameters these settings select."""
        return MacoSettings.preset(
            self.preset, groups=self.groups, ants=self.ants, iterations=self.iterations
        )


def parse_order(fields: Fields, n_targets: int = 2) -> OrderSettings:
    """Parse ``[order]`` (it has no lengths); sizes are bounded for ``n_targets`` targets."""
    optional = {}
    limits = order_limits(n_targets)
    for key in ("groups", "ants", "iterations"):
        if fields.raw(key, None) is not None:  # raw() also marks the key as known
            optional[key] = read_size(fields, key, None, 1, limits[key])
    d = OrderSettings()
    settings = OrderSettings(
        solver=fields.string("solver", d.solver, choices=ORDER_SOLVERS),  # type: ignore[arg-type]
        preset=fields.string("preset", d.preset, choices=MACO_PRESETS),
        seed=fields.integer("seed", d.seed, minimum=0),
        **optional,  # type: ignore[arg-type]
    )
    if settings.solver == "exact" and n_targets > MAX_EXACT_NODES:
        raise fields.fail(
            "solver",
            f"the exact solver handles at most {MAX_EXACT_NODES} targets, this scene has "
            f'{n_targets}; use solver = "maco"',
        )
    fields.finish()
    try:
        settings.maco()
    except InputError as exc:  # an inconsistent combination, e.g. ants not a multiple of groups
        raise fields.fail(None, exc.message, exc.choices) from None
    return settings


# -- [ik] ------------------------------------------------------------------------------------

IK_SOLVERS = ("qpso", "pso", "dls")
IK_PRESETS = ("paper", "fast")
BOUNDS = ("reflect", "clip")
MOVEMENT_NORMS = ("l1", "l2")
IKSolver = Literal["qpso", "pso", "dls"]
IKPreset = Literal["paper", "fast"]


@dataclass(frozen=True)
class IKSettings:
    """IK settings of a scene (SI units).

    Attributes:
        solver: ``qpso``, ``pso`` or ``dls``.
        preset: ``paper`` or ``fast``.
        particles: Swarm size override (``None``: the preset's).
        iterations: Iteration cap override.
        alpha: QPSO α override.
        alpha_end: QPSO final α of a linear decrease override.
        patience: Stall-iteration override.
        bounds: ``reflect`` or ``clip`` (QPSO).
        movement_weight: ``w`` of Eq. 5 [per rad].
        movement_norm: ``l1`` or ``l2``.
        joint_weights: Per-joint weights on |Δθ_i| (``None``: all 1).
        tolerance: Position error counted as reached [m].
        refine: Run the local refinement.
        minimize_movement: Run its minimum-movement stage.
        restarts: Random restarts of the refinement (and of DLS).
        seed: Base seed; target k of a sequence uses ``seed + k``.
    """

    solver: IKSolver = "qpso"
    preset: IKPreset = "paper"
    particles: int | None = None
    iterations: int | None = None
    alpha: float | None = None
    alpha_end: float | None = None
    patience: int | None = None
    bounds: Literal["reflect", "clip"] = "reflect"
    movement_weight: float = 10.0
    movement_norm: Literal["l1", "l2"] = "l1"
    joint_weights: tuple[float, ...] | None = None
    tolerance: float = DEFAULT_TOLERANCE
    refine: bool = True
    minimize_movement: bool = True
    restarts: int = 40
    seed: int = 0

    def solver_settings(self) -> QPSOSettings | PSOSettings | DLSSettings:
        """The selected solver's settings: the preset with this section's overrides."""
        if self.solver == "dls":
            return replace(DLSSettings(), restarts=self.restarts)
        if self.solver == "qpso":
            base = QPSOSettings.paper() if self.preset == "paper" else QPSOSettings.fast()
            changes: dict = {"bounds": self.bounds}
            if self.alpha is not None:
                changes["alpha"] = self.alpha
            if self.alpha_end is not None:
                changes["alpha_end"] = self.alpha_end
        else:
            base = PSOSettings.paper() if self.preset == "paper" else PSOSettings.fast()
            changes = {}
        for key in ("particles", "iterations", "patience"):
            value = getattr(self, key)
            if value is not None:
                changes[key] = value
        refine = replace(
            base.refine,
            enabled=self.refine,
            minimize_movement=self.minimize_movement,
            restarts=self.restarts,
        )
        return replace(base, refine=refine, **changes)

    def cost(self) -> IKCost:
        """The cost of Eq. 5 (and the tolerance) these settings select."""
        return IKCost(
            movement_weight=self.movement_weight,
            movement_norm=self.movement_norm,
            joint_weights=self.joint_weights,
            tolerance=self.tolerance,
        )


def parse_ik(fields: Fields, scale: float, n_joints: int | None = None) -> IKSettings:
    """Parse ``[ik]`` (lengths in the scene's unit) into SI settings.

    Args:
        fields: The ``[ik]`` table.
        scale: Metres per file unit.
        n_joints: The arm's moving joints: ``joint_weights`` must have one per joint, and the
            swarm's size is bounded by the memory it takes for them.
    """
    limits = ik_limits(n_joints or 1)

    def optional_int(key: str, minimum: int) -> int | None:
        return read_size(fields, key, None, minimum, limits[key]) if fields.has(key) else None

    def optional_float(key: str) -> float | None:
        return fields.number(key, positive=True, maximum=10.0) if fields.has(key) else None

    weights = None
    if fields.has("joint_weights"):
        values = fields.vector("joint_weights")
        if n_joints is not None and len(values) != n_joints:
            raise fields.fail(
                "joint_weights",
                f"expected {n_joints} weights, one per moving joint, got {len(values)}",
            )
        for i, value in enumerate(values):
            if value < 0:
                raise fields.fail(f"joint_weights[{i}]", f"expected a number >= 0, got {value:g}")
            if value > 1e6:
                raise fields.fail(f"joint_weights[{i}]", f"expected a number <= 1e6, got {value:g}")
        weights = tuple(float(v) for v in values)
    d = IKSettings()
    settings = IKSettings(
        solver=fields.string("solver", d.solver, choices=IK_SOLVERS),  # type: ignore[arg-type]
        preset=fields.string("preset", d.preset, choices=IK_PRESETS),  # type: ignore[arg-type]
        particles=optional_int("particles", 1),
        iterations=optional_int("iterations", 0),
        alpha=optional_float("alpha"),
        alpha_end=optional_float("alpha_end"),
        patience=optional_int("patience", 1),
        bounds=fields.string("bounds", d.bounds, choices=BOUNDS),  # type: ignore[arg-type]
        movement_weight=fields.number(
            "movement_weight", d.movement_weight, minimum=0.0, maximum=1e6
        ),
        movement_norm=fields.string("movement_norm", d.movement_norm, choices=MOVEMENT_NORMS),  # type: ignore[arg-type]
        joint_weights=weights,
        tolerance=fields.length("tolerance", scale, d.tolerance / scale, positive=True),
        refine=fields.boolean("refine", d.refine),
        minimize_movement=fields.boolean("minimize_movement", d.minimize_movement),
        restarts=read_size(fields, "restarts", d.restarts, 0, limits["restarts"]),
        seed=fields.integer("seed", d.seed, minimum=0),
    )
    fields.finish()
    return settings
