"""The chain of least-movement IK in tour order, its clearance rescue, and the tour's direction.

References: Pinocchio's own FK (every configuration reaches its target), ``tests/independent``
(every clearance), and the movements recomputed from the configurations (Σ_j |Δθ_j| in degrees,
all five joints of the paper arm being revolute).
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from swarmplan.ik import QPSOSettings
from swarmplan.ik.refine import project_batch
from swarmplan.planner.configurations import chain as chain_module
from swarmplan.planner.configurations.chain import rescue, solve_in_order, solve_targets
from swarmplan.planner.configurations.sets import configuration_set
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.stages import Stages
from swarmplan.tour import TourResult

FORWARD = [0, 1, 2, 3]
REVERSED = [0, 3, 2, 1]


class SeenEnoughError(Exception):
    """Raised from a progress callback: what was wanted has been seen."""


def tour(order) -> TourResult:
    return TourResult("given", np.array(order), 0.0, np.zeros(1), 0, 0.0)


def movement_deg(a, b) -> float:
    return float(np.rad2deg(np.abs(np.asarray(b) - np.asarray(a)).sum()))


@pytest.fixture(scope="module")
def chains(small_world, small_scene):
    """The chain in both directions of the closed tour, with the swarms it reported."""
    out = {}
    for name, order in (("forward", FORWARD), ("reversed", REVERSED)):
        events = []
        stages = Stages(lambda stage, info, events=events: events.append((stage, info)))
        out[name] = (solve_in_order(small_world, small_scene.ik, Seeds(), order, stages), events)
    return out


@pytest.mark.parametrize(("name", "order"), [("forward", FORWARD), ("reversed", REVERSED)])
def test_the_chain_reaches_every_target_from_the_previous_one(
    name, order, chains, small_world, small_scene, ee_position
):
    sequence, _ = chains[name]
    robot = small_world.robot
    assert [s.index for s in sequence.steps] == order and not sequence.unreachable
    Q = np.array([s.result.q for s in sequence.steps])
    errors = np.linalg.norm(ee_position(robot, Q) - small_world.targets[order], axis=1)
    assert np.all(errors <= small_scene.ik.tolerance)
    assert np.all((robot.lower <= Q) & (robot.upper >= Q))
    previous = np.vstack([small_world.start, Q[:-1]])
    for step, start, q in zip(sequence.steps, previous, Q, strict=True):
        np.testing.assert_array_equal(step.start, start)
        assert step.movement_deg == pytest.approx(movement_deg(start, q), abs=1e-9)
    assert sequence.total_movement_deg == pytest.approx(
        sum(movement_deg(a, b) for a, b in zip(previous, Q, strict=True)), abs=1e-9
    )


def test_the_chain_reports_its_swarms_and_follows_the_seed_tree(chains, small_world, small_scene):
    _, events = chains["forward"]
    robot = small_world.robot
    assert {stage for stage, _ in events} == {"ik"}
    targets = [info["target"] for _, info in events]
    assert sorted(set(targets)) == FORWARD and targets == sorted(targets)  # in tour order
    X = events[0][1]["configurations"]
    assert X.ndim == 2 and X.shape[1] == robot.nq
    assert np.all((robot.lower - 1e-12 <= X) & (robot.upper + 1e-12 >= X))

    # the same seeds draw the same swarms; another --seed, other swarms
    def first_swarm(seeds):
        found = []

        def grab(stage, info):
            found.append(np.array(info["configurations"]))
            raise SeenEnoughError

        with pytest.raises(SeenEnoughError):
            solve_in_order(small_world, small_scene.ik, seeds, FORWARD, Stages(grab))
        return found[0]

    np.testing.assert_array_equal(first_swarm(Seeds()), X)
    assert not np.array_equal(first_swarm(Seeds(run=1)), X)
    assert not np.array_equal(first_swarm(Seeds(ik=1)), X)


def colliding_configurations(world, index, tolerance, n=100, seed=0):
    """Configurations reaching target ``index`` that are not clear, by clearance (worst first)."""
    robot = world.robot
    rng = np.random.default_rng(seed)
    starts = rng.uniform(robot.lower, robot.upper, (n, robot.nq))
    Q, error = project_batch(robot, world.targets[index], starts, robot.lower, robot.upper)
    Q = Q[error <= tolerance]
    check = world.checker.check_batch(Q)
    bad = np.flatnonzero(~check.clear)
    return Q[bad[np.argsort(check.min_distance[bad])]]


@pytest.fixture(scope="module")
def collided(chains, small_world, small_scene):
    """The forward chain with target 2 moved to a configuration that collides with cylinder B."""
    sequence, _ = chains["forward"]
    bad = colliding_configurations(small_world, 2, small_scene.ik.tolerance)
    steps = list(sequence.steps)
    steps[2] = replace(steps[2], result=replace(steps[2].result, q=bad[0]))
    return replace(sequence, steps=tuple(steps)), bad


def no_global_solves(*args, **kwargs):
    raise AssertionError("the rescue solved again although its cache holds the target")


def test_a_clear_chain_is_returned_as_it_is(chains, small_world, arm_world):
    sequence, _ = chains["forward"]
    Q = np.array([s.result.q for s in sequence.steps])
    assert arm_world.configs_clear(Q, small_world.link_margin).all()
    assert rescue(small_world, 1, Seeds(), sequence, {}) is sequence


def test_the_rescue_takes_the_clear_candidate_that_moves_least(
    collided, chains, small_world, small_scene, arm_world, ee_position, monkeypatch
):
    sequence, bad = collided
    robot, margin = small_world.robot, small_world.link_margin
    assert not arm_world.configs_clear(bad[:1], margin)[0]
    # clear alternatives at target 2: the original chain's and those of its configuration set
    original = chains["forward"][0].steps[2].result.q
    others = configuration_set(small_world, small_scene.plan, small_scene.ik, Seeds(), 2)
    cache = {2: [*others.configurations, original]}
    monkeypatch.setattr(chain_module, "solve_qpso", no_global_solves)
    out = rescue(small_world, 1, Seeds(), sequence, cache)
    previous = sequence.steps[1].result.q
    q = out.steps[2].result.q
    # clear (independently), at the target, and no candidate that is clear moves less
    assert arm_world.configs_clear(q[None], margin)[0]
    assert np.linalg.norm(ee_position(robot, q)[0] - small_world.targets[2]) <= 1e-6
    clear = [c for c in cache[2] if arm_world.configs_clear(c[None], margin)[0]]
    assert movement_deg(previous, q) <= min(movement_deg(previous, c) for c in clear) + 1e-9
    # the step and the next are measured from their new neighbours
    assert out.steps[2].movement_deg == pytest.approx(movement_deg(previous, q))
    np.testing.assert_array_equal(out.steps[3].start, q)
    assert out.steps[3].movement_deg == pytest.approx(movement_deg(q, out.steps[3].result.q))
    Q = [small_world.start, *(s.result.q for s in out.steps)]
    total = sum(movement_deg(a, b) for a, b in itertools.pairwise(Q))
    assert out.total_movement_deg == pytest.approx(total)
    assert out.steps[2].result.error == pytest.approx(
        np.linalg.norm(ee_position(robot, q)[0] - small_world.targets[2]), abs=1e-12
    )
    # the other steps are untouched
    for k in (0, 1):
        assert out.steps[k] is sequence.steps[k]


def test_without_a_clear_candidate_the_clearest_is_kept(
    collided, small_world, small_scene, arm_world, monkeypatch
):
    sequence, bad = collided
    # a configuration that is closer than link_margin to cylinder B but less deep than bad[0]
    less = bad[-1]
    assert arm_world.clearance(less) > arm_world.clearance(bad[0])
    assert not small_world.checker.check(less).clear
    monkeypatch.setattr(chain_module, "solve_qpso", no_global_solves)
    monkeypatch.setattr(chain_module, "improve_clearance", lambda robot, q, *args: q)
    out = rescue(small_world, 1, Seeds(), sequence, {2: [less]})
    np.testing.assert_array_equal(out.steps[2].result.q, less)
    # nothing clearer on offer: the chain is kept
    assert rescue(small_world, 1, Seeds(), sequence, {2: [bad[0]]}) is sequence


def test_the_rescue_solves_again_with_the_clearance_penalty_and_caches(
    collided, small_world, small_scene, arm_world, ee_position, monkeypatch
):
    sequence, _ = collided
    # the self-motion ascent cannot free this configuration, so the rescue solves again; with
    # the fast swarm instead of the paper's (100 particles, 1000 iterations), to be quick
    monkeypatch.setattr(chain_module, "QPSOSettings", SimpleNamespace(paper=QPSOSettings.fast))
    cache: dict = {}
    out = rescue(small_world, 1, Seeds(), sequence, cache)
    q = out.steps[2].result.q
    assert arm_world.configs_clear(q[None], small_world.link_margin)[0]
    assert np.linalg.norm(ee_position(small_world.robot, q)[0] - small_world.targets[2]) <= 1e-6
    assert list(cache) == [2] and len(cache[2]) >= 1
    for c in cache[2]:  # every global candidate reaches the target
        error = np.linalg.norm(ee_position(small_world.robot, c)[0] - small_world.targets[2])
        assert error <= small_scene.ik.tolerance


def test_solve_targets_runs_the_direction_that_moves_less(chains, small_world, small_scene):
    totals = {name: chains[name][0].total_movement_deg for name in chains}
    best = min(totals, key=totals.get)
    assert abs(totals["forward"] - totals["reversed"]) > 1e-6  # the choice is not a tie
    order, sequence = solve_targets(
        small_world, small_scene.plan, small_scene.ik, Seeds(), tour(FORWARD), {}
    )
    assert order == (FORWARD if best == "forward" else REVERSED)
    assert sequence.total_movement_deg == pytest.approx(totals[best])
    for a, b in zip(sequence.steps, chains[best][0].steps, strict=True):
        np.testing.assert_array_equal(a.result.q, b.result.q)


@pytest.mark.parametrize("direction", ["forward", "reversed"])
def test_solve_targets_keeps_the_direction_asked_for(direction, chains, small_world, small_scene):
    settings = replace(small_scene.plan, direction=direction)
    order, sequence = solve_targets(
        small_world, settings, small_scene.ik, Seeds(), tour(FORWARD), {}
    )
    assert order == (FORWARD if direction == "forward" else REVERSED)
    assert sequence.total_movement_deg == pytest.approx(chains[direction][0].total_movement_deg)


def test_an_open_tour_runs_forward_only(chains, small_world, small_scene):
    open_world = replace(small_world, closed=False)
    settings = replace(small_scene.plan, direction="reversed")  # no reversed open tour
    order, sequence = solve_targets(
        open_world, settings, small_scene.ik, Seeds(), tour(FORWARD), {}
    )
    assert order == FORWARD
    assert sequence.total_movement_deg == pytest.approx(chains["forward"][0].total_movement_deg)
