"""Experiments behind the decisions recorded in swarmplan.planner.timing.methods (toppra 0.6.10).

Run: ``python scripts/experiments_timing.py [NAME ...]`` with NAME among
``bc parametrizer autogrid junction safety gridsize densify tiny noise`` (default: all).
Each prints a small table. The motions are the seeded synthetic ones of ``bench_timing.py``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from bench_timing import LIMITS, dense_motion, sparse_motion

from swarmplan.planner.timing import law as timing_law
from swarmplan.planner.timing import methods as timing
from swarmplan.planner.timing import toppra_paths, toppra_run


def _worst(qd: np.ndarray, qdd: np.ndarray) -> str:
    v = (np.abs(qd) / LIMITS.velocity).max()
    a = (np.abs(qdd) / LIMITS.acceleration).max()
    return f"|qd|/vmax {v:.4f}, |qdd|/amax {a:.4f}"


def _chord(W: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(W, axis=0), axis=1))])


def _stock(path, grid=None, parametrizer="ParametrizeConstAccel", **kwargs):
    """Plain toppra: TOPPRA([velocity, acceleration], path).compute_trajectory(0, 0)."""
    constraints = [
        toppra.constraint.JointVelocityConstraint(LIMITS.velocity),
        toppra.constraint.JointAccelerationConstraint(LIMITS.acceleration),
    ]
    algorithm = toppra.algorithm.TOPPRA(
        constraints,
        path,
        gridpoints=grid,
        solver_wrapper="seidel",
        parametrizer=parametrizer,
        **kwargs,
    )
    return algorithm, algorithm.compute_trajectory(0, 0)


def _sampled(trajectory, rate_hz: float = 1000.0):
    t = np.linspace(0, trajectory.duration, int(trajectory.duration * rate_hz) + 1)
    return trajectory(t, 1), trajectory(t, 2)


def bc() -> None:
    """Clamped vs natural end conditions of the chord-length spline (stock toppra)."""
    W = dense_motion(np.random.default_rng(0))
    s = _chord(W)
    print(f"dense path, {len(W)} waypoints; grid = knots each split in n; sampled at 1 kHz")
    for bc_type in ("clamped", "natural"):
        path = toppra.SplineInterpolator(s, W, bc_type=bc_type)
        for n in (1, 2, 4):
            grid = timing_law.subdivide(s, np.full(len(s) - 1, n))
            _, trajectory = _stock(path, grid)
            print(
                f"  {bc_type:8s} n={n}: T = {trajectory.duration:7.3f} s, "
                f"{_worst(*_sampled(trajectory))}"
            )


def parametrizer() -> None:
    """The two output parametrizers of toppra on the same TOPP-RA solution."""
    W = dense_motion(np.random.default_rng(0))
    path = toppra.SplineInterpolator(_chord(W), W, bc_type="natural")
    print(f"dense path, {len(W)} waypoints, natural spline, grid = knots; sampled at 1 kHz")
    for name in ("ParametrizeSpline", "ParametrizeConstAccel"):
        _, trajectory = _stock(path, _chord(W), parametrizer=name)
        T = trajectory.duration
        end = np.abs(trajectory(np.array([T]))[0] - W[-1]).max()
        qd_end = np.abs(trajectory(np.array([0.0, T]), 1)).max()
        print(
            f"  {name:22s}: T = {T:.4f} s, {_worst(*_sampled(trajectory))}, "
            f"|q(T) - W[-1]| = {end:.1e}, |qd| at the ends {qd_end:.1e}"
        )


def autogrid() -> None:
    """Automatic gridpoints of toppra (propose_gridpoints) vs the explicit grid of timing.py."""
    for kind, W in (
        ("dense", dense_motion(np.random.default_rng(0))),
        ("sparse", sparse_motion(np.random.default_rng(0))),
    ):
        path = toppra.SplineInterpolator(_chord(W), W, bc_type="natural")
        print(f"{kind} path, {len(W)} waypoints, natural spline; sampled at 1 kHz")
        for label, kwargs in (
            ("toppra default (1e-3, 100)", {}),
            ("gridpt_min_nb_points=1000", {"gridpt_min_nb_points": 1000}),
        ):
            algorithm, trajectory = _stock(path, **kwargs)
            print(
                f"  {label:27s}: N = {len(algorithm.gridpoints):5d}, "
                f"T = {trajectory.duration:.4f} s, {_worst(*_sampled(trajectory))}"
            )
        motion = timing.time_parametrize(W, LIMITS, method="toppra-spline")
        _, _, qd, qdd = timing.sample_uniform(motion, 1000)
        print(
            f"  {'timing (knots, checked)':27s}: N = {motion.n_gridpoints:5d}, "
            f"T = {motion.duration_s:.4f} s, {_worst(qd, qdd)}"
        )


def junction() -> None:
    """Blend path (curvature jumps at line-arc junctions): stock vs one-sided constraint."""
    print("sparse paths, blend 0.01 rad, grid of timing.py without refinement; 20 kHz samples")
    for seed in range(5):
        W = timing_law.merge_collinear(sparse_motion(np.random.default_rng(seed)))
        geometry = toppra_paths.blend_geometry(W, 0.01)
        grid = toppra_run.gridpoints(geometry, 200)
        out = []
        for name, acceleration in (
            ("stock", toppra.constraint.JointAccelerationConstraint),
            ("one-sided", toppra_run.OneSidedJointAcceleration),
        ):
            constraints = [
                toppra.constraint.JointVelocityConstraint(LIMITS.velocity),
                acceleration(LIMITS.acceleration),
            ]
            algorithm = toppra.algorithm.TOPPRA(
                constraints, geometry.path, gridpoints=grid, solver_wrapper="seidel"
            )
            algorithm.compute_parameterization(0, 0)
            sd = algorithm.problem_data.sd_vec
            t = np.concatenate([[0.0], np.cumsum(2 * np.diff(grid) / (sd[:-1] + sd[1:]))])
            path = geometry.path
            profile = timing_law.PathTiming(
                lambda s, k, o, p=path, g=grid: p.within(s, g[k], o), t, grid, sd, W[0], W[-1]
            )
            _, qd, qdd = profile.sample(np.linspace(0, t[-1], int(t[-1] * 20000)))
            out.append(f"{name}: {_worst(qd, qdd)}")
        print(f"  seed {seed}: " + " | ".join(out))


def safety() -> None:
    """Cost and effect of the safety factor (auto, 10 dense and 10 sparse motions)."""
    rng = np.random.default_rng(1)
    motions = [dense_motion(rng) for _ in range(10)] + [sparse_motion(rng) for _ in range(10)]
    runs = {"n": 0}
    original = toppra_run.run_toppra

    def counting(*args):
        runs["n"] += 1
        return original(*args)

    toppra_run.run_toppra = counting
    try:
        base = None
        for factor in (0.999, 0.995, 0.99, 0.98):
            runs["n"] = 0
            timed = [timing.time_parametrize(W, LIMITS, safety=factor) for W in motions]
            total = sum(m.duration_s for m in timed)
            base = base or total
            worst = max(
                max((np.abs(qd) / LIMITS.velocity).max(), (np.abs(qdd) / LIMITS.acceleration).max())
                for m in timed
                for _, _, qd, qdd in [timing.sample_uniform(m, 1000)]
            )
            print(
                f"  safety {factor}: total duration {total / base:.4f} of safety 0.999, "
                f"worst sampled ratio {worst:.4f}, TOPP-RA runs per motion "
                f"{runs['n'] / len(motions):.2f}"
            )
    finally:
        toppra_run.run_toppra = original


def densify() -> None:
    """Densified spline vs blend vs stopping at the corners (sparse motions)."""
    rng = np.random.default_rng(2)
    motions = [sparse_motion(rng) for _ in range(10)]
    rest = [timing.time_parametrize(W, LIMITS, method="polyline-rest").duration_s for W in motions]
    print("10 sparse motions: median [min, max] of T / T(polyline-rest), deviation/step")
    rows: list[tuple[str, Callable[[np.ndarray], timing.TimedMotion], float | None]] = [
        ("spline, raw", lambda W: timing.time_parametrize(W, LIMITS, method="toppra-spline"), None)
    ]
    for step in (0.2, 0.05, 0.01):
        rows.append(
            (
                f"spline, densify {step}",
                lambda W, h=step: timing.time_parametrize(
                    W, LIMITS, method="toppra-spline", densify_step=h
                ),
                step,
            )
        )
    for budget in (0.001, 0.01, 0.1):
        rows.append(
            (
                f"blend {budget}",
                lambda W, b=budget: timing.time_parametrize(
                    W, LIMITS, method="toppra-blend", max_deviation=b
                ),
                None,
            )
        )
    for label, make, step in rows:
        timed = [make(W) for W in motions]
        ratio = [m.duration_s / r for m, r in zip(timed, rest, strict=True)]
        dev = max(m.max_deviation_rad for m in timed)
        extra = f", deviation/step {dev / step:.3f}" if step else ""
        print(
            f"  {label:22s}: {np.median(ratio):.3f} [{min(ratio):.3f}, {max(ratio):.3f}], "
            f"max deviation {dev:.1e} rad{extra}"
        )


def tiny() -> None:
    """Near-zero-length paths: chord-length vs a [0, 1] path parameter (stock toppra)."""
    limits = [[-3.0, 3.0]] * 2
    for L in (1e-2, 1e-4, 1e-6, 1e-8, 3e-9):
        W = np.array([[0, 0], [L, 0], [L, L]])
        codes = []
        for label, s in (("chord", _chord(W)), ("[0,1]", np.linspace(0, 1, 3))):
            path = toppra.SplineInterpolator(s, W, bc_type="natural")
            constraints = [
                toppra.constraint.JointVelocityConstraint(limits),
                toppra.constraint.JointAccelerationConstraint(2 * np.array(limits)),
            ]
            algorithm = toppra.algorithm.TOPPRA(constraints, path, solver_wrapper="seidel")
            algorithm.compute_parameterization(0, 0)
            codes.append(f"{label}: {algorithm.problem_data.return_code.name}")
        print(f"  L = {L:g} rad: " + ", ".join(codes))


def gridsize() -> None:
    """Duration and compute against min_gridpoints (auto, 10 dense and 10 sparse motions)."""
    rng = np.random.default_rng(3)
    kinds = {
        "dense": [dense_motion(rng) for _ in range(10)],
        "sparse": [sparse_motion(rng) for _ in range(10)],
    }
    for kind, motions in kinds.items():
        rows = {}
        for n in (100, 200, 400, 800, 3000):
            timed = [timing.time_parametrize(W, LIMITS, min_gridpoints=n) for W in motions]
            rows[n] = (
                sum(m.duration_s for m in timed),
                np.median([1e3 * m.compute_time_s for m in timed]),
            )
        for n, (total, ms) in rows.items():
            print(
                f"  {kind:6s} min_gridpoints {n:4d}: total duration {total / rows[3000][0]:.4f}"
                f" of 3000, median compute {ms:.1f} ms"
            )


def noise() -> None:
    """Dense motions with waypoint noise (e.g. IK jitter): what auto does."""
    rng = np.random.default_rng(4)
    motions = [dense_motion(rng) for _ in range(5)]
    clean = [timing.time_parametrize(W, LIMITS).duration_s for W in motions]
    for sigma in (1e-6, 1e-5, 1e-4, 1e-3):
        timed = [
            timing.time_parametrize(W + rng.normal(0, sigma, W.shape), LIMITS) for W in motions
        ]
        ratio = [m.duration_s / c for m, c in zip(timed, clean, strict=True)]
        print(
            f"  noise {sigma:g} rad: T / T(no noise) {min(ratio):.3f}–{max(ratio):.3f}, "
            f"methods {sorted({m.method for m in timed})}, "
            f"deviation ≤ {max(m.max_deviation_rad for m in timed):.1e} rad"
        )


EXPERIMENTS = {
    f.__name__: f
    for f in (bc, parametrizer, autogrid, junction, safety, gridsize, densify, tiny, noise)
}


def main() -> None:
    """Run the named experiments (all by default)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("names", nargs="*", choices=[*EXPERIMENTS, []], default=[])
    names = parser.parse_args().names or list(EXPERIMENTS)
    for name in names:
        print(f"\n## {name}: {EXPERIMENTS[name].__doc__}")
        EXPERIMENTS[name]()


if __name__ == "__main__":
    main()
