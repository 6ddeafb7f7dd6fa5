"""``plan()`` end to end on the small paper cell: its stages, timings, seeds and plan.

References: the tour's optimum by brute force over the orders of the four targets (every edge a
line: Euclidean lengths), the movements recomputed from the motions' end configurations, and the
seed tree's streams drawn directly from ``numpy.random.SeedSequence``.
"""

from __future__ import annotations

import itertools
import zlib
from dataclasses import replace

import numpy as np
import pytest

from swarmplan.planner import pipeline, plan
from swarmplan.planner.seeds import Seeds

STAGES = [  # the pipeline's stages in the order they run (the exact optimum twice)
    "distance_matrix",
    "collision_model",
    "configurations",
    "exact_order",
    "order",
    "exact_order",
    "selection",
    "motions",
    "trajectory",
]


class SeenEnoughError(Exception):
    """Raised to stop a plan once what a test wanted has been seen."""


def lifecycle(events):
    return [
        (stage, info["event"]) for stage, info in events if info.get("event") in ("start", "done")
    ]


def test_every_stage_starts_and_finishes_in_pipeline_order(planned):
    pairs = lifecycle(planned.events)
    assert pairs == [(s, e) for s in STAGES for e in ("start", "done")]
    # progress inside stages: a step per target's set, per motion, per timed motion
    n_targets, n_motions = len(planned.plan.order), len(planned.plan.motions)
    totals = {"configurations": n_targets, "motions": n_motions, "trajectory": n_motions}
    for stage, total in totals.items():
        steps = [i for s, i in planned.events if s == stage and i.get("event") == "step"]
        assert [(i["done"], i["total"]) for i in steps] == [(k, total) for k in range(1, total + 1)]
    # the tour is reported once, as planned; the chain's swarms inside the selection stage
    (tour,) = [i for s, i in planned.events if i.get("event") == "tour"]
    assert tour["order"] == [int(t) for t in planned.plan.tour.order]
    stage_at = []
    current = None
    for stage, info in planned.events:
        if info.get("event") == "start":
            current = stage
        stage_at.append(current)
    ik = [k for k, (s, _) in enumerate(planned.events) if s == "ik"]
    assert ik and {stage_at[k] for k in ik} == {"selection"}
    assert {planned.events[k][1]["target"] for k in ik} == set(range(n_targets))


def test_timings_are_the_reported_stage_times(planned):
    timings = planned.plan.timings
    assert set(timings) == set(STAGES)
    done = {s: i["seconds"] for s, i in planned.events if i.get("event") == "done"}
    assert timings == done  # a stage entered twice reports its running total
    assert all(t >= 0 for t in timings.values())


def closed_length(points, order) -> float:
    closed = [*order, order[0]]
    return float(sum(np.linalg.norm(points[j] - points[i]) for i, j in itertools.pairwise(closed)))


def test_the_plan_of_the_small_cell(planned, small_scene):
    p = planned.plan
    points = small_scene.targets
    assert p.ok and p.problems == () and p.method == "sets" and p.seed == 0
    assert set(p.edge_kinds.values()) == {"line"}  # so every edge costs its segment
    best = min(closed_length(points, (0, *rest)) for rest in itertools.permutations([1, 2, 3]))
    assert p.optimal_length == pytest.approx(best, rel=1e-12)
    assert p.segment_optimal_length == pytest.approx(best, rel=1e-12)
    assert p.ordering_length == pytest.approx(closed_length(points, p.tour.order), rel=1e-12)
    assert p.reference_length is None  # the exact solver ran
    forward = [int(t) for t in p.tour.order]
    assert list(p.order) in (forward, [forward[0], *forward[:0:-1]])
    assert set(p.set_sizes) == set(range(len(points)))
    assert all(n >= 1 for n in p.set_sizes.values())
    assert p.trajectory is not None and len(p.trajectory.motions) == len(p.motions)


def counted_motions(p):
    """The motions whose joint movement the selection counts (``visits``): up to the return."""
    first, last = p.order[0], p.order[-1]
    back = next(k for k, m in enumerate(p.motions) if (m.start, m.end) == (last, first))
    return p.motions[:back]


