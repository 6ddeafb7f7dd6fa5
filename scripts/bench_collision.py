"""Whole-arm configuration checks per second: batched vs one-by-one, hulls vs meshes, in one run.

``--robot table1`` (default): the Table-1 arm of ``scenes/paper.toml`` against the paper's two
cylinders; ``--robot ur5`` / ``--robot panda``: the example-robot-data arms of
``scenes/ur5_cell.toml`` / ``scenes/panda_shelf.toml`` (mesh collision geometry) against those
scenes' obstacles; link_margin from the scene. Random configurations inside the joint limits,
fixed seed. Measures

- one-by-one: ``ArmChecker.check(q)`` in a Python loop (collision + clearance + names);
- batched: ``ArmChecker.check_batch(Q)`` (parallel collisions on a GeometryPool plus one
  ``computeDistances`` per configuration);
- batched, every pair: the same without the bounding-sphere pair skipping (the old path);
- batched booleans only: ``configs_clear(Q, distances=False)``;
- the same with ``convex_hulls=False`` (the robot's BVH meshes) on ``--mesh-n`` configurations,
  as the baseline of the hull figures (robots without meshes: identical geometry);
- exact end-effector segment checks per second (the distance-matrix kernel);

and checks the batched answers equal the one-by-one answers, and that hulls are conservative
(hull clearance ≤ mesh clearance, hull-clear ⇒ mesh-clear).

Usage: ``.venv/bin/python scripts/bench_collision.py [--robot table1|ur5|panda] [--n 20000]
[--threads 2] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from swarmplan.collision import ArmChecker
from swarmplan.collision.segments import segment_distances
from swarmplan.planner.world import build_obstacles
from swarmplan.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
SCENES = {
    "table1": ROOT / "scenes" / "paper.toml",
    "ur5": ROOT / "scenes" / "ur5_cell.toml",
    "panda": ROOT / "scenes" / "panda_shelf.toml",
}


def best_rate(fn, n, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return n / best


def every_pair(checker):
    """A copy of the checker's state that computes every link–obstacle pair (no bounds)."""

    def run(Q):
        bounds, checker._bounds = checker._bounds, None
        try:
            return checker.check_batch(Q)
        finally:
            checker._bounds = bounds

    return run


def pairs_computed(checker, Q):
    """Lower estimate of the exact link–obstacle distances per configuration in a batch.

    Counts the pairs whose bound is below the final minimum or not positive (all of them are
    computed; a few more may be, before the running minimum reaches its final value).
    """
    if checker._bounds is None:
        return float(len(checker._distance_model.collisionPairs))
    lower = np.sort(checker._bounds.lower(Q), axis=1)
    best = checker.check_batch(Q).min_distance
    return float(np.mean(np.sum(lower < best[:, None], axis=1)))


def rates(checker, Q, single, repeat):
    """Configs/s: one-by-one, batched, batched every pair, batched booleans, batches of 100."""
    nq = Q.shape[1]
    one = best_rate(lambda: [checker.check(q) for q in single], len(single), repeat)
    batch = best_rate(lambda: checker.check_batch(Q), len(Q), repeat)
    full = best_rate(lambda: every_pair(checker)(Q), len(Q), repeat)
    bools = best_rate(lambda: checker.check_batch(Q, distances=False), len(Q), repeat)
    swarm = Q[: (len(Q) // 100) * 100].reshape(-1, 100, nq)  # swarm-sized batches
    small = best_rate(lambda: [checker.check_batch(S) for S in swarm], swarm.size // nq, 1)
    return one, batch, full, bools, small


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", choices=sorted(SCENES), default="table1")
    parser.add_argument("--scene", help="scene file (default: the robot's scene)")
    parser.add_argument("--n", type=int, default=20000, help="configurations per batch")
    parser.add_argument("--single", type=int, default=4000, help="configurations one-by-one")
    parser.add_argument("--mesh-n", type=int, default=1000, help="configurations for meshes")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    scene = load_scene(args.scene or SCENES[args.robot])
    robot = scene.robot
    coal_obstacles = build_obstacles(scene.obstacles, scene.path)
    margin = scene.collision.link_margin
    hulls = ArmChecker(robot, coal_obstacles, margin, args.threads, convex_hulls=True)
    meshes = ArmChecker(robot, coal_obstacles, margin, args.threads, convex_hulls=False)
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower, robot.upper, (args.n, robot.nq))
    pairs = len(hulls.geometry_model.collisionPairs)
    print(
        f"{robot.source}: {hulls.n_robot_geoms} link geometries, {len(hulls.obstacles)} "
        f"obstacles, {pairs} collision pairs, link_margin {margin * 1e3:g} mm, "
        f"{args.threads} threads, {os.cpu_count()} CPUs"
    )

    single = Q[: args.single]
    hull_rates = rates(hulls, Q, single, args.repeat)
    QM = Q[: args.mesh_n]
    mesh_rates = rates(meshes, QM, QM[: args.single], 1)

    result = hulls.check_batch(Q)
    ref = [hulls.check(q) for q in single]
    agree = np.array_equal(result.clear[: len(single)], [c.clear for c in ref])
    err = np.max(np.abs(result.min_distance[: len(single)] - [c.min_distance for c in ref]))
    full_err = np.max(np.abs(result.min_distance - every_pair(hulls)(Q).min_distance))
    mesh = meshes.check_batch(QM)
    sub = result.min_distance[: len(QM)]
    separated = sub > 0
    excess = float(np.max(sub[separated] - mesh.min_distance[separated], initial=-np.inf))
    unsafe = int(np.sum(result.clear[: len(QM)] & ~mesh.clear))
    n_pairs = len(hulls._distance_model.collisionPairs)
    print(
        f"clear on the first {len(QM)}: hulls {result.clear[: len(QM)].mean():.1%}, "
        f"meshes {mesh.clear.mean():.1%}; exact distances per batched configuration: ≥ "
        f"hulls {pairs_computed(hulls, Q):.2f}, meshes {pairs_computed(meshes, QM):.2f} "
        f"of {n_pairs} pairs"
    )
    print(
        "                                    hulls [configs/s]   meshes [configs/s]  hulls/meshes"
    )
    labels = (
        "one-by-one config_clear",
        "batched configs_clear",
        "batched, every pair",
        "batched, booleans only",
        "batched in batches of 100",
    )
    one, m_one = hull_rates[0], mesh_rates[0]
    for label, h, m in zip(labels, hull_rates, mesh_rates, strict=True):
        print(
            f"{label + ':':32s} {h:14,.0f} ({h / one:5.2f}x) "
            f"{m:14,.0f} ({m / m_one:5.2f}x) {h / m:8.2f}x"
        )
    print(
        f"batched == one-by-one: clear {agree}, max clearance difference {err:.1e} m "
        f"(batched vs every pair: {full_err:.1e} m)"
    )
    print(
        f"hulls vs meshes on {len(QM)} configurations: max(hull - mesh clearance) where "
        f"separated {excess:.1e} m, hull-clear but mesh-colliding {unsafe}"
    )

    obstacles = build_obstacles(scene.obstacles, scene.path)
    lo, hi = (
        np.min([robot.fk(q) for q in single[:200]], 0),
        np.max([robot.fk(q) for q in single[:200]], 0),
    )
    P = rng.uniform(lo, hi, (2000, 2, 3))
    seg = best_rate(lambda: [segment_distances(p, q, obstacles) for p, q in P], len(P), 1)
    print(f"exact EE segment checks:         {seg:12,.0f} segments/s ({len(obstacles)} obstacles)")


if __name__ == "__main__":
    main()
