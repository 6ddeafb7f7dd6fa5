"""Benchmark and measure the tour solvers.

    .venv/bin/python scripts/bench_order.py                # speed (about a minute)
    .venv/bin/python scripts/bench_order.py --reliability  # tuned preset, 100 seeds per scene
    .venv/bin/python scripts/bench_order.py --reliability --candidates  # forced candidate path
    .venv/bin/python scripts/bench_order.py --variants     # MACO interpretations, paper scene
    .venv/bin/python scripts/bench_order.py --best-known   # long runs for the harder scenes
    .venv/bin/python scripts/bench_order.py --study        # 1000-run 200-iteration study, g=1,3

Speed is printed next to a baseline measured in the same run: the vectorised MACO against the
same paper-preset ACS written with a Python loop over ants, the exact solver against 2-opt, the
tuned MACO against 2-opt from nearest neighbour.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from swarmplan.planner.world import tour_problem
from swarmplan.scene import load_scene
from swarmplan.tour import MacoSettings, TourProblem, solve_exact, solve_maco, solve_two_opt

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
BEST_KNOWN_M = {  # best of many long runs (scripts/bench_order.py --best-known)
    "pillars24": 2.8309229594098837,
    "forest30": 2.911932240396004,
}


def load(name: str) -> TourProblem:
    return tour_problem(load_scene(SCENES / f"{name}.toml"))


def timed(fn, repeat: int) -> tuple[float, object]:
    best = np.inf
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def loop_over_ants_acs(problem: TourProblem, iterations: int, ants: int, seed: int) -> float:
    """Reference: the paper-preset ACS (g = 1) with a Python loop over ants and steps."""
    rng = np.random.default_rng(seed)
    d = problem.lengths
    n = problem.n
    finite = problem.finite
    eta = np.where(finite, 1.0 / np.where(finite, d, 1.0), 0.0)
    tau = np.full((n, n), 1.0 / 2.0)
    best = np.inf
    for _ in range(iterations):
        zeta = rng.random()
        w_all = tau**zeta * eta ** (1 - zeta) * finite
        it_best, it_order = np.inf, None
        for _ant in range(ants):
            order = [problem.first]
            free = np.ones(n, bool)
            free[problem.first] = False
            for _step in range(n - 1):
                w = w_all[order[-1]] * free
                total = w.sum()
                nxt = (
                    int(np.argmax(np.cumsum(w) > rng.random() * total))
                    if total > 0
                    else int(np.argmax(free))
                )
                order.append(nxt)
                free[nxt] = False
            length = problem.tour_length(order)
            if length < it_best:
                it_best, it_order = length, order
        best = min(best, it_best)
        tau *= 0.6
        if it_order is not None and np.isfinite(it_best):
            for a, b in zip(it_order, it_order[1:] + it_order[:1], strict=True):
                tau[a, b] += 0.4 / it_best
                tau[b, a] = tau[a, b]
    return best


def speed() -> None:
    paper = load("paper")
    print("== paper scene (15 targets, 18 blocked pairs) ==")
    base_iters = 20
    t_loop, _ = timed(lambda: loop_over_ants_acs(paper, base_iters, 120, 0), 1)
    t_loop_200 = t_loop * 200 / base_iters
    print(
        f"baseline: loop-over-ants ACS, 120 ants, 200 iterations: {t_loop_200:.3f} s "
        f"(extrapolated from {base_iters})"
    )
    for g in (1, 2, 3):
        s = MacoSettings.preset("paper", groups=g, iterations=200)
        t, _ = timed(lambda s=s: solve_maco(paper, s, seed=1), 5)
        print(
            f"MACO paper preset g={g}, 200 iterations: {t:.3f} s per run "
            f"({t_loop_200 / t:.1f}x faster than the loop)"
        )
    t, r = timed(lambda: solve_maco(paper, MacoSettings.preset("tuned"), seed=1), 5)
    print(
        f"MACO tuned preset: {t:.3f} s per run ({r.iterations} iterations, patience stop), "
        f"length {r.length * 1e3:.4f} mm"
    )
    t_2opt, r2 = timed(lambda: solve_two_opt(paper), 20)
    t_exact, rx = timed(lambda: solve_exact(paper), 5)
    print(
        f"exact (Held-Karp), 15 targets: {t_exact * 1e3:.1f} ms, optimum "
        f"{rx.length * 1e3:.4f} mm; 2-opt: {t_2opt * 1e3:.2f} ms, {r2.length * 1e3:.4f} mm "
        f"(exact/2-opt time {t_exact / t_2opt:.0f}x)"
    )
    rng = np.random.default_rng(0)
    for n in (16, 18):
        p = TourProblem.from_points(rng.random((n, 2)))
        t, _ = timed(lambda p=p: solve_exact(p), 2)
        print(f"exact, {n} random targets: {t:.3f} s")
    print("\n== random instances (uniform in the unit square) ==")
    print(
        f"{'n':>4} {'2-opt L':>10} {'2-opt s':>8} {'tuned L':>10} {'tuned s':>8} "
        f"{'L ratio':>8} {'t ratio':>8}"
    )
    for n in (50, 100):
        for seed in (0, 1):
            p = TourProblem.from_points(np.random.default_rng(100 + seed).random((n, 2)))
            t2, a = timed(lambda p=p: solve_two_opt(p), 3)
            tm, b = timed(lambda p=p: solve_maco(p, MacoSettings.preset("tuned"), seed=0), 1)
            print(
                f"{n:>4} {a.length:>10.4f} {t2:>8.3f} {b.length:>10.4f} {tm:>8.2f} "
                f"{b.length / a.length:>8.4f} {tm / t2:>8.0f}"
            )


def _tuned_run(args: tuple[str, int, bool]) -> tuple[str, int, float, int, int, float]:
    name, seed, candidates = args
    p = PROBLEMS[name]
    s = MacoSettings.preset("tuned")
    if candidates:  # the candidate-list path even below the preset's candidates_min_n
        s = replace(s, candidates_min_n=0)
    r = solve_maco(p, s, seed=seed)
    return name, seed, r.length, r.best_iteration, r.iterations, r.time_s


PROBLEMS: dict[str, TourProblem] = {}


def _init(names: list[str]) -> None:
    for name in names:
        PROBLEMS[name] = load(name)


def reliability(runs: int, workers: int, candidates: bool = False) -> None:
    names = ["paper", "pillars24", "forest30"]
    reference = {"paper": solve_exact(load("paper")).length, **BEST_KNOWN_M}
    jobs = [(name, seed, candidates) for name in names for seed in range(runs)]
    with ProcessPoolExecutor(workers, initializer=_init, initargs=(names,)) as ex:
        results = list(ex.map(_tuned_run, jobs, chunksize=4))
    path = "candidate-list path (forced)" if candidates else "the path it picks by size"
    print(f"tuned preset, {path}, {runs} seeded runs per scene (at most 200 iterations)")
    for name in names:
        rs = [r for r in results if r[0] == name]
        lengths = np.array([r[2] for r in rs])
        ref = reference[name]
        kind = "exact optimum" if name == "paper" else "best known"
        at_ref = np.mean(lengths <= ref * (1 + 1e-9))
        print(
            f"{name:10s} {kind} {ref * 1e3:.4f} mm: at it {at_ref:.0%}"
            f", within 0.5 % {np.mean(lengths <= ref * 1.005):.0%}, worst "
            f"{lengths.max() * 1e3:.4f} mm, mean best iteration "
            f"{np.mean([r[3] for r in rs]):.1f} (max {max(r[3] for r in rs)}), mean iterations "
            f"{np.mean([r[4] for r in rs]):.0f}, mean time {np.mean([r[5] for r in rs]):.3f} s"
        )


def _variant_run(args):
    g, kw, seed, iterations = args
    s = MacoSettings.preset("paper", groups=g, iterations=iterations, **kw)
    return solve_maco(PROBLEMS["paper"], s, seed=seed).length


VARIANTS = {
    "default (shared, geometric, swap)": {},
    "arithmetic merge": {"merge": "arithmetic"},
    "exchange adopt": {"exchange": "adopt"},
    "no exchange": {"exchange": "none"},
    "per-group pheromone": {"pheromone": "per_group"},
    "deposit ants (Eq. 14 sum)": {"deposit": "ants"},
}


def variants(runs: int, iterations: int, workers: int) -> None:
    optimum = solve_exact(load("paper")).length
    print(
        f"paper scene, paper preset, {runs} runs x {iterations} iterations; optimum "
        f"{optimum * 1e3:.4f} mm; mean / median / best / at optimum"
    )
    with ProcessPoolExecutor(workers, initializer=_init, initargs=(["paper"],)) as ex:
        for g in (1, 2, 3):
            for label, kw in VARIANTS.items():
                if g == 1 and kw:
                    continue  # g = 1 is plain ACS: the group options do nothing
                lengths = (
                    np.array(
                        list(ex.map(_variant_run, [(g, kw, s, iterations) for s in range(runs)]))
                    )
                    * 1e3
                )
                print(
                    f"g={g} {label:34s} {lengths.mean():9.2f} {np.median(lengths):9.2f} "
                    f"{lengths.min():9.2f} {np.mean(lengths <= optimum * 1e3 * (1 + 1e-9)):6.0%}"
                )


def _long_run(args):
    name, seed = args
    s = replace(MacoSettings.preset("tuned"), iterations=1000, patience=None)
    return solve_maco(PROBLEMS[name], s, seed=seed).length


def best_known(workers: int) -> None:
    names = ["pillars24", "forest30"]
    with ProcessPoolExecutor(workers, initializer=_init, initargs=(names,)) as ex:
        for name in names:
            lengths = list(ex.map(_long_run, [(name, 1000 + s) for s in range(16)]))
            p = load(name)
            t2 = solve_two_opt(p).length
            print(
                f"{name}: best of 16 tuned runs x 1000 iterations {min(lengths):.16g} m "
                f"({sum(np.isclose(lengths, min(lengths), rtol=1e-9))}/16 reach it); "
                f"2-opt from nearest neighbour {t2:.6f} m"
            )


def study(workers: int) -> None:
    out = Path(tempfile.mkdtemp(prefix="swarmplan-study-"))
    cmd = [
        sys.executable,
        "-m",
        "swarmplan.cli",
        "study",
        str(SCENES / "paper.toml"),
        "--runs",
        "1000",
        "--groups",
        "1,3",
        "--iterations",
        "200",
        "--workers",
        str(workers),
        "--out",
        str(out),
    ]
    print(" ".join(cmd))
    t = time.perf_counter()
    subprocess.run(cmd, check=True)
    print(
        f"1000-run 200-iteration study, g = 1 and 3, {workers} workers: "
        f"{time.perf_counter() - t:.1f} s wall ({out})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reliability", action="store_true")
    ap.add_argument("--variants", action="store_true")
    ap.add_argument("--best-known", action="store_true")
    ap.add_argument("--study", action="store_true")
    ap.add_argument("--candidates", action="store_true", help="--reliability on candidate lists")
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--iterations", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args()
    if args.reliability:
        reliability(args.runs, args.workers, args.candidates)
    elif args.variants:
        variants(args.runs, args.iterations, args.workers)
    elif args.best_known:
        best_known(args.workers)
    elif args.study:
        study(args.workers)
    else:
        speed()


if __name__ == "__main__":
    main()
