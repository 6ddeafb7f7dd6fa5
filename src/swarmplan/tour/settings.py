"""The scene's ``[order]`` section: which tour solver runs, and its main parameters.

Example::

    [order]
    solver = "maco"        # maco | exact | two-opt
    preset = "tuned"       # paper | tuned (MACO only)
    groups = 3             # MACO groups (default: the preset's)
    ants = 120             # default: the preset's
    iterations = 200       # default: the preset's
    seed = 0

The command line's ``--solver``, ``--preset``, ``--groups``, ``--ants``, ``--iterations`` and
``--seed`` override these.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from swarmplan.errors import InputError
from swarmplan.fields import Fields
from swarmplan.tour.maco import PRESETS, MacoSettings
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult

Solver = Literal["maco", "exact", "two-opt"]
SOLVERS: tuple[str, ...] = ("maco", "exact", "two-opt")


@dataclass(frozen=True)
class OrderSettings:
    """How the targets are ordered.

    Attributes:
        solver: ``maco`` (ACS/MACO), ``exact`` (Held–Karp) or ``two-opt`` (baseline).
        preset: MACO parameter preset (``paper`` or ``tuned``).
        groups: MACO groups; ``None`` keeps the preset's.
        ants: MACO ants per iteration; ``None`` keeps the preset's.
        iterations: MACO iterations; ``None`` keeps the preset's.
        seed: Seed of the random generator.
    """

    solver: Solver = "maco"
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


def parse(fields: Fields, scale: float) -> OrderSettings:
    """Parse ``[order]`` (no lengths in it; ``scale`` is unused)."""
    del scale
    optional = {}
    for key in ("groups", "ants", "iterations"):
        if fields.raw(key, None) is not None:  # raw() also marks the key as known
            optional[key] = fields.integer(key, minimum=1)
    settings = OrderSettings(
        solver=fields.string("solver", "maco", choices=SOLVERS),  # type: ignore[arg-type]
        preset=fields.string("preset", "tuned", choices=PRESETS),
        seed=fields.integer("seed", 0, minimum=0),
        **optional,  # type: ignore[arg-type]
    )
    fields.finish()
    try:
        settings.maco()
    except InputError as exc:  # an inconsistent combination, e.g. ants not a multiple of groups
        raise fields.fail(None, exc.message, exc.choices) from None
    return settings


def scene_order_settings(scene) -> OrderSettings:
    """A scene's ``[order]`` settings (the defaults when the section is absent)."""
    settings = scene.settings.get("order")
    return settings if isinstance(settings, OrderSettings) else OrderSettings()


def run_order(problem: TourProblem, settings: OrderSettings, on_improve=None) -> TourResult:
    """Solve ``problem`` with the solver ``settings`` selects (MACO with its seed by default).

    ``on_improve(iteration, order, length_m)`` is passed to MACO (live viewers).
    """
    from swarmplan.tour.exact import solve_exact
    from swarmplan.tour.local_search import solve_two_opt
    from swarmplan.tour.maco import solve_maco

    if settings.solver == "exact":
        return solve_exact(problem)
    if settings.solver == "two-opt":
        return solve_two_opt(problem)
    return solve_maco(problem, settings.maco(), seed=settings.seed, on_improve=on_improve)
