"""EdgeBook.judge: what an edge between two configuration sets is and what it costs the tour.

A toy cell: the paper's arm and cylinders (link margin 1 mm) with three targets placed at the
end effector of three given configurations (Table 2's first and third rows, and the first with
the base turned by 3°), one configuration per set. The references are computed here: Pinocchio's
FK for the targets and the end-effector path, the segment against cylinder B in closed form, and
the link–obstacle distances of ``tests/independent`` (own URDF parser, FK and coal geometry)
along the free motion.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.planner.configurations.sets import ConfigurationSet
from swarmplan.planner.motions.edges import EdgeBook
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.world import World
from swarmplan.scene import Scene
from tests.independent.robot_model import Kinematics
from tests.independent.robots import load_robot
from tests.independent.scene_file import read_scene
from tests.independent.world import ArmWorld

PAPER = Path(__file__).resolve().parents[3] / "scenes" / "paper.toml"
LINK_MARGIN = 1e-3
SHORTCUTS = 8

CONFIGS_DEG = np.array(
    [
        [0.000, 13.492, -11.141, -11.045, -49.557],  # Table 2, target 0: (400, 0, 60) mm
        [3.000, 13.492, -11.141, -11.045, -49.557],  # the same, base turned by 3°: 21 mm away
        [45.000, 37.144, -11.141, -127.109, -49.557],  # Table 2, target 2: (150, 150, 150) mm
    ]
)


def pinocchio_fk(robot, Q: np.ndarray) -> np.ndarray:
    """End-effector positions (N, 3) [m] by Pinocchio's own frame kinematics."""
    model = robot.model
    data = model.createData()
    fid = model.getFrameId(robot.ee_frame)
    out = []
    for q in np.atleast_2d(Q):
        pin.framesForwardKinematics(model, data, q)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


@dataclass(frozen=True)
class Cell:
    scene: Scene
    world: World
    Q: np.ndarray  # one configuration per target, at the target exactly


@pytest.fixture(scope="module")
def cell(paper_scene) -> Cell:
    Q = np.deg2rad(CONFIGS_DEG)
    scene = replace(
        paper_scene,
        targets=pinocchio_fk(paper_scene.robot, Q),
        collision=replace(paper_scene.collision, link_margin=LINK_MARGIN),
    )
    return Cell(scene, World.from_scene(scene), Q)


def singleton_sets(world: World, Q: np.ndarray, clear=(True, True, True)):
    check = world.checker.check_batch(Q)
    return {
        i: ConfigurationSet(i, Q[i][None], check.min_distance[i : i + 1], c, True, 0.0, 1)
        for i, c in enumerate(clear)
    }


def edge_book(cell: Cell, motions: str) -> EdgeBook:
    settings = replace(cell.scene.plan, motions=motions)
    book = EdgeBook(cell.world, settings, Seeds(run=3), singleton_sets(cell.world, cell.Q))
    # fewer random shortcuts than the planner's 30 (each is a whole-arm motion check): the same
    # checks in about half the time
    book.free_settings = replace(book.free_settings, shortcut_attempts=SHORTCUTS)
    return book


@pytest.fixture(scope="module")
def any_book(cell) -> EdgeBook:
    return edge_book(cell, "any")


def test_the_configurations_are_clear_and_on_their_targets(cell):
    assert cell.world.checker.check_batch(cell.Q).clear.all()
    np.testing.assert_allclose(cell.scene.robot.fk_batch(cell.Q), cell.world.targets, atol=1e-12)


def test_a_line_edge_costs_the_segment_length(cell, any_book):
    Q = cell.Q
    edge = any_book.judge(0, 1)
    assert edge.kind == "line"
    P = pinocchio_fk(cell.scene.robot, Q[:2])
    assert edge.cost == pytest.approx(float(np.linalg.norm(P[1] - P[0])), rel=1e-12)
    assert edge.cost == pytest.approx(2 * 0.4 * np.sin(np.deg2rad(3.0) / 2), rel=1e-3)  # chord
    assert any_book.judge(1, 0) is edge  # one edge for both directions, judged once
    motion = any_book.line_motion(0, 1, 0, 0)
    np.testing.assert_array_equal(motion.waypoints[0], Q[0])
    np.testing.assert_array_equal(motion.waypoints[-1], Q[1])
    back = any_book.line_motion(1, 0, 0, 0)
    np.testing.assert_array_equal(back.waypoints, motion.waypoints[::-1])


