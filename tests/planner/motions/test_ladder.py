"""Ladder: line motions between two sets of configurations, checked as they are executed.

Two configurations at each end of a 20 mm segment of the paper arm (Table 2's first row and
its neighbours, the second of each pair moved in the arm's self-motion by a Gauss-Newton
projection written here). What a found motion claims is checked with Pinocchio's own frame
kinematics at dense points of every executed joint-space line, not with the project's bound.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from swarmplan.planner.motions.ladder import Ladder, LadderSettings
from swarmplan.planner.world import World

Q0_DEG = np.array([0.000, 13.492, -11.141, -11.045, -49.557])  # Table 2, target 0
SETTINGS = LadderSettings(spacing=1e-3, tolerance=1e-3)  # the paper scene's [plan]


def pinocchio_fk(robot, Q: np.ndarray) -> np.ndarray:
    """End-effector positions (N, 3) [m] by Pinocchio's frame kinematics."""
    model = robot.model
    data = model.createData()
    fid = model.getFrameId(robot.ee_frame)
    out = []
    for q in np.atleast_2d(Q):
        pin.framesForwardKinematics(model, data, q)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


def project(robot, q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``q`` moved onto ``p`` by Gauss-Newton steps (least-norm, Pinocchio's Jacobian)."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee_frame)
    q = np.array(q, dtype=float)
    for _ in range(50):
        pin.framesForwardKinematics(model, data, q)
        e = p - data.oMf[fid].translation
        if np.linalg.norm(e) < 1e-13:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        q = q + np.linalg.pinv(J) @ e
    return q


def distance_to_segment(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    if not ab @ ab:
        return np.linalg.norm(P - a, axis=1)
    s = np.clip((P - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(P - (a + s[:, None] * ab), axis=1)


def executed(W: np.ndarray, per_line: int = 20) -> np.ndarray:
    """Dense configurations along the joint-space lines of W, both ends included."""
    t = np.linspace(0.0, 1.0, per_line + 1)[:-1, None]
    lines = [a + t * (b - a) for a, b in itertools.pairwise(W)]
    return np.vstack([*lines, W[-1:]])


@dataclass(frozen=True)
class Cell:
    world: World
    starts: np.ndarray  # two configurations at p_a
    ends: np.ndarray  # two configurations at p_b
    p_a: np.ndarray
    p_b: np.ndarray


@pytest.fixture(scope="module")
def cell(paper_scene) -> Cell:
    scene = replace(paper_scene, collision=replace(paper_scene.collision, link_margin=1e-3))
    world = World.from_scene(scene)
    robot = world.robot
    qa = np.deg2rad(Q0_DEG)
    qb = qa + np.deg2rad([2.0, 3.0, -2.0, 0.0, 0.0])
    p_a, p_b = pinocchio_fk(robot, np.array([qa, qb]))
    starts = np.array([qa, project(robot, qa + np.deg2rad([0, 4, -6, 5, 0]), p_a)])
    ends = np.array([qb, project(robot, qb + np.deg2rad([0, -4, 6, -5, 0]), p_b)])
    return Cell(world, starts, ends, p_a, p_b)


class Checker:
    """The world's checker with its two checks a ladder uses replaceable (``calls`` records the
    polylines the ladder asks about)."""

    def __init__(self, world: World, nodes_clear=None, path_clear=None, calls=None):
        self._base = world.checker
        self._nodes = nodes_clear
        self._path = path_clear
        self._calls = calls

    def __getattr__(self, name):
        return getattr(self._base, name)

    def check_batch(self, Q, distances=True):
        if self._nodes is not None:
            return SimpleNamespace(clear=self._nodes(Q))
        return self._base.check_batch(Q, distances)

    def motion_is_clear(self, W):
        if self._calls is not None:
            self._calls.append(np.array(W))
        if self._path is not None:
            return self._path(W)
        return self._base.motion_is_clear(W)


def checks(world: World, calls: list | None = None):
    """The whole-arm checks the planner gives a ladder (``calls`` records the polylines)."""

    def nodes_clear(Q):
        return world.checker.check_batch(Q, False).clear

    def path_clear(W):
        clear, segment = world.checker.motion_is_clear(W)
        return clear, segment

    return nodes_clear, path_clear, calls


def ladder(
    cell: Cell, nodes_clear, path_clear, calls=None, starts=None, ends=None, p_b=None
) -> Ladder:
    """The cell's ladder (or with other starts, ends or end point) on the given checks."""
    return Ladder(
        Checker(cell.world, nodes_clear, path_clear, calls),
        cell.starts if starts is None else starts,
        cell.ends if ends is None else ends,
        cell.p_a,
        cell.p_b if p_b is None else p_b,
        SETTINGS,
    )


@pytest.fixture(scope="module")
def built(cell):
    calls: list[np.ndarray] = []
    return ladder(cell, *checks(cell.world, calls)), calls


def test_the_ends_are_clear_configurations_on_their_points(cell):
    world, starts, ends, p_a, p_b = cell.world, cell.starts, cell.ends, cell.p_a, cell.p_b
    assert world.checker.check_batch(np.vstack([starts, ends])).clear.all()
    np.testing.assert_allclose(pinocchio_fk(world.robot, starts), [p_a, p_a], atol=1e-12)
    np.testing.assert_allclose(pinocchio_fk(world.robot, ends), [p_b, p_b], atol=1e-12)
    assert np.linalg.norm(p_b - p_a) > 10 * SETTINGS.spacing  # a ladder of many rungs
    assert np.abs(starts[1] - starts[0]).max() > np.deg2rad(5)  # really another configuration


@pytest.mark.parametrize("a, b", [(0, 0), (0, 1), (1, 0), (1, 1)])
def test_a_line_motion_keeps_the_end_effector_on_its_segment(cell, built, a, b):
    world, robot, p_a, p_b = cell.world, cell.world.robot, cell.p_a, cell.p_b
    ladder_, calls = built
    motion = ladder_.motion(a, b)
    assert motion is not None and (motion.start, motion.end) == (a, b)
    W = motion.waypoints
    np.testing.assert_array_equal(W[0], cell.starts[a])
    np.testing.assert_array_equal(W[-1], cell.ends[b])
    # the end effector within the tolerance everywhere along the executed lines (Pinocchio)
    deviation = distance_to_segment(pinocchio_fk(robot, executed(W)), p_a, p_b)
    assert deviation.max() <= motion.max_deviation <= SETTINGS.tolerance
    # along the segment up to waypoint line[1], then held at p_b while the arm settles
    first, last = motion.line
    assert first == 0 and 0 < last <= len(W) - 1
    P = pinocchio_fk(robot, W)
    assert np.linalg.norm(P[last] - p_b) <= 0.1 * SETTINGS.tolerance
    if last < len(W) - 1:
        held = pinocchio_fk(robot, executed(W[last:]))
        assert np.linalg.norm(held - p_b, axis=1).max() <= SETTINGS.tolerance
    # small joint steps, inside the limits; the joint movement and the bound of the pair
    assert np.abs(np.diff(W, axis=0)).max() <= 1.5 * SETTINGS.max_joint_step + 1e-6
    assert (robot.lower <= W).all() and (robot.upper >= W).all()
    assert motion.joint_path_length == pytest.approx(np.abs(np.diff(W, axis=0)).sum(), rel=1e-12)
    assert ladder_.cost_bounds()[a, b] <= motion.joint_path_length + 1e-12
    # it passed the whole-arm check as returned, and it is cached
    assert any(np.array_equal(W, c) for c in calls)
    assert motion.min_clearance == world.link_margin
    assert ladder_.motion(a, b) is motion


def test_best_is_a_checked_motion_of_the_cheapest_pairs(built):
    ladder_, _ = built
    best = ladder_.best()
    assert best is not None and best is ladder_.motion(best.start, best.end)
    bounds = ladder_.cost_bounds()
    assert np.isfinite(bounds).all()
    assert best.joint_path_length >= bounds[best.start, best.end] - 1e-12


def test_reversed_runs_the_same_lines_backwards(built):
    ladder_, _ = built
    motion = ladder_.motion(0, 1)
    back = motion.reversed()
    last = len(motion.waypoints) - 1
    np.testing.assert_array_equal(back.waypoints, motion.waypoints[::-1])
    assert (back.start, back.end) == (1, 0)
    assert back.line == (last - motion.line[1], last - motion.line[0])
    assert back.joint_path_length == motion.joint_path_length


def test_a_zero_length_ladder_holds_the_end_effector_at_the_point(cell):
    starts = cell.starts
    reconfigure = ladder(cell, *checks(cell.world), starts[:1], starts[1:], cell.p_a)
    motion = reconfigure.motion(0, 0)
    assert motion is not None
    np.testing.assert_array_equal(motion.waypoints[0], starts[0])
    np.testing.assert_array_equal(motion.waypoints[-1], starts[1])
    P = pinocchio_fk(cell.world.robot, executed(motion.waypoints))
    assert np.linalg.norm(P - cell.p_a, axis=1).max() <= motion.max_deviation <= SETTINGS.tolerance


def test_nothing_is_joined_without_both_checks(cell):
    nodes_clear, path_clear, _ = checks(cell.world)
    no_nodes = ladder(cell, lambda Q: np.zeros(len(Q), bool), path_clear)
    assert no_nodes.motion(0, 0) is None and no_nodes.best() is None
    no_path = ladder(cell, nodes_clear, lambda W: (False, 0))
    assert no_path.motion(0, 0) is None and no_path.best() is None


def test_an_end_configuration_off_the_segment_is_never_reached(cell):
    elsewhere = cell.ends[:1] + np.deg2rad([0.0, 0.0, 0.0, 0.0, 10.0])  # the wrist turned by 10°
    tool = pinocchio_fk(cell.world.robot, elsewhere)[0]
    assert np.linalg.norm(tool - cell.p_b) > 5 * SETTINGS.tolerance
    off = ladder(cell, *checks(cell.world), starts=cell.starts[:1], ends=elsewhere)
    assert off.cost_bounds()[0, 0] == np.inf
    assert off.motion(0, 0) is None
