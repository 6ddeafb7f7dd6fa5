"""The planner: a package of stages, each a plain function on typed values.

``plan(scene, seed, progress) -> Plan`` (:mod:`~swarmplan.planner.pipeline`) runs them in order::

    world           Scene → World: obstacles, arm checker, distance matrix, joint limits
    ordering        tour problem → tour; arm-aware edge screening
    configurations  tour → one least-movement IK configuration per target, clearance rescue
    motions         configurations → straight end-effector lines, checked with the whole arm
    trajectory      motions → timed under the joint limits (TOPP-RA), re-checked as executed
    report          problems, terminal summary, plan.json, CSV tables, plots

:func:`~swarmplan.planner.report.plan_json.write_plan` writes a plan; the viewer shows one
(:meth:`swarmplan.viz.PlanReplay.from_plan`).

The names below are imported on first use (PEP 562): a command that needs one stage (``order``
needs the ordering, ``collide`` the world) does not load the rest, TOPP-RA included.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmplan.lazy import lazy_names

if TYPE_CHECKING:
    from swarmplan.planner.pipeline import plan
    from swarmplan.planner.report.plan_json import plan_dict, write_plan
    from swarmplan.planner.result import Motion, Plan
    from swarmplan.planner.stages import Progress

__all__ = ["Motion", "Plan", "Progress", "plan", "plan_dict", "write_plan"]

_LAZY = {
    "plan": "swarmplan.planner.pipeline",
    "plan_dict": "swarmplan.planner.report.plan_json",
    "write_plan": "swarmplan.planner.report.plan_json",
    "Motion": "swarmplan.planner.result",
    "Plan": "swarmplan.planner.result",
    "Progress": "swarmplan.planner.stages",
}

__getattr__, __dir__ = lazy_names(globals(), _LAZY)
