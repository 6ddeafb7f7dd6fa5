"""The scene's ``[collision]`` section: clearance margins for segments and for the arm."""

from __future__ import annotations

from dataclasses import dataclass

from swarmplan.fields import Fields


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


def parse(fields: Fields, scale: float) -> CollisionSettings:
    """Parse ``[collision]`` (lengths in the scene's unit) into SI."""
    settings = CollisionSettings(
        margin=fields.number("margin", 0.0, minimum=0.0) * scale,
        link_margin=fields.number("link_margin", 0.0, minimum=0.0) * scale,
    )
    fields.finish()
    return settings
