"""``swarmplan plan SCENE``: order, solve, track and check a whole task; write and show the plan.

Exit status: 0 when every target is reached and every motion is clear; 1 with a one-line reason
when the plan is not (a blocked tour, an unreachable target, a configuration or motion that does
not keep ``link_margin``); 2 on bad input. The outputs are written in every case, so a failed
plan can be inspected (``plan.json`` has ``"ok": false`` and its ``problems``).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from swarmplan.commands.common import (
    available_cores,
    default_out_dir,
    finite_float,
    require_positive,
    seed_arg,
    serve_until_interrupt,
    size_arg,
)
from swarmplan.commands.progress import StageProgress, add_progress_option
from swarmplan.errors import InfeasibleError, InputError
from swarmplan.scene.limits import STUDY_WORKERS

if TYPE_CHECKING:
    from swarmplan.planner import Plan, Progress
    from swarmplan.scene import Scene
    from swarmplan.viz import LiveProgress, Viewer

PARALLEL_MIN_TARGETS = 24
"""Keep equal to :data:`swarmplan.planner.configurations.parallel.PARALLEL_MIN_TARGETS`
(a test checks)."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``plan`` sub-command."""
    p = sub.add_parser(
        "plan",
        help="plan a scene end to end and write the plan",
        description="Order the targets (MACO), solve IK in tour order (QPSO), track every "
        "motion and check it with the whole arm; write plan.json, joints.csv, positions.csv "
        "and convergence plots to --out.",
    )
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument(
        "--out",
        metavar="DIR",
        help="output folder (default: out/<scene name>, the name reduced to letters, digits, "
        "'.', '_' and '-')",
    )
    p.add_argument(
        "--seed", type=seed_arg, default=0, help="seed of the stochastic stages (default 0)"
    )
    p.add_argument(
        "--link-margin",
        type=finite_float("--link-margin", minimum=0.0),
        metavar="L",
        help="override the scene's [collision] link_margin (scene unit)",
    )
    p.add_argument("--viz", action="store_true", help="show the plan in meshcat")
    p.add_argument(
        "--viz-live",
        action="store_true",
        help="also stream progress to meshcat while solving (implies --viz)",
    )
    p.add_argument("--zmq-url", metavar="URL", help="use a running meshcat server")
    p.add_argument("--html", metavar="FILE", help="write a self-contained HTML page of the plan")
    p.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="viewer playback speed: 1 is real time, 0.5 half speed (default 1)",
    )
    p.add_argument(
        "--no-wait",
        action="store_true",
        help="with --viz: exit after sending instead of serving until Ctrl+C",
    )
    p.add_argument("--json", action="store_true", help="print plan.json on stdout")
    p.add_argument(
        "--workers",
        type=size_arg("--workers", STUDY_WORKERS),
        metavar="K",
        help="processes for the per-target work (default: the cores this process may use; "
        f"used from {PARALLEL_MIN_TARGETS} targets on; the plan is the same for any K)",
    )
    add_progress_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan, write, report, show.

    Returns:
        0 (the exit status): every target reached, every motion clear.

    Raises:
        InputError: Bad options or an output folder that cannot be written (exit 2).
        InfeasibleError: A start that is not clear (before the work), or a plan that is not
            complete (after its outputs are written; exit 1).
    """
    from swarmplan.planner import plan as make_plan
    from swarmplan.planner import write_plan
    from swarmplan.scene import load_scene

    if args.no_wait and not (args.viz or args.viz_live):
        raise InputError("--no-wait only applies with --viz or --viz-live", field="--no-wait")
    scene = load_scene(args.scene)
    out = _writable_out_dir(args, scene)
    require_positive(args.speed, "--speed")
    if args.link_margin is not None:
        collision = replace(scene.collision, link_margin=args.link_margin * scene.scale)
        scene = replace(scene, collision=collision)
    _check_start(scene)
    viewer, live = _open_viewer(args, scene)
    # A bar per stage on a terminal; plain lines in a log only with --progress (exit 1 and 2
    # print one stderr line, so a log stays clean by default).
    bars = StageProgress("swarmplan plan", lines=args.progress)
    try:
        with bars:
            workers = args.workers or available_cores()
            progress = _progress(bars, live)
            result = make_plan(scene, seed=args.seed, progress=progress, workers=workers)
        paths = write_plan(result, out)
        _report(args, result, paths)
        if live is not None:
            live.flush()
        if viewer is not None or args.html:
            _show_plan(args, result, viewer)
    finally:
        if viewer is not None:
            viewer.close()
    if not result.ok:
        more = (
            f" (+{len(result.problems) - 1} more, see {paths['plan']})"
            if len(result.problems) > 1
            else ""
        )
        raise InfeasibleError(f"{scene.path}: {result.problems[0]}{more}")
    return 0


def _writable_out_dir(args: argparse.Namespace, scene: Scene) -> Path:
    """``--out`` (default :func:`default_out_dir`), created and proven writable before the work.

    Raises:
        InputError: The folder cannot be created or written to (exit 2).
    """
    out = Path(args.out) if args.out else default_out_dir(scene)
    try:
        out.mkdir(parents=True, exist_ok=True)
        # a new file of a fresh name (O_EXCL: never through a link planted in the folder)
        fd, probe = tempfile.mkstemp(prefix=".write_test.", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(
            f"cannot write the output folder {out}: {exc.strerror}", field="--out"
        ) from None
    return out


def _check_start(scene: Scene) -> None:
    """Refuse a start configuration that is not clear, before the work (not blamed on a target).

    Raises:
        InfeasibleError: The start's problem, prefixed with the scene file (exit 1).
    """
    from swarmplan.planner.report.problems import start_problem
    from swarmplan.planner.world import arm_checker

    problem = start_problem(scene, arm_checker(scene))
    if problem is not None:
        raise InfeasibleError(f"{scene.path}: {problem}")


def _open_viewer(
    args: argparse.Namespace, scene: Scene
) -> tuple[Viewer | None, LiveProgress | None]:
    """The meshcat viewer that ``--viz``, ``--viz-live`` or ``--zmq-url`` asks for, and live view.

    Prints the viewer's URL (on stderr with ``--json``, so stdout stays parseable) and draws the
    scene in it.

    Returns:
        ``(viewer, live)``: ``None`` each when not asked for (``live`` only with ``--viz-live``).
    """
    if not (args.viz or args.viz_live or args.zmq_url):
        return None, None
    from swarmplan import viz

    viewer = viz.Viewer.connect(args.zmq_url) if args.zmq_url else viz.Viewer.start()
    print(f"meshcat: {viewer.url}", file=sys.stderr if args.json else sys.stdout, flush=True)
    viz.show_scene(viewer, scene)
    live = viz.LiveProgress(viewer, scene) if args.viz_live else None
    return viewer, live


def _progress(bars: StageProgress, live: LiveProgress | None) -> Progress:
    """The planner's progress callback: the bars, and the tours and swarms to a live viewer."""

    def progress(stage: str, info: dict) -> None:
        bars(stage, info)
        if live is not None and "order" in info:
            live.tour(info["order"])
        if live is not None and "configurations" in info:
            live.swarm_configurations(info["configurations"])

    return progress


def _report(args: argparse.Namespace, result: Plan, paths: dict[str, Path]) -> None:
    """Print ``plan.json`` as written (``--json``) or the plan's summary."""
    from swarmplan.planner.report.summary import summary

    if args.json:
        sys.stdout.write(paths["plan"].read_text(encoding="utf-8"))
    else:
        print(summary(result, paths))


def _show_plan(args: argparse.Namespace, result: Plan, viewer: Viewer | None) -> None:
    """Play the plan in ``viewer`` (a new one when only ``--html`` asks), write ``--html``, serve.

    With ``--viz`` or ``--viz-live`` and a server of its own, the viewer is served until Ctrl+C
    (unless ``--no-wait``). The viewer is closed on the way out.
    """
    from swarmplan import viz

    replay = viz.PlanReplay.from_plan(result)
    shown = viewer if viewer is not None else viz.Viewer.start()
    with shown:
        viz.show_plan(shown, replay, speed=args.speed)
        if args.html:
            written = viz.write_html(shown, args.html)
            if not args.json:  # stdout: stderr holds one line when the plan fails
                print(f"wrote {written}")
        if shown.server is not None and (args.viz or args.viz_live) and not args.no_wait:
            serve_until_interrupt(shown)
