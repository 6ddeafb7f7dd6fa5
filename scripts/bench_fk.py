"""Configurations per second of ``Robot.fk_batch`` vs a Python loop over Pinocchio's FK.

Both are measured in the same run (the machine is shared and noisy), best of several repeats,
and printed with their ratio. ``fk_batch`` is the inner loop of both swarms.

    python scripts/bench_fk.py [--robots table1,ur5,panda] [--repeats 7]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from swarmplan.robot import Robot

ROOT = Path(__file__).resolve().parents[1]


def best_time(fn, repeats: int) -> float:
    """Best wall time of ``fn()`` over ``repeats`` calls [s]."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def pinocchio_loop(robot: Robot, Q: np.ndarray) -> np.ndarray:
    """The baseline: one Pinocchio FK call per configuration."""
    model, data, fid = robot.model, robot.model.createData(), robot.ee_frame_id
    out = np.empty((len(Q), 3))
    for k, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        out[k] = pin.updateFramePlacement(model, data, fid).translation
    return out


def main() -> None:
    """Run the benchmark and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", default="table1,ur5,panda")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    print(f"{'robot':8} {'N':>6} {'fk_batch [cfg/s]':>18} {'pin loop [cfg/s]':>18} {'ratio':>7}")
    for name in args.robots.split(","):
        robot = (
            Robot.from_urdf(ROOT / "robots" / "table1_arm.urdf")
            if name == "table1"
            else Robot.load(name)
        )
        rng = np.random.default_rng(0)
        for n in (100, 10_000):
            Q = rng.uniform(robot.lower, robot.upper, (n, robot.nq))
            assert np.allclose(robot.fk_batch(Q), pinocchio_loop(robot, Q), atol=1e-12)
            inner = max(1, 20_000 // n)

            def batched(Q=Q, robot=robot, inner=inner):
                for _ in range(inner):
                    robot.fk_batch(Q)

            t_batch = best_time(batched, args.repeats) / inner
            t_loop = best_time(lambda Q=Q, robot=robot: pinocchio_loop(robot, Q), 3)
            print(
                f"{name:8} {n:>6} {n / t_batch:>18,.0f} {n / t_loop:>18,.0f} "
                f"{t_loop / t_batch:>6.1f}x"
            )


if __name__ == "__main__":
    main()
