"""Fixtures of the planner's direct tests: a small paper cell, its world and one plan of it.

The cell is the paper scene cut to four of Table 3's targets (every edge between them a line
motion), with ``link_margin`` 1 mm and small solver budgets, so that a whole plan takes seconds.
Independent references come from Pinocchio directly (``ee_position``) and from
``tests/independent`` (its own URDF parser, FK and coal geometry: ``arm_world``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pytest

from tests.helpers import SCENES

KEEP = [0, 1, 10, 9]
"""The paper's targets kept: (400, 0, 60), (265, 52, 115), (312, 87, 193), (355, 100, 258) mm."""


@dataclass
class Planned:
    """A plan and every progress report made while it was planned."""

    plan: object
    events: list[tuple[str, dict]] = field(default_factory=list)


def small(scene, **plan_settings):
    """The paper scene cut to :data:`KEEP`, 1 mm link margin, small budgets."""
    return replace(
        scene,
        targets=scene.targets[KEEP],
        collision=replace(scene.collision, link_margin=1e-3),
        ik=replace(scene.ik, preset="fast", restarts=4),
        plan=replace(
            scene.plan,
            set_size=3,
            set_anchors=2,
            set_samples=16,
            free_iterations=2000,
            rescue_seeds=1,
            **plan_settings,
        ),
        order=replace(scene.order, iterations=20),
    )


@pytest.fixture(scope="session")
def small_scene(paper_scene):
    return small(paper_scene)


@pytest.fixture(scope="session")
def make_small(paper_scene):
    """``make_small(**plan_settings)``: the small cell with other ``[plan]`` settings."""
    return lambda **plan_settings: small(paper_scene, **plan_settings)


@pytest.fixture(scope="session")
def small_world(small_scene):
    from swarmplan.planner.world import World

    return World.from_scene(small_scene)


@pytest.fixture(scope="session")
def planned(small_scene) -> Planned:
    """``plan(small_scene, seed=0)`` with its progress reports (planned once per session)."""
    from swarmplan.planner import plan

    out = Planned(None)
    out.plan = plan(small_scene, seed=0, progress=lambda s, info: out.events.append((s, info)))
    return out


@pytest.fixture(scope="session")
def ee_position():
    """``ee_position(robot, Q)``: the end effector's positions by Pinocchio's own FK, (N, 3)."""
    import pinocchio as pin

    def position(robot, Q):
        model = robot.model
        data = model.createData()
        frame = model.getFrameId(robot.ee_frame)
        out = []
        for q in np.atleast_2d(np.asarray(Q, dtype=float)):
            pin.framesForwardKinematics(model, data, q)
            out.append(data.oMf[frame].translation.copy())
        return np.array(out)

    return position


@pytest.fixture(scope="session")
def arm_world():
    """The paper arm among its cylinders, in ``tests/independent`` (no swarmplan code)."""
    from tests.independent.robot_model import Kinematics
    from tests.independent.robots import load_robot
    from tests.independent.scene_file import read_scene
    from tests.independent.world import ArmWorld

    spec = read_scene(SCENES / "paper.toml")
    kin = Kinematics(load_robot(spec.robot, spec.path.parent), [f"joint{i}" for i in range(1, 6)])
    return ArmWorld(kin, spec.obstacles)
