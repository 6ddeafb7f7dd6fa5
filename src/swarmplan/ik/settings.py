"""The scene's ``[ik]`` section → :class:`IKSettings`, and the solver they select.

Keys (all optional; lengths in the scene's unit)::

    [ik]
    solver = "qpso"            # qpso | pso | dls
    preset = "paper"           # paper (100 particles, 1000 iterations, α = 0.5) | fast
    particles = 100            # override the preset's swarm size
    iterations = 1000          # override the preset's iteration cap
    alpha = 0.5                # QPSO α (start value when alpha_end is given)
    alpha_end = 0.5            # QPSO: decrease α linearly to this value
    patience = 30              # stop after this many iterations with the best moving < 0.001°
    bounds = "reflect"         # reflect | clip at the joint limits
    movement_weight = 10       # w of Eq. 5, per radian
    movement_norm = "l1"       # l1 (Σ|Δθ|, the paper) | l2
    joint_weights = [1, ...]   # per-joint factors on |Δθ_i|
    tolerance = 1e-6           # position error counted as reached (default 1e-9 m)
    refine = true              # local refinement after the swarm
    minimize_movement = true   # SLSQP minimum-movement stage of the refinement
    restarts = 40              # random restarts when no swarm candidate converges
    seed = 0
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from swarmplan.fields import Fields
from swarmplan.ik.dls import DLSSettings
from swarmplan.ik.problem import DEFAULT_TOLERANCE
from swarmplan.ik.pso import PSOSettings
from swarmplan.ik.qpso import QPSOSettings

SOLVERS = ("qpso", "pso", "dls")
PRESETS = ("paper", "fast")

Solver = Literal["qpso", "pso", "dls"]
Preset = Literal["paper", "fast"]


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

    solver: Solver = "qpso"
    preset: Preset = "paper"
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


def parse(fields: Fields, scale: float) -> IKSettings:
    """Parse ``[ik]`` (lengths in the scene's unit) into SI settings."""

    def optional_int(key: str, minimum: int) -> int | None:
        return fields.integer(key, minimum=minimum) if fields.has(key) else None

    def optional_float(key: str) -> float | None:
        return fields.number(key, positive=True) if fields.has(key) else None

    weights = None
    if fields.has("joint_weights"):
        values = fields.vector("joint_weights")
        for i, value in enumerate(values):
            if value < 0:
                raise fields.fail(f"joint_weights[{i}]", f"expected a number >= 0, got {value:g}")
        weights = tuple(float(v) for v in values)
    settings = IKSettings(
        solver=fields.string("solver", "qpso", choices=SOLVERS),
        preset=fields.string("preset", "paper", choices=PRESETS),
        particles=optional_int("particles", 1),
        iterations=optional_int("iterations", 0),
        alpha=optional_float("alpha"),
        alpha_end=optional_float("alpha_end"),
        patience=optional_int("patience", 1),
        bounds=fields.string("bounds", "reflect", choices=("reflect", "clip")),
        movement_weight=fields.number("movement_weight", 10.0, minimum=0.0),
        movement_norm=fields.string("movement_norm", "l1", choices=("l1", "l2")),
        joint_weights=weights,
        tolerance=fields.number("tolerance", DEFAULT_TOLERANCE / scale, positive=True) * scale,
        refine=fields.boolean("refine", True),
        minimize_movement=fields.boolean("minimize_movement", True),
        restarts=fields.integer("restarts", 40, minimum=0),
        seed=fields.integer("seed", 0, minimum=0),
    )
    fields.finish()
    return settings
