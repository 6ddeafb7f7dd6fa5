"""The scene's settings sections, typed, validated and frozen.

The sections are ``[tour]``, ``[collision]``, ``[order]``, ``[ik]`` and ``[plan]``.
Each section is a frozen dataclass in SI units with the defaults used when the section (or a key)
is absent, and a ``parse_*`` function that reads it from a :class:`~swarmplan.scene.fields.Fields`
table (lengths in the scene's unit) and reports a bad value as one line naming the file and the
field. Sections that pick a solver resolve their presets into the solver's own settings object
(:meth:`OrderSettings.maco`, :meth:`IKSettings.solver_settings`); the algorithms never see this
module.

Example::

    [tour]
    closed = true              # return to the first target
    first = 0                  # index of the target visited first
    [collision]
    margin = 0                 # end-effector segments keep more than this from obstacles
    link_margin = 5            # every link keeps this from obstacles along every motion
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
    [plan]
    spacing = 1                # end-effector step along lines
    direction = "least_movement"   # least_movement | forward | reversed
    rescue_seeds = 2
    repair_tour = true
    max_repairs = 8
    dwell = 0                  # seconds the arm rests at each target
    rate_hz = 250              # trajectory.csv sampling rate
    timing = "auto"            # auto | toppra-spline | toppra-blend | polyline-rest
    timing_deviation = 0.5     # deg: how far a smooth timed path may leave the checked one

The command line's options (``--solver``, ``--seed``, ``--link-margin``, …) override these.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

from swarmplan.errors import InputError
from swarmplan.ik import DLSSettings, IKCost, PSOSettings, QPSOSettings
from swarmplan.ik.problem import DEFAULT_TOLERANCE
from swarmplan.scene.fields import Fields
from swarmplan.scene.limits import PLAN_LIMITS, SizeLimit, check_size, ik_limits, order_limits
from swarmplan.tour.exact import MAX_EXACT_NODES
from swarmplan.tour.maco import PRESETS as MACO_PRESETS
from swarmplan.tour.maco import MacoSettings

MIN_SPACING_M = 1e-5
"""Smallest ``[plan] spacing`` [m] (10 µm): below it a motion's waypoints grow without bound."""


def _size(fields: Fields, key: str, default: object, minimum: int, limit: SizeLimit) -> int:
    """An integer size setting, at least ``minimum``, within its :class:`SizeLimit`."""
    value = fields.integer(key, default, minimum=minimum)
    try:
        return check_size(value, limit, field=fields.field(key), file=fields.file)
    except InputError as exc:
        raise fields.fail(key, exc.message) from None


# -- [tour] ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class TourSettings:
    """Shape of the tour.

    Attributes:
        closed: Whether the tour returns to its first target.
        first: Index of the target visited first.
    """

    closed: bool = True
    first: int = 0


def parse_tour(fields: Fields, n_targets: int) -> TourSettings:
    """Parse ``[tour]``; ``first`` must index one of the ``n_targets`` targets."""
    closed = fields.boolean("closed", True)
    first = fields.integer("first", 0, minimum=0)
    if first >= n_targets:
        raise fields.fail("first", f"expected a target index below {n_targets}, got {first}")
    fields.finish()
    return TourSettings(closed=closed, first=first)


# -- [collision] -----------------------------------------------------------------------------


@dataclass(frozen=True)
class CollisionSettings:
    """Clearances required by the collision checks.

    Attributes:
        margin: Clearance the end effector's straight segments keep from obstacles [m]
            (the paper's rule is 0: a segment is blocked only if it touches an obstacle).
        link_margin: Clearance every link of the arm keeps from obstacles along motions [m].
    """

    margin: float = 0.0
    link_margin: float = 0.0


