"""Ordering at scale: tuned MACO against LKH-3 in the same run, and the distance matrix's time.

    .venv/bin/python scripts/bench_scale.py                       # 50, 150, 500, 1000 targets
    .venv/bin/python scripts/bench_scale.py --sizes 150 --obstacles forest --seeds 0,1,2

Scenes are generated, seeded: targets are end-effector points of random configurations of the
Table-1 arm (``robots/table1_arm.urdf``) within its joint limits, with z > 10 mm and at least
``--clearance`` (5 mm) from every obstacle; the obstacles are the paper scene's two cylinders
(``--obstacles paper``, as in issue 12's measurement) or the seven pillars of
``scenes/forest30.toml`` (``--obstacles forest``). The tour is closed from target 0.

Per size it prints the distance-matrix time (and, ``dm old``, the old one-coal-query-per-
segment loop's, timed on 1000 sampled segments and extrapolated), LKH's time and length, tuned
MACO's time, length and iterations, and the ratios MACO/LKH of time and length (gap in %).
Everything is measured in this run, one after the other, on whatever load the machine has;
progress goes to stderr. LKH runs 10 times (its default) up to 500 targets, once above.

Stages run per scene, in order: ``distance_matrix`` → ``lkh`` → ``maco`` → ``plan`` (the
``STAGES`` table). ``plan`` runs the whole planner (``swarmplan.planner.plan``, ``--workers``
processes, default the cores) up to ``--plan-max`` targets (150): on a scene of the same size
and obstacles whose targets each have a whole-arm-clear configuration
(``scripts/arm_scenes.py``; the ordering scenes above only keep targets 5 mm from the
obstacles, which the whole arm may not reach clear), and prints its stage times in a second
table.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from arm_scenes import write_scene

from swarmplan.collision import distance_matrix_from, segment_distances
from swarmplan.collision.obstacles import CoalObstacle
from swarmplan.planner.world import build_obstacles
from swarmplan.robot import Robot
from swarmplan.scene import load_scene
from swarmplan.tour import MacoSettings, TourProblem, solve_lkh, solve_maco

ROOT = Path(__file__).resolve().parents[1]
OBSTACLE_SCENES = {"paper": "paper.toml", "forest": "forest30.toml"}


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def load_obstacles(name: str) -> tuple[CoalObstacle, ...]:
    scene = load_scene(ROOT / "scenes" / OBSTACLE_SCENES[name])
    return build_obstacles(scene.obstacles, scene.path)


def make_targets(
    robot: Robot,
    obstacles: tuple[CoalObstacle, ...],
    n: int,
    seed: int,
    clearance: float = 0.005,
    z_min: float = 0.01,
) -> np.ndarray:
    """``n`` reachable targets [m]: FK of uniform random configurations within the limits."""
    rng = np.random.default_rng(seed)
    found: list[np.ndarray] = []
    total = 0
    while total < n:
        Q = rng.uniform(robot.lower, robot.upper, (4 * n, robot.nq))
        X = robot.fk_batch(Q).copy()
        X = X[X[:, 2] > z_min]
        if obstacles:
            X = X[np.min([o.point_clearance(X) for o in obstacles], axis=0) > clearance]
        found.append(X)
        total += len(X)
    return np.concatenate(found)[:n]


@dataclass
class Run:
    """What one scene measured (times [s], lengths [m])."""

    n: int
    seed: int
    blocked: int = 0
    times: dict[str, float] = field(default_factory=dict)
    lkh_length: float = np.nan
    maco_length: float = np.nan
    maco_iterations: int = 0
    maco_best_iteration: int = 0
    plan_times: dict[str, float] = field(default_factory=dict)
    plan_ok: bool = False
    plan_problem: str = ""


def stage_distance_matrix(ctx: dict, run: Run) -> None:
    dm = distance_matrix_from(ctx["targets"], ctx["obstacles"], 0.0)
    ctx["problem"] = TourProblem(dm.lengths, closed=True, first=0, points=ctx["targets"])
    run.blocked = len(dm.blocked)


def one_query_per_segment_s(targets: np.ndarray, obstacles, samples: int = 1000) -> float:
    """Baseline: the old loop (one coal query per segment), timed on a sample, extrapolated [s]."""
    n = len(targets)
    i, j = np.triu_indices(n, 1)
    pick = np.random.default_rng(0).choice(len(i), min(samples, len(i)), replace=False)
    t = time.perf_counter()
    for a, b in zip(i[pick], j[pick], strict=True):
        segment_distances(targets[a], targets[b], obstacles)
    return (time.perf_counter() - t) / len(pick) * len(i)


def stage_lkh(ctx: dict, run: Run) -> None:
    r = solve_lkh(ctx["problem"], runs=ctx["lkh_runs"], seed=run.seed)
    run.lkh_length = r.length


def stage_maco(ctx: dict, run: Run) -> None:
    r = solve_maco(ctx["problem"], MacoSettings.preset("tuned"), seed=run.seed)
    assert np.isfinite(ctx["problem"].tour_length(r.order))
    run.maco_length, run.maco_iterations, run.maco_best_iteration = (
        r.length,
        r.iterations,
        r.best_iteration,
    )


def stage_plan(ctx: dict, run: Run) -> None:
    if run.n > ctx["plan_max"]:
        return
    from swarmplan.planner import plan

    with tempfile.TemporaryDirectory() as tmp:
        path = write_scene(Path(tmp) / "scene.toml", run.n, run.seed, obstacles=ctx["name"])
        result = plan(load_scene(path), seed=run.seed, workers=ctx["workers"])
    run.plan_times = dict(result.timings)
    run.plan_ok = result.ok
    run.plan_problem = result.problems[0] if result.problems else ""


STAGES: dict[str, Callable[[dict, Run], None]] = {
    "distance_matrix": stage_distance_matrix,
    "lkh": stage_lkh,
    "maco": stage_maco,
    "plan": stage_plan,
}


def measure(robot, obstacles, n: int, seed: int, lkh_runs: int, extra: dict) -> Run:
    run = Run(n, seed)
    ctx = {
        "targets": make_targets(robot, obstacles, n, seed),
        "obstacles": obstacles,
        "lkh_runs": lkh_runs,
        **extra,
    }
    run.times["dm_baseline"] = one_query_per_segment_s(ctx["targets"], obstacles)
    for name, stage in STAGES.items():
        log(f"  n={n} seed={seed}: {name} ...")
        t = time.perf_counter()
        stage(ctx, run)
        run.times[name] = time.perf_counter() - t
        log(f"  n={n} seed={seed}: {name} {run.times[name]:.2f} s")
    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="50,150,500,1000")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--obstacles", choices=sorted(OBSTACLE_SCENES), default="paper")
    ap.add_argument("--lkh-runs", type=int, default=None, help="LKH RUNS (default 10, 1 > 500)")
    ap.add_argument("--plan-max", type=int, default=150, help="plan scenes up to this size")
    ap.add_argument("--workers", type=int, default=None, help="plan's processes (the cores)")
    args = ap.parse_args()
    extra = {
        "name": args.obstacles,
        "plan_max": args.plan_max,
        "workers": args.workers or len(os.sched_getaffinity(0)),
    }
    robot = Robot.from_urdf(ROOT / "robots" / "table1_arm.urdf", ee_frame="tool")
    obstacles = load_obstacles(args.obstacles)
    log("warming up (numba compiles or loads its cache) ...")
    # big enough for the tuned preset's compiled candidate-list path (candidates_min_n), so the
    # timed runs measure the search, not numba's one-off compilation (printed apart)
    tuned = MacoSettings.preset("tuned", iterations=2)
    warm = TourProblem.from_points(np.random.default_rng(0).random((tuned.candidates_min_n, 3)))
    t_warm = time.perf_counter()
    solve_maco(warm, tuned, seed=0)
    log(f"warm-up {time.perf_counter() - t_warm:.2f} s (numba compiles once, then loads its cache)")
    runs = []
    for n in (int(s) for s in args.sizes.split(",")):
        for seed in (int(s) for s in args.seeds.split(",")):
            lkh_runs = args.lkh_runs or (10 if n <= 500 else 1)
            runs.append(measure(robot, obstacles, n, seed, lkh_runs, extra))
    print(
        f"obstacles: {args.obstacles} ({len(obstacles)} cylinders); tuned MACO vs LKH-3 (elkai), "
        "times [s], lengths [mm]"
    )
    head = (
        f"{'n':>5} {'seed':>4} {'blocked':>8} {'dm s':>6} {'dm old':>7} {'LKH s':>7} "
        f"{'MACO s':>7} {'t ratio':>7} {'LKH mm':>10} {'MACO mm':>10} {'gap %':>7} {'it':>4} "
        f"{'best it':>7}"
    )
    print(head)
    for r in runs:
        t = r.times
        print(
            f"{r.n:>5} {r.seed:>4} {r.blocked:>8} {t['distance_matrix']:>6.2f} "
            f"{t['dm_baseline']:>7.1f} {t['lkh']:>7.2f} "
            f"{t['maco']:>7.2f} {t['maco'] / t['lkh']:>7.2f} {r.lkh_length * 1e3:>10.3f} "
            f"{r.maco_length * 1e3:>10.3f} {100 * (r.maco_length / r.lkh_length - 1):>7.3f} "
            f"{r.maco_iterations:>4} {r.maco_best_iteration:>7}"
        )
    planned = [r for r in runs if r.plan_times]
    if planned:
        stages = list(dict.fromkeys(k for r in planned for k in r.plan_times))
        print(f"\nplan (workers {extra['workers']}): stage times [s]")
        print(f"{'n':>5} {'seed':>4} " + "".join(f"{s[:12]:>13}" for s in stages) + "    total  ok")
        for r in planned:
            times = "".join(f"{r.plan_times.get(s, 0.0):>13.2f}" for s in stages)
            total = sum(r.plan_times.values())
            ok = "yes" if r.plan_ok else f"NO: {r.plan_problem}"
            print(f"{r.n:>5} {r.seed:>4} {times} {total:>8.1f}  {ok}")


if __name__ == "__main__":
    main()
