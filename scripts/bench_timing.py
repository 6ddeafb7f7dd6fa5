"""Benchmark the time parametrisation on synthetic motions like swarmplan's.

Two kinds of joint-space polylines on a 5-joint arm, with vmax = [180, 180, 180, 225, 225] deg/s
and amax = [360, 360, 360, 450, 450] deg/s²:

* ``dense``: *line* motions — a smooth random joint curve (a natural cubic spline through 4
  configurations, each joint moving up to ±40° from one to the next) sampled so that no joint
  moves more than 0.5° between waypoints (kept if it has 50–800 waypoints).
* ``sparse``: *free* motions — 5–10 random waypoints, each joint jumping up to ±60°.
* ``plan`` (with ``--plan plan.json``): the motions of a plan written by ``swarmplan plan``
  (``motions[*].waypoints_deg``).

Every variant is timed in the same run and compared with the two trapezoid baselines
(``trapezoid_waypoints``: stop at every waypoint; ``trapezoid_direct``: one straight joint line
from start to goal, which ignores the obstacles and is only a yardstick). For each variant the
table gives the duration ratios (median and range over the motions), the deviation from the
polyline, the compute time of the parametrisation itself, and the worst sampled
``max(|q̇|/vmax, |q̈|/amax)`` at 250 Hz and 1 kHz.

Run: ``python scripts/bench_timing.py [--motions 20] [--seed 0] [--step-deg 0.5]
[--plan DIR/plan.json]`` (the numbers quoted in ``swarmplan.planner.timing.methods`` come from it).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np
from scipy.interpolate import CubicSpline

from swarmplan.io.strict_json import read_plan_json
from swarmplan.planner.timing.methods import (
    JointLimits,
    TimedMotion,
    sample_uniform,
    time_parametrize,
    trapezoid_direct,
    trapezoid_waypoints,
)

DEG = np.pi / 180
LIMITS = JointLimits(
    velocity=np.array([180, 180, 180, 225, 225]) * DEG,
    acceleration=np.array([360, 360, 360, 450, 450]) * DEG,
)


def dense_motion(rng: np.random.Generator, step_deg: float = 0.5) -> np.ndarray:
    """A smooth random joint curve sampled every ``step_deg`` of the fastest joint [rad]."""
    while True:
        controls = np.cumsum(rng.uniform(-40, 40, (4, 5)), axis=0) * DEG
        curve = CubicSpline(np.linspace(0, 1, 4), controls, bc_type="natural")
        fine = curve(np.linspace(0, 1, 20001))
        travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(fine, axis=0)).max(axis=1))])
        m = int(np.ceil(travel[-1] / (step_deg * DEG))) + 1
        if 50 <= m <= 800:
            break
    at = np.interp(np.linspace(0, travel[-1], m), travel, np.linspace(0, 1, 20001))
    return curve(at)


def sparse_motion(rng: np.random.Generator) -> np.ndarray:
    """5–10 waypoints, each joint jumping up to ±60° between them [rad]."""
    n = int(rng.integers(5, 11))
    steps = rng.uniform(-60, 60, (n - 1, 5)) * DEG
    start = rng.uniform(-90, 90, (1, 5)) * DEG
    return np.concatenate([start, start + np.cumsum(steps, axis=0)])


def worst_ratio(motion: TimedMotion, rate_hz: float) -> float:
    """Largest ``|q̇|/vmax`` or ``|q̈|/amax`` when sampled at ``rate_hz``."""
    _, _, qd, qdd = sample_uniform(motion, rate_hz)
    return float(
        max((np.abs(qd) / LIMITS.velocity).max(), (np.abs(qdd) / LIMITS.acceleration).max())
    )


Variant = Callable[[np.ndarray], TimedMotion]

VARIANTS: dict[str, dict[str, Variant]] = {
    "dense": {
        "auto (budget 0.01 rad)": lambda W: time_parametrize(W, LIMITS),
        "toppra-spline": lambda W: time_parametrize(W, LIMITS, method="toppra-spline"),
        "toppra-blend 0.01 rad": lambda W: time_parametrize(W, LIMITS, method="toppra-blend"),
        "polyline-rest": lambda W: time_parametrize(W, LIMITS, method="polyline-rest"),
    },
    "sparse": {
        "auto (budget 0.001 rad)": lambda W: time_parametrize(W, LIMITS, max_deviation=1e-3),
        "auto (budget 0.01 rad)": lambda W: time_parametrize(W, LIMITS),
        "auto (budget 0.03 rad)": lambda W: time_parametrize(W, LIMITS, max_deviation=0.03),
        "auto (budget 0.1 rad)": lambda W: time_parametrize(W, LIMITS, max_deviation=0.1),
        "toppra-spline": lambda W: time_parametrize(W, LIMITS, method="toppra-spline"),
        "toppra-spline densify 0.1": lambda W: time_parametrize(
            W, LIMITS, method="toppra-spline", densify_step=0.1
        ),
        "toppra-spline densify 0.02": lambda W: time_parametrize(
            W, LIMITS, method="toppra-spline", densify_step=0.02
        ),
        "polyline-rest": lambda W: time_parametrize(W, LIMITS, method="polyline-rest"),
    },
}
VARIANTS["plan"] = VARIANTS["dense"]


def _range(x: list[float], fmt: str) -> str:
    return f"{np.median(x):{fmt}} [{min(x):{fmt}}, {max(x):{fmt}}]"


def main() -> None:
    """Run the benchmark and print one Markdown table per kind of motion."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--motions", type=int, default=20, help="motions of each kind")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--step-deg",
        type=float,
        default=0.5,
        help="largest joint step between the waypoints of dense motions [deg]",
    )
    parser.add_argument("--plan", help="also time the motions of this plan.json")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    kinds = {
        "dense": [dense_motion(rng, args.step_deg) for _ in range(args.motions)],
        "sparse": [sparse_motion(rng) for _ in range(args.motions)],
    }
    if args.plan:
        plan = read_plan_json(args.plan)
        kinds["plan"] = [np.radians(m["waypoints_deg"]) for m in plan["motions"]]
    for kind, motions in kinds.items():
        sizes = [len(W) for W in motions]
        by_wp = [trapezoid_waypoints(W, LIMITS) for W in motions]
        direct = [trapezoid_direct(W[0], W[-1], LIMITS) for W in motions]
        print(f"\n### {kind}: {len(motions)} motions, {min(sizes)}–{max(sizes)} waypoints")
        print(
            f"trapezoid-waypoints: {_range([m.duration_s for m in by_wp], '.2f')} s; "
            f"trapezoid-direct: {_range([m.duration_s for m in direct], '.2f')} s\n"
        )
        print(
            "| variant | chosen | T / trapezoid-waypoints | T / trapezoid-direct "
            "| deviation [rad] | compute [ms] | gridpoints | worst 250 Hz | worst 1 kHz |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        for name, variant in VARIANTS[kind].items():
            timed = [variant(W) for W in motions]
            chosen = sorted({m.method for m in timed})
            vs_wp = [m.duration_s / b.duration_s for m, b in zip(timed, by_wp, strict=True)]
            vs_direct = [m.duration_s / d.duration_s for m, d in zip(timed, direct, strict=True)]
            print(
                f"| {name} | {', '.join(chosen)} "
                f"| {_range(vs_wp, '.3f')} "
                f"| {_range(vs_direct, '.2f')} "
                f"| {max(m.max_deviation_rad for m in timed):.1e} "
                f"| {_range([1e3 * m.compute_time_s for m in timed], '.1f')} "
                f"| {_range([m.n_gridpoints for m in timed], '.0f')} "
                f"| {max(worst_ratio(m, 250) for m in timed):.4f} "
                f"| {max(worst_ratio(m, 1000) for m in timed):.4f} |"
            )
        base_ms = [1e3 * m.compute_time_s for m in by_wp]
        print(f"\n(trapezoid-waypoints itself: {_range(base_ms, '.2f')} ms)")


if __name__ == "__main__":
    main()
