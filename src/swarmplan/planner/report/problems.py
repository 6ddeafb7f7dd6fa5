"""Why a plan is not complete and clear: its problems, one line each.

:func:`find_problems` lists them for a plan (the start configuration, unreachable targets, targets
that are not clear, motions that fail their kind's check); :func:`start_problem` is also asked
before planning, :func:`motion_problem` per motion. Each line names the link and obstacle, the
length in the scene's unit and, where one helps, the fix.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from swarmplan.collision import ConfigsCheck
from swarmplan.ik import SequenceResult
from swarmplan.planner.result import Motion
from swarmplan.scene import Scene

if TYPE_CHECKING:
    from swarmplan.planner.world import World


def _unit(scene: Scene, value_m: float) -> str:
    """A length in a message: 4 significant digits and the unit (0.0099 m stays 0.0099 m)."""
    return f"{value_m / scene.scale:.4g} {scene.units}"


def _where(m: Motion) -> str:
    start = "start" if m.start is None else f"target {m.start}"
    end = "start" if m.end is None else f"target {m.end}"
    return f"motion {start} → {end} ({m.kind})"


def motion_problem(scene: Scene, m: Motion, link_margin: float, tolerance: float) -> str | None:
    """What is wrong with one motion, in one line, or ``None`` when it passes its check."""
    if m.clear:
        return None
    c = m.collision
    if c is not None and c.self_collision:
        return f"{_where(m)}: the arm collides with itself ({c.link} vs {c.obstacle})"
    if c is not None and not c.proven:
        return (
            f"{_where(m)}: its clearance cannot be proven to keep link_margin "
            f"{_unit(scene, link_margin)} between samples ({c.link} vs {c.obstacle})"
        )
    if c is not None:
        return f"{_where(m)} collides: {c.link} vs {c.obstacle}"
    what = "its segment" if m.kind == "line" else "its target"
    return (
        f"{_where(m)} leaves {what} by {_unit(scene, m.line_error)}, more than line_tolerance "
        f"{_unit(scene, tolerance)}"
    )


def find_problems(
    scene: Scene,
    world: World,
    sequence: SequenceResult,
    target_check: ConfigsCheck,
    motions: Iterable[Motion],
) -> tuple[str, ...]:
    """Why a plan is not complete and clear, one line per problem.

    A line per unreachable target, per target that is not clear (naming the closest link and
    obstacle, or the self-collision) and per motion that fails its kind's check; lengths in
    the scene's unit, ``[plan] line_tolerance`` from the scene.
    """
    checker = world.checker
    out = []
    problem = start_problem(scene, checker)
    if problem is not None:  # say so first: every motion from it fails, not target 0's fault
        out.append(problem)
    for step in sequence.steps:
        if step.unreachable:
            out.append(
                f"target {step.index} is unreachable (residual {_unit(scene, step.result.error)})"
            )
    for k, clear in enumerate(target_check.clear):
        if not clear and not sequence.steps[k].unreachable:
            check = checker.check(sequence.steps[k].result.q)
            what = _not_clear(scene, check, checker.link_margin, clearest=True)
            out.append(f"target {sequence.steps[k].index}: {what}")
    for m in motions:
        line = motion_problem(scene, m, checker.link_margin, scene.plan.line_tolerance)
        if line is not None:
            out.append(line)
    return tuple(out)


def start_problem(scene: Scene, checker: Any) -> str | None:
    """Why the start configuration is not clear, in one line, or ``None`` when it is.

    Checked before planning: a colliding start makes every motion from it fail, which the
    planner would otherwise report against the first target or the tour.
    """
    check = checker.check(scene.start)
    if check.clear:
        return None
    if check.self_collision or check.min_distance >= checker.link_margin:
        what = f"the arm collides with itself ({check.link} vs {check.obstacle})"
    elif check.min_distance < 0:
        what = (
            f"link {check.link} penetrates {check.obstacle} by {_unit(scene, -check.min_distance)}"
        )
    else:
        what = (
            f"link {check.link} keeps {_unit(scene, check.min_distance)} from {check.obstacle}, "
            f"less than link_margin {_unit(scene, checker.link_margin)}"
        )
    return f"the start configuration is not clear: {what}; change [robot] start (or the obstacle)"


def _not_clear(scene: Scene, check: Any, link_margin: float, clearest: bool = False) -> str:
    """Why a configuration is not clear, with the fix that can help, in one clause.

    A self-collision; a link inside an obstacle ("penetrates": lowering the margin cannot help,
    the target or the obstacle has to move); or a clearance below ``link_margin`` (lowering it
    helps).
    """
    pair = f"{check.link} vs {check.obstacle}"
    if check.self_collision or check.min_distance >= link_margin:
        return f"the arm collides with itself ({pair})"
    subject = "the clearest configuration found" if clearest else "the arm"
    if check.min_distance < 0:
        return (
            f"{subject}: link {check.link} penetrates {check.obstacle} by "
            f"{_unit(scene, -check.min_distance)}; move the target or the obstacle"
        )
    return (
        f"{subject} keeps {_unit(scene, check.min_distance)} ({pair}), less than link_margin "
        f"{_unit(scene, link_margin)}; lower [collision] link_margin (or --link-margin) or move "
        "the target"
    )
