"""The scene's ``[plan]`` section, typed, validated and frozen: the planner's settings.

:class:`PlanSettings` is a frozen dataclass in SI units with the defaults used when the section
(or a key) is absent; :func:`parse_plan` reads it from a :class:`~swarmplan.io.fields.Fields`
table (lengths in the scene's unit) and reports a bad value as one line naming the file and the
field.

Example::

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from swarmplan.io.fields import Fields
from swarmplan.scene.limits import PLAN_LIMITS, read_size

MIN_SPACING_M = 1e-5
"""Smallest ``[plan] spacing`` [m] (10 µm): below it a motion's waypoints grow without bound."""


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
        timing: How motions are time-parametrised (:mod:`swarmplan.planner.timing.methods`):
        ``auto``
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
    """Parse ``[plan]`` (lengths in the scene's unit) into SI; absent keys keep the defaults."""
    d = PlanSettings()  # the defaults, in SI: lengths / scale and degrees are the file's units
    spacing = fields.length("spacing", scale, d.spacing / scale, positive=True)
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
    deviation_deg = math.degrees(d.timing_deviation)
    settings = PlanSettings(
        method=fields.string("method", d.method, choices=METHODS),  # type: ignore[arg-type]
        motions=fields.string("motions", d.motions, choices=MOTION_RULES),  # type: ignore[arg-type]
        line_tolerance=fields.length(
            "line_tolerance", scale, d.line_tolerance / scale, positive=True
        ),
        selection=fields.string("selection", d.selection, choices=SELECTION_COUNTS),  # type: ignore[arg-type]
        set_size=read_size(fields, "set_size", d.set_size, 1, size["set_size"]),
        set_anchors=read_size(fields, "set_anchors", d.set_anchors, 0, size["set_anchors"]),
        set_samples=read_size(fields, "set_samples", d.set_samples, 0, size["set_samples"]),
        return_to_start=fields.boolean("return_to_start", d.return_to_start),
        free_iterations=read_size(
            fields, "free_iterations", d.free_iterations, 1, size["free_iterations"]
        ),
        spacing=spacing,
        direction=fields.string("direction", d.direction, choices=DIRECTIONS),  # type: ignore[arg-type]
        rescue_seeds=read_size(fields, "rescue_seeds", d.rescue_seeds, 0, size["rescue_seeds"]),
        repair_tour=fields.boolean("repair_tour", d.repair_tour),
        max_repairs=read_size(fields, "max_repairs", d.max_repairs, 0, size["max_repairs"]),
        dwell=fields.number("dwell", d.dwell, minimum=0.0),
        rate_hz=fields.number("rate_hz", d.rate_hz, positive=True),
        timing=fields.string("timing", d.timing, choices=TIMING_METHODS),  # type: ignore[arg-type]
        timing_deviation=math.radians(
            fields.number("timing_deviation", deviation_deg, positive=True)
        ),
    )
    fields.finish()
    return settings


def _unit(scale: float) -> str:
    from swarmplan.io.units import METRES_PER_UNIT

    return next((name for name, size in METRES_PER_UNIT.items() if size == scale), "units")
