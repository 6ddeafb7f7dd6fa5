"""Per-target work across processes: the configuration sets of many targets at once.

Each target's set (:func:`~swarmplan.planner.configurations.sets.configuration_set`: QPSO from
several anchors, self-motion sampling, the clearance rescue) depends only on the scene, the seed
and the target, so targets are shared out among worker processes and the sets are the same,
bit for bit, whatever the number of workers.

Decisions: workers are *spawned* (a fresh interpreter that loads the pickled scene and builds
its own arm checker, single-threaded), never forked: coal and Pinocchio run OpenMP thread pools,
which do not survive a fork; they leave Ctrl-C to the parent, which terminates them before it
exits (:func:`~swarmplan.io.worker_pool.spawned_pool`). Starting a worker costs about a second
of imports, so the pool is used only from :data:`PARALLEL_MIN_TARGETS` targets on; below, or
with one worker, the sets are computed in this process.
"""

from __future__ import annotations

import signal
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed

from swarmplan.collision import DistanceMatrix, queries
from swarmplan.io.worker_pool import spawned_pool
from swarmplan.planner.configurations.sets import ConfigurationSet, configuration_set
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.world import World
from swarmplan.scene import Scene

PARALLEL_MIN_TARGETS = 24
"""Fewest targets for which the configuration sets are computed in worker processes."""

_WORKER: tuple[World, Scene, Seeds] | None = None


def _start_worker(scene: Scene, matrix: DistanceMatrix, seeds: Seeds, filters: list) -> None:
    global _WORKER
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    warnings.filters[:] = filters  # the parent's warning policy (the CLI shows none)
    _WORKER = (World.from_scene(scene, matrix, n_threads=1), scene, seeds)


def _worker_set(index: int) -> tuple[ConfigurationSet, queries.QueryCount]:
    assert _WORKER is not None, "the worker was not started"
    world, scene, seeds = _WORKER
    before = queries.COUNT.copy()
    found = configuration_set(world, scene.plan, scene.ik, seeds, index)
    return found, queries.since(before)


def configuration_sets(
    world: World,
    scene: Scene,
    seeds: Seeds,
    indices: Sequence[int],
    workers: int = 1,
    on_done: Callable[[int, int], None] | None = None,
) -> dict[int, ConfigurationSet]:
    """The configuration sets of ``indices``, in ``workers`` processes where that pays.

    Args:
        world: The cell (built in each worker again from ``scene``: coal objects do not
            pickle).
        scene: The scene: what the workers build their world from, and its ``[plan]`` and
            ``[ik]`` settings.
        seeds: The plan's seed tree.
        indices: Target indices.
        workers: Processes to use (1: this one).
        on_done: Called as ``on_done(done, total)`` after each set (progress).

    Returns:
        Target index → its set; the same for any ``workers``.
    """
    indices = list(indices)
    total = len(indices)
    sets: dict[int, ConfigurationSet] = {}
    if workers <= 1 or total < PARALLEL_MIN_TARGETS:
        for k, i in enumerate(indices):
            sets[i] = configuration_set(world, scene.plan, scene.ik, seeds, i)
            if on_done is not None:
                on_done(k + 1, total)
        return sets
    with spawned_pool(
        min(workers, total), _start_worker, (scene, world.matrix, seeds, list(warnings.filters))
    ) as pool:
        futures = {pool.submit(_worker_set, i): i for i in indices}
        for future in as_completed(futures):
            sets[futures[future]], checks = future.result()
            queries.add(checks)  # the plan counts the workers' checks too
            if on_done is not None:
                on_done(len(sets), total)
    return {i: sets[i] for i in indices}
