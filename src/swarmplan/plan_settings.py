"""The scene's ``[plan]`` section: how the planner builds motions between targets."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from swarmplan.fields import Fields

Direction = Literal["least_movement", "forward", "reversed"]
DIRECTIONS = ("least_movement", "forward", "reversed")


@dataclass(frozen=True)
class PlanSettings:
    """Planner settings (SI units).

    Attributes:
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
    """

    spacing: float = 1e-3
    direction: Direction = "least_movement"
    rescue_seeds: int = 2
    repair_tour: bool = True
    max_repairs: int = 8


def parse(fields: Fields, scale: float) -> PlanSettings:
    """Parse ``[plan]`` (lengths in the scene's unit) into SI."""
    settings = PlanSettings(
        spacing=fields.number("spacing", 1e-3 / scale, positive=True) * scale,
        direction=fields.string("direction", "least_movement", choices=DIRECTIONS),  # type: ignore[arg-type]
        rescue_seeds=fields.integer("rescue_seeds", 2, minimum=0),
        repair_tour=fields.boolean("repair_tour", True),
        max_repairs=fields.integer("max_repairs", 8, minimum=0),
    )
    fields.finish()
    return settings
