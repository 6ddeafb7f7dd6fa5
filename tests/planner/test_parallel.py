"""Configuration sets in worker processes are the sets computed in this one, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.collision import queries
from swarmplan.commands import plan as plan_command
from swarmplan.planner.configurations import parallel
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.world import World, scene_distance_matrix
from swarmplan.scene import load_scene
from tests.helpers import SCENES


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_workers_give_the_same_sets():
    scene = load_scene(SCENES / "pillars24.toml")
    world, seeds = World.from_scene(scene), Seeds(run=3)
    n = len(scene.targets)
    assert n >= parallel.PARALLEL_MIN_TARGETS  # so the pool is really used
    steps = []
    before = queries.COUNT.copy()
    alone = parallel.configuration_sets(world, scene, seeds, range(n), workers=1)
    checked_alone, before = queries.since(before), queries.COUNT.copy()
    shared = parallel.configuration_sets(
        world, scene, seeds, range(n), 2, lambda d, t: steps.append((d, t))
    )
    # the workers' checks are counted in this process, the same as when it does them itself
    assert queries.since(before) == checked_alone and checked_alone.distances > 0
    assert list(shared) == list(range(n))
    assert steps == [(k, n) for k in range(1, n + 1)]
    for i in range(n):
        np.testing.assert_array_equal(shared[i].configurations, alone[i].configurations)
        np.testing.assert_array_equal(shared[i].clearances, alone[i].clearances)
        assert shared[i].clear == alone[i].clear


def test_the_command_line_states_the_same_threshold():
    assert plan_command.PARALLEL_MIN_TARGETS == parallel.PARALLEL_MIN_TARGETS


def _worker_filters() -> list:
    import warnings

    return [(f[0], f[2].__name__) for f in warnings.filters]


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_workers_take_the_parents_warning_policy():
    # the command line shows no library warning: neither may its worker processes
    import multiprocessing
    import warnings
    from concurrent.futures import ProcessPoolExecutor

    scene = load_scene(SCENES / "paper.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        filters = list(warnings.filters)
    with ProcessPoolExecutor(
        1,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=parallel._start_worker,
        initargs=(scene, scene_distance_matrix(scene), Seeds(), filters),
    ) as pool:
        in_worker = pool.submit(_worker_filters).result()
    assert in_worker[0] == ("ignore", "Warning")  # first match wins: every warning is ignored
    assert in_worker == [(f[0], f[2].__name__) for f in filters]