def segment_meets_cylinder(a: np.ndarray, b: np.ndarray, cylinder, n: int = 10_001) -> bool:
    """Whether some point of segment a-b lies inside a vertical cylinder (dense, closed form)."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    P = a + s * (b - a)
    radial = np.linalg.norm(P[:, :2] - np.asarray(cylinder.center), axis=1)
    inside = (radial < cylinder.radius) & (P[:, 2] > cylinder.z_min) & (P[:, 2] < cylinder.z_max)
    return bool(inside.any())


def test_a_blocked_segment_is_blocked_under_the_line_rule(cell):
    cylinder_b = next(o for o in cell.scene.obstacles if o.name == "cylinder B")
    targets = cell.world.targets
    assert segment_meets_cylinder(targets[0], targets[2], cylinder_b)
    assert cell.world.matrix.lengths[0, 2] == np.inf
    book = edge_book(cell, "line")
    edge = book.judge(2, 0)
    assert (edge.kind, edge.cost) == ("blocked", np.inf)
    assert book.line_motion(0, 2, 0, 0) is None
    assert book.free_queries == 0  # the strict rule never asks OMPL
    assert book.judge(0, 1).kind == "line"  # the clear segment is still a line edge


def test_an_edge_of_a_set_that_is_not_clear_is_blocked(cell):
    sets = singleton_sets(cell.world, cell.Q, clear=(True, False, True))
    book = EdgeBook(cell.world, cell.scene.plan, Seeds(), sets)
    edge = book.judge(0, 1)
    assert (edge.kind, edge.cost) == ("blocked", np.inf)


@pytest.fixture(scope="module")
def independent_world() -> ArmWorld:
    spec = read_scene(PAPER)
    kin = Kinematics(load_robot(spec.robot, spec.path.parent), [f"joint{i}" for i in range(1, 6)])
    return ArmWorld(kin, spec.obstacles)


def dense(W: np.ndarray, levers: np.ndarray, travel: float) -> np.ndarray:
    """The polyline's joint-space lines sampled so no arm point moves more than ``travel``."""
    parts = [W[:1]]
    for a, b in itertools.pairwise(W):
        n = max(1, int(np.ceil(np.abs(b - a) @ levers / travel)))
        parts.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * (b - a))
    return np.concatenate(parts)


def test_a_blocked_segment_gets_a_free_motion_clear_by_an_independent_check(
    cell, any_book, independent_world
):
    robot, Q = cell.scene.robot, cell.Q
    edge = any_book.judge(0, 2)
    assert edge.kind == "free"
    motion = any_book.free_motion(0, 2, 0, 0)
    W = motion.waypoints
    np.testing.assert_array_equal(W[0], Q[0])
    np.testing.assert_array_equal(W[-1], Q[2])
    assert (robot.lower <= W).all() and (robot.upper >= W).all()
    # every link keeps the link margin from the cylinders, and the arm does not touch itself,
    # at samples no more than 0.5 mm of arm travel apart (independent FK and geometry)
    samples = dense(W, independent_world.kin.levers(), 5e-4)
    check = independent_world.check(samples, LINK_MARGIN)
    assert check.below == [] and check.self_hits == []
    assert check.min_distance >= LINK_MARGIN
    # the edge costs the tour the free motion's end-effector path (dense Pinocchio chords)
    assert edge.cost == motion.ee_path_length
    P = pinocchio_fk(robot, dense(W, np.ones(5), 2e-3))
    path = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())
    assert edge.cost == pytest.approx(path, rel=2e-3)
    assert edge.cost > np.linalg.norm(cell.world.targets[2] - cell.world.targets[0])
    # run backwards from target 2 it is the same motion
    back = any_book.free_motion(2, 0, 0, 0)
    np.testing.assert_array_equal(back.waypoints, W[::-1])
