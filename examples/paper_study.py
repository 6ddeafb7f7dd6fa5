"""A tiny version of the paper's statistical study: repeated seeded MACO runs per group count.

The paper (Section 7.1, Figures 3-5) runs its ant colony 1000 times for g = 1, 2 and 3 groups on
its 15 targets. This runs a few short runs per group count on two local processes, with the
library's own pieces (``swarmplan.study``: run specs, an executor, the summary and the
convergence figure), and compares them with the exact optimum (Held-Karp). The full, resumable
study is ``swarmplan study scenes/paper.toml --runs 1000 --groups 1,2,3 --out DIR``.

Run (about 12 s of CPU on a busy 2-core machine)::

    python examples/paper_study.py [--runs N] [--iterations N] [--out DIR]

It prints the mean and best length per group count and writes the convergence figure to DIR
(default: a new temporary folder).
"""

from __future__ import annotations

import argparse
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "paper.toml"


def main() -> None:
    """Run the study on two processes, print its summary and write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per group count (5)")
    parser.add_argument("--iterations", type=int, default=200, help="iterations per run (200)")
    parser.add_argument("--out", type=Path, help="output folder (default: a temporary one)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="swarmplan-study-"))

    import swarmplan
    from swarmplan.planner.world import tour_problem
    from swarmplan.study import ignore_sigint, plot_convergence, run_study, study_specs, summarise
    from swarmplan.tour import MacoSettings, solve_exact

    scene = swarmplan.load_scene(SCENE)
    problem = tour_problem(scene)  # segment lengths; pairs a cylinder blocks are infinite
    settings = MacoSettings.preset("paper", iterations=args.iterations)
    specs = study_specs(settings, groups=[1, 3], runs=args.runs, base_seed=0)

    records = []
    with ProcessPoolExecutor(max_workers=2, initializer=ignore_sigint) as executor:
        run_study(problem, specs, executor, on_record=records.append)

    optimum = solve_exact(problem).length
    summary = summarise(records, scene.scale, optimum)
    print(f"{len(records)} runs of {args.iterations} iterations; optimum {optimum * 1e3:.1f} mm")
    for g, stats in summary.items():
        print(
            f"g = {g}: mean {stats['mean']:.1f} mm, best {stats['best']:.1f} mm, "
            f"{100 * stats['at_reference_fraction']:.0f} % at the optimum"
        )
    out.mkdir(parents=True, exist_ok=True)
    figure = out / "fig4_convergence.png"
    plot_convergence(records, figure, scene.scale, scene.units, optimum)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main()
