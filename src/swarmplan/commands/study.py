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
import json
import stat
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path
from typing import Any

from swarmplan.commands.common import seed_arg, size_arg
from swarmplan.commands.progress import StageProgress, add_progress_option
from swarmplan.errors import InputError, Interrupted
from swarmplan.ik.tables import format_table
from swarmplan.io import files, strict_json
from swarmplan.planner.setup import tour_problem
from swarmplan.scene import load_scene
from swarmplan.scene.limits import STUDY_RUNS, STUDY_WORKERS, check_size, order_limits
from swarmplan.study import (
    PAPER_RESULTS_MM,
    RunRecord,
    ignore_sigint,
    plot_convergence,
    plot_histogram,
    plot_tour,
    run_study,
    study_specs,
    summarise,
)
from swarmplan.tour import MAX_EXACT_NODES, MacoSettings, solve_exact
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


def _read_runs(path: Path, scale: float, n_targets: int, first: int) -> tuple[list[RunRecord], int]:
    """Records already in ``runs.jsonl``, and how many lines were dropped.

    A line that is not UTF-8, not JSON, or not a valid run of this study (a torn last line,
    an empty history, an order that is not a tour of the scene's targets) is dropped, and
    its run is done again; the file is then rewritten without it (atomically), so that
    appending keeps it valid JSON lines. A run recorded twice keeps its first record.
    """
    if not path.exists():
        return [], 0
    if not stat.S_ISREG(path.stat().st_mode):
        raise InputError("is not a regular file; use another --out", file=str(path))
    records: dict[tuple[int, int], RunRecord] = {}
    bad = 0
    for raw in path.read_bytes().split(b"\n"):
        if not raw.strip():
            continue
        try:
            record = RunRecord.from_json(json.loads(raw.decode("utf-8")), scale, n_targets, first)
        except (ValueError, KeyError, TypeError, RecursionError):  # UnicodeDecodeError too
            bad += 1
            continue
        records.setdefault(record.key, record)
    if bad:
        files.write_text(
            path, "".join(strict_json.dumps(r.to_json(scale)) + "\n" for r in records.values())
        )
    return list(records.values()), bad


def _read_config(path: Path) -> dict | None:
    """The saved ``study.json``, ``None`` when absent; a broken one is one line (exit 2)."""
    if not path.exists():
        return None
    fix = "delete the folder or use another --out"
    try:
        config = json.loads(path.read_bytes().decode("utf-8"))
    except (ValueError, RecursionError):
        raise InputError(
            f"not a study's settings (unreadable JSON); {fix}", file=str(path)
        ) from None
    if not isinstance(config, dict):
        raise InputError(f"not a study's settings (not a JSON object); {fix}", file=str(path))
    return config


def _executor(args: argparse.Namespace) -> tuple[Executor, Any]:
    if args.scheduler:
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
        except OSError as exc:
            raise InputError(
                f"cannot reach the Dask scheduler {args.scheduler!r}: {exc}", field="--scheduler"
            ) from None
        return client.get_executor(), client
    return ProcessPoolExecutor(max_workers=args.workers, initializer=ignore_sigint), None


def run(args: argparse.Namespace) -> int:
    """Run (or resume) the study and write its summary and figures."""
    groups = _parse_groups(args.groups)
    for name in ("iterations", "ants"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise InputError(f"expected a positive integer, got {value}", field=f"--{name}")
    scene = load_scene(args.scene)
    limits = order_limits(len(scene.targets))
    for name in ("iterations", "ants"):
        if getattr(args, name) is not None:
            check_size(getattr(args, name), limits[name], field=f"--{name}")
    check_size(groups[-1], limits["groups"], field="--groups")
    scale, unit = scene.scale, scene.units
    settings = MacoSettings.preset(args.preset, iterations=args.iterations, ants=args.ants)
    problem = tour_problem(scene)
    problem.check_feasible()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    config = {
        "scene": scene.name,
        "preset": args.preset,
        "settings": settings.to_dict() | {"groups": None},
        "seed": args.seed,
        "random_params": bool(args.random_params),
    }
    config_path = out / CONFIG_FILE
    old = _read_config(config_path)
    if old is not None:
        if old != config:
            differ = sorted(k for k in config if old.get(k) != config[k])
            raise InputError(
                f"{out} holds a study with other settings ({', '.join(differ)} differ); "
                "use another --out or the same options",
                field="--out",
            )
    else:
        files.write_text(config_path, strict_json.dumps(config, indent=2) + "\n")

    runs_path = out / RUNS_FILE
    specs = study_specs(settings, groups, args.runs, args.seed, args.random_params)
    wanted = {spec.key for spec in specs}
    found, _ = _read_runs(runs_path, scale, problem.n, problem.first)
    done = {r.key: r for r in found if r.key in wanted}
    pending = [spec for spec in specs if spec.key not in done]

    start = time.perf_counter()
    if pending:
        executor, client = _executor(args)
        progress = StageProgress("swarmplan study", lines=args.progress)
        progress.start("study", len(specs))
        progress.step("study", len(done), len(specs))
        try:
            with runs_path.open("a", encoding="utf-8") as handle:

                def on_record(record: RunRecord) -> None:
                    handle.write(strict_json.dumps(record.to_json(scale)) + "\n")
                    handle.flush()
                    done[record.key] = record
                    progress.step("study", len(done), len(specs))

                run_study(problem, pending, executor, on_record)
        except KeyboardInterrupt:
            progress.close()
            executor.shutdown(wait=False, cancel_futures=True)
            if client is not None:
                client.close()
            raise Interrupted(
                f"kept {len(done)} finished runs in {runs_path}; run the same command again "
                "to resume"
            ) from None
        progress.done("study")
        progress.close()
        executor.shutdown(wait=True)
        if client is not None:
            client.close()
    elapsed = time.perf_counter() - start

    records = [done[key] for key in sorted(done)]
    optimal = solve_exact(problem).length if problem.n <= MAX_EXACT_NODES else None
    paper = PAPER_RESULTS_MM if scene.name == "paper" and unit == "mm" else None
    per_group = summarise(records, scale, optimal, paper)
    summary = {
        "scene": scene.name,
        "unit": unit,
        "targets": problem.n,
        "blocked_pairs": len(problem.blocked),
        "closed": problem.closed,
        "preset": args.preset,
        "iterations": settings.iterations,
        "ants": settings.ants,
        "random_params": bool(args.random_params),
        "seed": args.seed,
        "optimal_length": optimal / scale if optimal is not None else None,
        "runs_this_session": len(pending),
        "wall_time_s_this_session": elapsed,
        "groups": per_group,
    }
    best = min(records, key=lambda r: r.length)
    title = f"best tour: {best.length / scale:.4f} {unit} (g = {best.groups}, seed {best.seed})"
    with files.OutputSet() as outputs:  # summary.json last: its presence means a complete set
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
                scene.targets,
                scene.obstacles,
                best.order,
                problem.closed,
                tmp,
                scale,
                unit,
                title,
            ),
        )
        outputs.add_text(out / SUMMARY_FILE, strict_json.dumps(summary, indent=2) + "\n")
    if args.json:
        print(strict_json.dumps(summary, indent=2))
        return 0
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
        for g, s in per_group.items()
    ]
    print(format_table(headers, rows))
    if optimal is not None:
        print(f"optimum (exact): {optimal / scale:.4f} {unit}")
    print(f"{len(pending)} runs in {elapsed:.1f} s; results in {out}")
    return 0
