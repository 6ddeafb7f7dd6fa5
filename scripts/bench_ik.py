"""Benchmark position IK on UR5 and Panda: QPSO+refinement vs PSO+refinement vs Pinocchio DLS.

Targets are FK of random configurations inside the limits (so every target is reachable); each
is solved from a different random configuration. Reports the success rate (error ≤ 1e-6 mm),
median CPU and wall time per target (and the wall 95th percentile), each median as a ratio to
DLS measured in the same run, and the median movement.

    .venv/bin/python scripts/bench_ik.py              # quick: 100 targets per robot
    .venv/bin/python scripts/bench_ik.py --n 1000     # the acceptance run
    .venv/bin/python scripts/bench_ik.py --preset paper --n 100   # the paper's swarm size
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from swarmplan.ik import (
    DLSSettings,
    IKProblem,
    PSOSettings,
    QPSOSettings,
    solve_dls,
    solve_pso,
    solve_qpso,
)
from swarmplan.robot import Robot

TOL_M = 1e-9  # 1e-6 mm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100, help="targets per robot")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda"])
    parser.add_argument("--no-polish", action="store_true", help="skip the movement stage")
    parser.add_argument("--preset", choices=["fast", "paper"], default="fast")
    args = parser.parse_args()
    qpso = QPSOSettings.fast() if args.preset == "fast" else QPSOSettings.paper()
    pso = PSOSettings.fast() if args.preset == "fast" else PSOSettings.paper()
    if args.no_polish:
        qpso = qpso.with_refine(minimize_movement=False)
        pso = replace(pso, refine=qpso.refine)
    no_swarm = replace(qpso, particles=1, iterations=0)
    solvers = {
        f"qpso+refine ({args.preset})": lambda p, s: solve_qpso(p, qpso, s),
        f"pso+refine ({args.preset})": lambda p, s: solve_pso(p, pso, s),
        "dls (pinocchio)": lambda p, s: solve_dls(p, DLSSettings(), s),
        # no swarm: LM from the previous configuration + the movement polish (QPSO's share)
        "refine only": lambda p, s: solve_qpso(p, no_swarm, s),
    }
    for name in args.robots:
        robot = Robot.load(name)
        rng = np.random.default_rng(args.seed)
        lo, hi = robot.lower, robot.upper
        goals = rng.uniform(lo, hi, size=(args.n, robot.nq))
        starts = rng.uniform(lo, hi, size=(args.n, robot.nq))
        targets = robot.fk_batch(goals)
        problems = [
            IKProblem.build(robot, t, q, tolerance=TOL_M)
            for t, q in zip(targets, starts, strict=True)
        ]
        # warm-up (imports, caches)
        for solve in solvers.values():
            solve(problems[0], 0)
        # Solvers take turns on each target, so a load change on the machine hits all alike;
        # times are process CPU time (robust to other processes) and wall time.
        records = {label: ([], [], 0, [], []) for label in solvers}
        for k, problem in enumerate(problems):
            for label, solve in solvers.items():
                cpu, wall, ok, movement, before = records[label]
                c0, t0 = time.process_time(), time.perf_counter()
                r = solve(problem, args.seed + k)
                wall.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
                assert robot.within_limits(r.q)
                ok += bool(r.reached and r.error <= TOL_M)
                movement.append(r.movement_deg)
                before.append(r.error_before_refinement)
                records[label] = (cpu, wall, ok, movement, before)
        stats = {
            label: (np.array(cpu), np.array(wall), ok, np.array(mv), np.array(bf))
            for label, (cpu, wall, ok, mv, bf) in records.items()
        }
        dls_cpu = np.median(stats["dls (pinocchio)"][0])
        dls_wall = np.median(stats["dls (pinocchio)"][1])
        print(f"\n{name} (nq={robot.nq}), {args.n} random reachable targets, tol 1e-6 mm")
        print(
            f"{'solver':20s} {'success':>8s} {'cpu ms':>7s} {'x DLS':>6s} {'wall ms':>8s} "
            f"{'x DLS':>6s} {'p95 wall':>8s} {'Σ|Δθ| deg':>10s} {'err before':>13s}"
        )
        for label, (cpu, wall, ok, movement, before) in stats.items():
            print(
                f"{label:20s} {100 * ok / args.n:7.1f}% {1e3 * np.median(cpu):7.2f} "
                f"{np.median(cpu) / dls_cpu:6.2f} {1e3 * np.median(wall):8.2f} "
                f"{np.median(wall) / dls_wall:6.2f} {1e3 * np.percentile(wall, 95):8.2f} "
                f"{np.median(movement):10.1f} {1e3 * np.median(before):10.3g} mm"
            )
        print("(medians; Σ|Δθ| = movement from the start configuration; err before = swarm only)")


if __name__ == "__main__":
    main()
