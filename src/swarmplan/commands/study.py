"""``swarmplan study SCENE --runs N --groups 1,3 --out DIR``: the paper's statistical study.

Runs are independent and seeded; each finished run is appended to ``DIR/runs.jsonl`` at once
(one JSON object per line, lengths in the scene unit). Started again with the same settings, the
study skips the runs already in that file, so Ctrl-C loses nothing finished. At the end it writes
``DIR/summary.json``, ``fig3_best_tour.png``, ``fig4_convergence.png`` and
``fig5_histogram.png``. Runs go to local processes (``--workers``, default 2) or, with
``--scheduler ADDRESS``, to a Dask distributed cluster (``pip install 'swarmplan[dask]'``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator
from concurrent.futures import Executor
from contextlib import contextmanager
from pathlib import Path

from swarmplan.commands.common import (
    check_order_sizes,
    json_text,
    print_json,
    require_positive_counts,
    seed_arg,
    size_arg,
)
from swarmplan.commands.progress import StageProgress, add_progress_option
from swarmplan.errors import InputError, Interrupted
from swarmplan.ik.tables import format_table
from swarmplan.io import files, strict_json
from swarmplan.io.worker_pool import spawned_pool
from swarmplan.planner.world import tour_problem
from swarmplan.scene import Scene, load_scene
from swarmplan.scene.limits import STUDY_RUNS, STUDY_WORKERS, check_size
from swarmplan.study import (
    PAPER_RESULTS_MM,
    RunRecord,
    RunSpec,
    ignore_sigint,
    plot_convergence,
    plot_histogram,
    plot_tour,
    run_study,
    study_specs,
    summarise,
)
from swarmplan.study_files import read_config, read_runs
from swarmplan.tour import MAX_EXACT_NODES, MacoSettings, TourProblem, solve_exact
from swarmplan.tour.colony.maco import PRESETS

RUNS_FILE = "runs.jsonl"
CONFIG_FILE = "study.json"
SUMMARY_FILE = "summary.json"
SCHEDULER_TIMEOUT_S = 10.0
"""How long to wait for a Dask scheduler to answer [s]."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``study`` sub-command."""
    p = sub.add_parser(
        "study",
        help="repeated seeded MACO runs: statistics and Figures 3-5",
        description="Run MACO many times per group count, append every finished run to "
        "DIR/runs.jsonl (resumable), then write DIR/summary.json and the figures.",
    )
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument(
        "--runs",
        type=size_arg("--runs", STUDY_RUNS),
        default=1000,
        help="runs per group count (default 1000)",
    )
    p.add_argument("--groups", default="1,3", help="comma-separated group counts (default 1,3)")
    p.add_argument("--preset", choices=PRESETS, default="paper", help="MACO preset (paper)")
    p.add_argument("--iterations", type=int, metavar="N", help="iterations per run")
    p.add_argument("--ants", type=int, metavar="N", help="ants per iteration")
    p.add_argument("--seed", type=seed_arg, default=0, metavar="S", help="base seed (default 0)")
    p.add_argument(
        "--random-params",
        action="store_true",
        help="draw rho ~ U(0,1] and one zeta ~ U[0,1] (beta = 1 - zeta) per run (Section 7.1)",
    )
    p.add_argument(
        "--workers",
        type=size_arg("--workers", STUDY_WORKERS),
        default=2,
        metavar="K",
        help="local processes (2)",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    add_progress_option(p)
    p.set_defaults(func=run)


def _parse_groups(text: str) -> list[int]:
    try:
        groups = sorted({int(part) for part in text.split(",") if part.strip()})
    except ValueError:
        raise InputError(
            f"expected comma-separated integers, got {text!r}", field="--groups"
        ) from None
    if not groups or groups[0] < 1:
        raise InputError(f"expected group counts >= 1, got {text!r}", field="--groups")
    return groups


@contextmanager
def _executor(args: argparse.Namespace) -> Iterator[Executor]:
    """The runs' executor for the block.

    Local spawned workers leave Ctrl-C to this process and are terminated before an exception
    leaves the block; with ``--scheduler``, the Dask cluster's client is closed after it.
    """
    if not args.scheduler:
        with spawned_pool(args.workers, ignore_sigint) as pool:
            yield pool
        return
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError(
            "--scheduler needs Dask: pip install 'swarmplan[dask]' "
            "(or: pip install dask distributed)",
            field="--scheduler",
        ) from None
    try:
        client = Client(args.scheduler, timeout=SCHEDULER_TIMEOUT_S)
    except ValueError as exc:  # an address Dask cannot parse (no protocol, no port, ...)
        raise InputError(
            f"not a Dask scheduler address: {args.scheduler!r} ({exc}); "
            "give one like tcp://host:8786",
            field="--scheduler",
        ) from None
    except OSError as exc:
        raise InputError(
            f"cannot reach the Dask scheduler {args.scheduler!r}: {exc}", field="--scheduler"
        ) from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def run(args: argparse.Namespace) -> int:
    """Run (or resume) the study and write its summary and figures.

    Returns:
        0 (the exit status).

    Raises:
        InputError: Bad options, or an ``--out`` holding a study with other settings (exit 2).
        Interrupted: Ctrl-C, once the finished runs are safe in ``runs.jsonl`` (exit 130).
    """
    groups = _parse_groups(args.groups)
    require_positive_counts(args, ("iterations", "ants"))
    scene = load_scene(args.scene)
    limits = check_order_sizes(args, ("iterations", "ants"), len(scene.targets))
    check_size(groups[-1], limits["groups"], field="--groups")
    settings = MacoSettings.preset(args.preset, iterations=args.iterations, ants=args.ants)
    problem = tour_problem(scene)
    problem.check_feasible()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    _keep_config(out, _config(args, scene, settings))

    runs_path = out / RUNS_FILE
    specs = study_specs(settings, groups, args.runs, args.seed, args.random_params)
    wanted = {spec.key for spec in specs}
    found, dropped = read_runs(runs_path, scene.scale, problem)
    if dropped:
        print(
            f"swarmplan study: dropped {dropped} invalid record{'s' if dropped > 1 else ''} "
            f"of {runs_path} (run again)",
            file=sys.stderr,
        )
    done = {r.key: r for r in found if r.key in wanted}
    pending = [spec for spec in specs if spec.key not in done]
    start = time.perf_counter()
    if pending:
        _run_pending(args, problem, pending, len(specs), done, runs_path, scene.scale)
    elapsed = time.perf_counter() - start

    records = [done[key] for key in sorted(done)]
    optimal = solve_exact(problem).length if problem.n <= MAX_EXACT_NODES else None
    summary = _summary(
        args, scene, problem, settings, records, optimal, runs=len(pending), elapsed=elapsed
    )
    _write_results(out, scene, problem, records, optimal, summary)
    if args.json:
        print_json(summary)
        return 0
    _print_summary(summary)
    print(f"{len(pending)} runs in {elapsed:.1f} s; results in {out}")
    return 0


def _config(args: argparse.Namespace, scene: Scene, settings: MacoSettings) -> dict:
    """The settings that make a study: ``study.json``, which a resumed study must match."""
    return {
        "scene": scene.name,
        "preset": args.preset,
        "settings": settings.to_dict() | {"groups": None},
        "seed": args.seed,
        "random_params": bool(args.random_params),
    }


def _keep_config(out: Path, config: dict) -> None:
    """Save ``config`` as ``out/study.json``, or check it equals the one saved there.

    Raises:
        InputError: ``out`` holds a study with other settings, or a broken ``study.json``
            (exit 2; the message names the settings that differ).
    """
    config_path = out / CONFIG_FILE
    old = read_config(config_path)
    if old is None:
        files.write_text(config_path, json_text(config))
    elif old != config:
        differ = sorted(k for k in config if old.get(k) != config[k])
        raise InputError(
            f"{out} holds a study with other settings ({', '.join(differ)} differ); "
            "use another --out or the same options",
            field="--out",
        )


def _run_pending(
    args: argparse.Namespace,
    problem: TourProblem,
    pending: list[RunSpec],
    total: int,
    done: dict[tuple[int, int], RunRecord],
    runs_path: Path,
    scale: float,
) -> None:
    """Run the ``pending`` specs, appending each record to ``runs_path`` as it finishes.

    Args:
        args: The options (``--workers``, ``--scheduler``, ``--progress``).
        problem: The tour problem every run solves.
        pending: The runs still to do.
        total: Runs in the whole study (for the progress bar).
        done: The finished runs by key; each new record is added to it.
        runs_path: ``runs.jsonl``, appended to.
        scale: Metres per scene unit (the file holds lengths in the scene unit).

    Raises:
        Interrupted: On Ctrl-C, once the workers are stopped; ``done`` and the file keep every
            finished run.
    """
    progress = StageProgress("swarmplan study", lines=args.progress)
    try:
        with _executor(args) as executor, runs_path.open("a", encoding="utf-8") as handle:
            progress.start("study", total)
            progress.step("study", len(done), total)

            def on_record(record: RunRecord) -> None:
                handle.write(strict_json.dumps(record.to_json(scale)) + "\n")
                handle.flush()
                done[record.key] = record
                progress.step("study", len(done), total)

            run_study(problem, pending, executor, on_record)
    except KeyboardInterrupt:
        progress.close()
        raise Interrupted(
            f"kept {len(done)} finished runs in {runs_path}; run the same command again to resume"
        ) from None
    progress.done("study")
    progress.close()


def _summary(
    args: argparse.Namespace,
    scene: Scene,
    problem: TourProblem,
    settings: MacoSettings,
    records: list[RunRecord],
    optimal: float | None,
    *,
    runs: int,
    elapsed: float,
) -> dict:
    """The ``summary.json`` document (lengths in the scene unit).

    ``records`` are every finished run (earlier sessions' too), ``optimal`` the exact optimum [m]
    when the scene is small enough for it, ``runs`` and ``elapsed`` [s] this session's runs and
    their wall time.
    """
    scale = scene.scale
    paper = PAPER_RESULTS_MM if scene.name == "paper" and scene.units == "mm" else None
    return {
        "scene": scene.name,
        "unit": scene.units,
        "targets": problem.n,
        "blocked_pairs": len(problem.blocked),
        "closed": problem.closed,
        "preset": args.preset,
        "iterations": settings.iterations,
        "ants": settings.ants,
        "random_params": bool(args.random_params),
        "seed": args.seed,
        "optimal_length": optimal / scale if optimal is not None else None,
        "runs_this_session": runs,
        "wall_time_s_this_session": elapsed,
        "groups": summarise(records, scale, optimal, paper),
    }


def _write_results(
    out: Path,
    scene: Scene,
    problem: TourProblem,
    records: list[RunRecord],
    optimal: float | None,
    summary: dict,
) -> None:
    """Write Figures 3-5 and then ``summary.json`` to ``out``, as one set.

    ``summary.json`` is written last: its presence means a complete set. ``optimal`` is the exact
    optimum [m] (``None`` beyond the exact solver), drawn as the reference line.
    """
    scale, unit = scene.scale, scene.units
    best = min(records, key=lambda r: r.length)
    title = f"best tour: {best.length / scale:.4f} {unit} (g = {best.groups}, seed {best.seed})"
    with files.OutputSet() as outputs:
        outputs.add(
            out / "fig4_convergence.png",
            lambda tmp: plot_convergence(records, tmp, scale, unit, optimal),
        )
        outputs.add(
            out / "fig5_histogram.png",
            lambda tmp: plot_histogram(records, tmp, scale, unit, optimal),
        )
        outputs.add(
            out / "fig3_best_tour.png",
            lambda tmp: plot_tour(
                scene.targets, scene.obstacles, best.order, problem.closed, tmp, scale, unit, title
            ),
        )
        outputs.add_text(out / SUMMARY_FILE, json_text(summary))


def _print_summary(summary: dict) -> None:
    """Print the per-group statistics as a table, then the exact optimum when known."""
    unit = summary["unit"]
    headers = ["g", "runs", f"mean ({unit})", "std", "best", "median", "worst", "at ref", "paper"]
    rows = [
        [
            g,
            s["runs"],
            f"{s['mean']:.4f}",
            f"{s['std']:.4f}",
            f"{s['best']:.4f}",
            f"{s['median']:.4f}",
            f"{s['worst']:.4f}",
            f"{100 * s['at_reference_fraction']:.1f} %",
            f"{s['paper']:.4f}" if "paper" in s else "-",
        ]
        for g, s in summary["groups"].items()
    ]
    print(format_table(headers, rows))
    if summary["optimal_length"] is not None:
        print(f"optimum (exact): {summary['optimal_length']:.4f} {unit}")
