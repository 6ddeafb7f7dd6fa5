"""Whole-arm configuration checks per second: batched vs one-by-one, in one run.

The Table-1 arm of ``scenes/paper.toml`` against the paper's two cylinders (link_margin from the
scene). Random configurations inside the joint limits, fixed seed. Measures

- one-by-one: ``ArmChecker.config_clear(q)`` in a Python loop (collision + clearance + names);
- batched: ``ArmChecker.configs_clear(Q)`` (parallel collisions on a GeometryPool plus one
  ``computeDistances`` per configuration);
- batched booleans only: ``configs_clear(Q, distances=False)``;
- exact end-effector segment checks per second (the distance-matrix kernel).

and checks the batched answers equal the one-by-one answers.

Usage: ``.venv/bin/python scripts/bench_collision.py [--n 20000] [--threads 2] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from swarmplan.collision import ArmChecker
from swarmplan.collision.segments import segment_distances
from swarmplan.obstacles import build_obstacles
from swarmplan.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]


def best_rate(fn, n, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return n / best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(ROOT / "scenes" / "paper.toml"))
    parser.add_argument("--n", type=int, default=20000, help="configurations per batch")
    parser.add_argument("--single", type=int, default=4000, help="configurations one-by-one")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    scene = load_scene(args.scene)
    checker = ArmChecker.from_scene(scene, n_threads=args.threads)
    robot = scene.robot
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower, robot.upper, (args.n, robot.nq))
    pairs = len(checker.geometry_model.collisionPairs)
    print(
        f"{robot.source}: {checker.n_robot_geoms} link geometries, {len(checker.obstacles)} "
        f"obstacles, {pairs} collision pairs, link_margin {checker.link_margin * 1e3:g} mm, "
        f"{args.threads} threads, {os.cpu_count()} CPUs"
    )

    single = Q[: args.single]
    one = best_rate(lambda: [checker.config_clear(q) for q in single], len(single), args.repeat)
    batch = best_rate(lambda: checker.configs_clear(Q), len(Q), args.repeat)
    bools = best_rate(lambda: checker.configs_clear(Q, distances=False), len(Q), args.repeat)
    swarm = Q[: (len(Q) // 100) * 100].reshape(-1, 100, robot.nq)  # swarm-sized batches
    small = best_rate(lambda: [checker.configs_clear(S) for S in swarm], swarm.size // robot.nq, 1)

    result = checker.configs_clear(Q)
    ref = [checker.config_clear(q) for q in single]
    agree = np.array_equal(result.clear[: len(single)], [c.clear for c in ref])
    err = np.max(np.abs(result.min_distance[: len(single)] - [c.min_distance for c in ref]))
    print(f"clear: {result.clear.mean():.1%} of the configurations")
    print(f"one-by-one config_clear:         {one:12,.0f} configs/s")
    print(f"batched configs_clear:           {batch:12,.0f} configs/s  ({batch / one:.2f}x)")
    print(f"batched, booleans only:          {bools:12,.0f} configs/s  ({bools / one:.2f}x)")
    print(f"batched in batches of 100:       {small:12,.0f} configs/s  ({small / one:.2f}x)")
    print(f"batched == one-by-one: clear {agree}, max clearance difference {err:.1e} m")

    obstacles = build_obstacles(scene.obstacles)
    P = rng.uniform(-0.1, 0.45, (2000, 2, 3))
    seg = best_rate(lambda: [segment_distances(p, q, obstacles) for p, q in P], len(P), 1)
    print(f"exact EE segment checks:         {seg:12,.0f} segments/s ({len(obstacles)} obstacles)")


if __name__ == "__main__":
    main()