def parse_collision(fields: Fields, scale: float) -> CollisionSettings:
    """Parse ``[collision]`` (lengths in the scene's unit) into SI."""
    settings = CollisionSettings(
        margin=fields.length("margin", scale, 0.0, minimum=0.0),
        link_margin=fields.length("link_margin", scale, 0.0, minimum=0.0),
    )
    fields.finish()
    return settings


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
            optional[key] = _size(fields, key, None, 1, limits[key])
    settings = OrderSettings(
        solver=fields.string("solver", "maco", choices=ORDER_SOLVERS),  # type: ignore[arg-type]
        preset=fields.string("preset", "tuned", choices=MACO_PRESETS),
        seed=fields.integer("seed", 0, minimum=0),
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
        return _size(fields, key, None, minimum, limits[key]) if fields.has(key) else None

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
    settings = IKSettings(
        solver=fields.string("solver", "qpso", choices=IK_SOLVERS),  # type: ignore[arg-type]
        preset=fields.string("preset", "paper", choices=IK_PRESETS),  # type: ignore[arg-type]
        particles=optional_int("particles", 1),
        iterations=optional_int("iterations", 0),
        alpha=optional_float("alpha"),
        alpha_end=optional_float("alpha_end"),
        patience=optional_int("patience", 1),
        bounds=fields.string("bounds", "reflect", choices=("reflect", "clip")),  # type: ignore[arg-type]
        movement_weight=fields.number("movement_weight", 10.0, minimum=0.0, maximum=1e6),
        movement_norm=fields.string("movement_norm", "l1", choices=("l1", "l2")),  # type: ignore[arg-type]
        joint_weights=weights,
        tolerance=fields.length("tolerance", scale, DEFAULT_TOLERANCE / scale, positive=True),
        refine=fields.boolean("refine", True),
        minimize_movement=fields.boolean("minimize_movement", True),
        restarts=_size(fields, "restarts", 40, 0, limits["restarts"]),
        seed=fields.integer("seed", 0, minimum=0),
    )
    fields.finish()
    return settings


# -- [robot] joint limits --------------------------------------------------------------------


@dataclass(frozen=True)
class JointLimitSettings:
    """The scene's joint speed and acceleration limits, in SI units.

    ``[robot] max_velocity`` and ``max_acceleration``; ``None`` where the scene gives none.

    Attributes:
        velocity: Per moving joint [rad/s or m/s], or ``None`` (the URDF's limits apply).
        acceleration: Per moving joint [rad/s² or m/s²], or ``None`` (the documented default,
            :data:`swarmplan.planner.setup.DEFAULT_ACCELERATION_PER_VELOCITY`).
    """

    velocity: tuple[float, ...] | None = None
    acceleration: tuple[float, ...] | None = None


def _per_joint(
    fields: Fields, key: str, si_factors: Sequence[float], joint_names: list[str]
) -> tuple[float, ...] | None:
    """One positive number, or one per moving joint, → SI values per joint (or ``None``)."""
    if not fields.has(key):
        return None
    value = fields.raw(key)
    n = len(si_factors)
    if isinstance(value, list):
        if len(value) != n:
            raise fields.fail(
                key,
                f"expected one number or {n} (one per moving joint: {', '.join(joint_names)}), "
                f"got {len(value)}",
            )
        numbers = [
            fields.check_number(v, f"{key}[{i}]", positive=True) for i, v in enumerate(value)
        ]
    else:
        numbers = [fields.check_number(value, key, positive=True)] * n
    return tuple(float(v * f) for v, f in zip(numbers, si_factors, strict=True))


def parse_joint_limits(
    fields: Fields, si_factors: Sequence[float], joint_names: list[str]
) -> JointLimitSettings:
    """Read ``max_velocity`` [deg/s] and ``max_acceleration`` [deg/s²] from ``[robot]``.

    Each is one positive number for every moving joint or a list of one per moving joint
    (prismatic joints in the scene unit per s and per s²). The caller finishes the table.

    Args:
        fields: The ``[robot]`` table.
        si_factors: Per moving joint, SI units per file unit (``Robot.si_factors``).
        joint_names: The moving joints, for messages.
    """
    return JointLimitSettings(
        velocity=_per_joint(fields, "max_velocity", si_factors, joint_names),
        acceleration=_per_joint(fields, "max_acceleration", si_factors, joint_names),
    )


# -- [plan] ----------------------------------------------------------------------------------

Direction = Literal["least_movement", "forward", "reversed"]
DIRECTIONS = ("least_movement", "forward", "reversed")
Method = Literal["sets", "single"]
METHODS = ("sets", "single")
MotionRule = Literal["any", "line"]
MOTION_RULES = ("any", "line")
SelectionCount = Literal["visits", "all"]
SELECTION_COUNTS = ("visits", "all")
TimingMethod = Literal["auto", "toppra-spline", "toppra-blend", "polyline-rest"]
TIMING_METHODS = ("auto", "toppra-spline", "toppra-blend", "polyline-rest")


@dataclass(frozen=True)
class PlanSettings:
    """Planner settings (SI units).

    Attributes:
        method: ``sets`` (default): every target gets a set of clear configurations, edges are
            joined by line motions between any of them (a ladder search) or else by free
            joint-space motions, and one configuration per target is chosen afterwards.
            ``single``: one least-movement configuration per target, solved in tour order, and
            straight end-effector lines tracked between them (the planner before sets; kept as
            the baseline ``scripts/bench_plan.py`` compares with).
        motions: ``any``: an edge without a line motion is joined by a free motion (its cost
            is the free motion's end-effector path length); ``line``: the paper's strict rule,
            an edge without a line motion is blocked.
        line_tolerance: Largest distance of the end effector from the segment along a line
            motion, at every point of the executed joint-space lines [m] (and from the target
            during a reconfiguration).
        selection: Which motions' joint movement the choice of configurations minimises:
            ``visits`` (the paper's Table 2: from the start through every target once) or
            ``all`` (every motion, with the return to the first target and to the start).
        set_size: Most configurations kept per target.
        set_anchors: Random anchors of the per-target QPSO solves (besides the start).
        set_samples: Random configurations projected onto each target (self-motion sampling).
        return_to_start: Add a free motion from the last target back to the start
            configuration.
        free_iterations: RRT-Connect iteration budget of one free-motion query.
        spacing: Largest end-effector step between motion waypoints along a line [m].
        direction: Which way a closed tour runs from its first target: ``least_movement``
            solves IK both ways and keeps the one with less total joint movement;
            ``forward``/``reversed`` take the solver's order as found or reversed. (Length is the
            same both ways; joint movement is not: the paper leaves this open.)
        rescue_seeds: Extra IK solves (paper preset, new seeds) for a target whose
            least-movement configuration is not clear of the obstacles.
        repair_tour: When the whole arm cannot follow an edge's straight segment clear of the
            obstacles (both end configurations being clear), block that edge and order again.
            The paper checks only the end effector's segment; this makes the tour arm-aware.
        max_repairs: Largest number of such re-orderings.
        dwell: Time the arm rests at each target [s] (once per target, at its first arrival;
            at most :data:`MAX_DWELL_S`).
        rate_hz: Sampling rate of ``trajectory.csv`` [Hz] (at most :data:`MAX_RATE_HZ`).
        timing: How motions are time-parametrised (:mod:`swarmplan.planner.timing`): ``auto``
            (the fastest of a TOPP-RA spline, a TOPP-RA circular blend and stopping at every
            corner, each smooth path re-checked with the arm), or one of those alone.
        timing_deviation: Budget for a smooth timed path's joint-space distance from the
            checked polyline [rad] (the file gives degrees).
    """

    method: Method = "sets"
    motions: MotionRule = "any"
    line_tolerance: float = 1e-3
    selection: SelectionCount = "visits"
    set_size: int = 8
    set_anchors: int = 8
    set_samples: int = 128
    return_to_start: bool = False
    free_iterations: int = 10_000
    spacing: float = 1e-3
    direction: Direction = "least_movement"
    rescue_seeds: int = 2
    repair_tour: bool = True
    max_repairs: int = 8
    dwell: float = 0.0
    rate_hz: float = 250.0
    timing: TimingMethod = "auto"
    timing_deviation: float = math.radians(0.5)


MAX_RATE_HZ = 1000.0
"""Largest ``[plan] rate_hz`` (a 1 kHz joint controller, the Panda's; more only grows the file)."""

MAX_DWELL_S = 3600.0
"""Largest ``[plan] dwell`` [s] (trajectory.csv holds every sample of the dwells too)."""


def parse_plan(fields: Fields, scale: float) -> PlanSettings:
    """Parse ``[plan]`` (lengths in the scene's unit) into SI."""
    spacing = fields.length("spacing", scale, 1e-3 / scale, positive=True)
    if spacing < MIN_SPACING_M:
        raise fields.fail(
            "spacing",
            f"expected at least {MIN_SPACING_M / scale:g} {_unit(scale)} ({MIN_SPACING_M:g} m), "
            f"got {spacing / scale:g}: finer steps only make motions slower to check",
        )
    size = PLAN_LIMITS
    for key, bound, unit in (("rate_hz", MAX_RATE_HZ, "Hz"), ("dwell", MAX_DWELL_S, "s")):
        value = fields.table.get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value > bound:
            raise fields.fail(key, f"expected at most {bound:g} {unit}, got {value!r}")
    settings = PlanSettings(
        method=fields.string("method", "sets", choices=METHODS),  # type: ignore[arg-type]
        motions=fields.string("motions", "any", choices=MOTION_RULES),  # type: ignore[arg-type]
        line_tolerance=fields.length("line_tolerance", scale, 1e-3 / scale, positive=True),
        selection=fields.string("selection", "visits", choices=SELECTION_COUNTS),  # type: ignore[arg-type]
        set_size=_size(fields, "set_size", 8, 1, size["set_size"]),
        set_anchors=_size(fields, "set_anchors", 8, 0, size["set_anchors"]),
        set_samples=_size(fields, "set_samples", 128, 0, size["set_samples"]),
        return_to_start=fields.boolean("return_to_start", False),
        free_iterations=_size(fields, "free_iterations", 10_000, 1, size["free_iterations"]),
        spacing=spacing,
        direction=fields.string("direction", "least_movement", choices=DIRECTIONS),  # type: ignore[arg-type]
        rescue_seeds=_size(fields, "rescue_seeds", 2, 0, size["rescue_seeds"]),
        repair_tour=fields.boolean("repair_tour", True),
        max_repairs=_size(fields, "max_repairs", 8, 0, size["max_repairs"]),
        dwell=fields.number("dwell", 0.0, minimum=0.0),
        rate_hz=fields.number("rate_hz", 250.0, positive=True),
        timing=fields.string("timing", "auto", choices=TIMING_METHODS),  # type: ignore[arg-type]
        timing_deviation=math.radians(fields.number("timing_deviation", 0.5, positive=True)),
    )
    fields.finish()
    return settings


def _unit(scale: float) -> str:
    from swarmplan.scene.units import METRES_PER_UNIT

    return next((name for name, size in METRES_PER_UNIT.items() if size == scale), "units")
