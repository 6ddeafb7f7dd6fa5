"""``swarmplan view PLAN_JSON [--html FILE] [--zmq-url URL] [--fps F] [--max-frames N] [--speed]``.

Replays a saved plan in meshcat: the scene (reloaded from the plan's ``scene_file``), the
numbered targets, the tour, and every motion as one animation to replay and scrub in the
browser's *Animations* panel. The viewer URL is printed on stdout. A timed plan (its
``trajectory.csv`` next to plan.json) plays in real time, or at ``--speed`` times it, and its
cycle time is printed; an older plan plays one waypoint per keyframe.

Without ``--zmq-url`` a meshcat server is started on 127.0.0.1; it keeps serving until Ctrl+C,
unless ``--html`` or ``--no-wait`` is given (then the command writes what it was asked to and
exits, ending its server). With ``--zmq-url`` the scene is sent to that server and the command
exits at once (the server keeps it).
"""

from __future__ import annotations

import argparse
import sys

from swarmplan.commands.common import (
    finite_float,
    require_positive,
    serve_until_interrupt,
    size_arg,
)
from swarmplan.scene.limits import VIEW_FRAMES


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``view`` sub-command."""
    p = sub.add_parser(
        "view",
        help="replay a saved plan in meshcat",
        description="Show a plan.json in meshcat: robot, obstacles, numbered targets, the tour "
        "and the whole motion as an animation (replay and scrub it in the Animations panel).",
    )
    p.add_argument("plan", help="plan.json written by `swarmplan plan`")
    p.add_argument("--html", metavar="FILE", help="write a self-contained HTML page and exit")
    p.add_argument(
        "--zmq-url",
        metavar="URL",
        help="send to a running meshcat server (e.g. tcp://127.0.0.1:6000) instead of starting one",
    )
    p.add_argument(
        "--fps",
        type=finite_float("--fps", positive=True),
        default=30.0,
        help="animation keyframes per second (default 30)",
    )
    p.add_argument(
        "--max-frames",
        type=size_arg("--max-frames", VIEW_FRAMES, minimum=2),
        default=900,
        metavar="N",
        help="thin the motion to about N keyframes; target configurations are kept (default 900)",
    )
    p.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="playback speed of a timed plan: 1 is real time, 0.5 half speed (default 1)",
    )
    p.add_argument(
        "--no-wait", action="store_true", help="exit after sending (ends the started server)"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load the plan, draw it, and serve, write or exit."""
    from swarmplan.errors import InputError

    require_positive(args.fps, "--fps")
    if args.max_frames < 2:
        raise InputError(f"expected at least 2, got {args.max_frames}", field="--max-frames")
    require_positive(args.speed, "--speed")
    try:
        from swarmplan import viz
    except ImportError as exc:  # pragma: no cover - meshcat is a core dependency
        raise InputError(f"the viewer needs meshcat: {exc} (pip install meshcat)") from None

    replay = viz.load_plan_replay(args.plan)
    viewer = viz.Viewer.connect(args.zmq_url) if args.zmq_url else viz.Viewer.start()
    with viewer:
        summary = viz.show_plan(
            viewer, replay, fps=args.fps, max_frames=args.max_frames, speed=args.speed
        )
        serving = viewer.server is not None and not (args.html or args.no_wait)
        if serving or args.zmq_url:  # a started server ends with this command: no dead URL
            print(f"meshcat: {viewer.url}", flush=True)
        if summary.cycle_time_s is not None:
            print(f"cycle time {summary.cycle_time_s:.3f} s", flush=True)
        pace = "" if summary.speed is None else f", {summary.speed:g} × real time"
        print(
            f"animation: {summary.frames} keyframes, {summary.duration_s:.1f} s at "
            f"{summary.fps:.4g} fps{pace}",
            file=sys.stderr,
        )
        if args.html:
            path = viz.write_html(viewer, args.html)
            print(f"wrote {path}", flush=True)
        if serving:
            serve_until_interrupt(viewer)
    return 0