def test_the_movement_is_that_of_the_motions(planned):
    p = planned.plan
    moved = sum(float(np.abs(m.waypoints[-1] - m.waypoints[0]).sum()) for m in counted_motions(p))
    assert p.movement == pytest.approx(moved, rel=1e-9)
    # the sequence reports it per target in degrees (every joint of the paper arm revolute)
    assert p.sequence.total_movement_deg == pytest.approx(np.rad2deg(moved), rel=1e-9)
    steps = p.sequence.steps
    for k, step in enumerate(steps):
        np.testing.assert_array_equal(
            step.start, steps[k - 1].result.q if k else p.motions[0].waypoints[0]
        )


@pytest.mark.slow  # unavoidable: a second whole plan (the first is the session's)
def test_the_same_seed_plans_the_same(planned, small_scene):
    again = plan(small_scene, seed=0)
    a, b = planned.plan, again
    assert a.order == b.order and list(a.tour.order) == list(b.tour.order)
    assert a.edge_kinds == b.edge_kinds and a.set_sizes == b.set_sizes
    assert a.movement == b.movement and a.greedy_movement == b.greedy_movement
    assert len(a.motions) == len(b.motions)
    for m, n in zip(a.motions, b.motions, strict=True):
        assert (m.start, m.end, m.kind) == (n.start, n.end, n.kind)
        np.testing.assert_array_equal(m.waypoints, n.waypoints)
    for s, t in zip(a.sequence.steps, b.sequence.steps, strict=True):
        np.testing.assert_array_equal(s.result.q, t.result.q)
    assert a.trajectory.cycle_time_s == b.trajectory.cycle_time_s


def seeds_of(scene, seed, monkeypatch) -> Seeds:
    """The seed tree ``plan(scene, seed)`` hands its stages (the plan stopped there)."""
    seen = []

    def stop(world, scene, seeds, *args, **kwargs):
        seen.append(seeds)
        raise SeenEnoughError

    monkeypatch.setattr(pipeline, "configuration_sets", stop)
    with pytest.raises(SeenEnoughError):
        plan(scene, seed=seed)
    return seen[0]


def with_seeds(scene, order=0, ik=0):
    return replace(scene, order=replace(scene.order, seed=order), ik=replace(scene.ik, seed=ik))


def test_the_seed_tree_has_the_scene_seeds_and_the_run_seed_as_separate_words(
    small_scene, monkeypatch
):
    drawn = {}
    for o, i, r in itertools.product([0, 1], repeat=3):
        seeds = seeds_of(with_seeds(small_scene, o, i), r, monkeypatch)
        assert (seeds.order, seeds.ik, seeds.run) == (o, i, r)
        drawn[(o, i, r)] = seeds.seed("set", 0, 0)
        # the stream is numpy's SeedSequence of the words [order, ik, run, crc32(name), keys]
        words = [o, i, r, zlib.crc32(b"set"), 0, 0]
        assert drawn[(o, i, r)] == int(np.random.SeedSequence(words).generate_state(1)[0])
    assert len(set(drawn.values())) == len(drawn)  # no two triples share a stream


def first_swarm(scene, seed) -> np.ndarray:
    """The first IK swarm ``plan(scene, seed)`` reports (the plan stopped there)."""
    found = []

    def grab(stage, info):
        if stage == "ik" and "configurations" in info:
            found.append(np.array(info["configurations"]))
            raise SeenEnoughError

    with pytest.raises(SeenEnoughError):
        plan(scene, seed=seed, progress=grab)
    return found[0]


def test_other_seeds_draw_other_swarms(make_small):
    scene = make_small(method="single")  # its IK comes right after the order: a quick stop
    base = first_swarm(scene, 0)
    np.testing.assert_array_equal(first_swarm(scene, 0), base)
    run, ik, order = (
        first_swarm(scene, 1),
        first_swarm(with_seeds(scene, ik=1), 0),
        first_swarm(with_seeds(scene, order=1), 0),
    )
    for other in (run, ik, order):
        assert other.shape == base.shape and not np.array_equal(other, base)
    # before the seed tree, [ik] seed = 1 with --seed 0 planned as [ik] seed = 0 with --seed 1
    assert not np.array_equal(run, ik)
