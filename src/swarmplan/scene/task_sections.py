"""The scene's task sections, typed, validated and frozen: the tour, clearances, joint limits.

The sections are ``[tour]``, ``[collision]`` and the joint limits of ``[robot]``: what a plan
must satisfy whichever solvers make it. Each is a frozen dataclass in SI units with the defaults
used when the section (or a key) is absent, and a ``parse_*`` function that reads it from a
:class:`~swarmplan.io.fields.Fields` table (lengths in the scene's unit) and reports a bad value
as one line naming the file and the field. The solver sections are in
:mod:`swarmplan.scene.solver_sections`, the planner's in :mod:`swarmplan.scene.plan_section`.

Example::

    [tour]
    closed = true              # return to the first target
    first = 0                  # index of the target visited first
    [collision]
    margin = 0                 # end-effector segments keep more than this from obstacles
    link_margin = 5            # every link keeps this from obstacles along every motion

The command line's options (``--link-margin``, …) override these.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from swarmplan.io.fields import Fields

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
    d = TourSettings()
    closed = fields.boolean("closed", d.closed)
    first = fields.integer("first", d.first, minimum=0)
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
    d = CollisionSettings()
    settings = CollisionSettings(
        margin=fields.length("margin", scale, d.margin / scale, minimum=0.0),
        link_margin=fields.length("link_margin", scale, d.link_margin / scale, minimum=0.0),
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
            :data:`swarmplan.planner.world.DEFAULT_ACCELERATION_PER_VELOCITY`).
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
