"""``swarmplan view PLAN_JSON [--html FILE] [--zmq-url URL] [--fps F] [--max-frames N]``.

Replays a saved plan in meshcat: the scene (reloaded from the plan's ``scene_file``), the
numbered targets, the tour, and every motion as one animation to replay and scrub in the
browser's *Animations* panel. The viewer URL is printed on stdout.

Without ``--zmq-url`` a meshcat server is started on 127.0.0.1; it keeps serving until Ctrl+C,
unless ``--html`` or ``--no-wait`` is given (then the command writes what it was asked to and
exits, ending its server). With ``--zmq-url`` the scene is sent to that server and the command
exits at once (the server keeps it).
"""

from __future__ import annotations

import argparse
import sys

from swarmplan.commands.common import finite_float, size_arg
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
        "--no-wait", action="store_true", help="exit after sending (ends the started server)"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load the plan, draw it, and serve, write or exit."""
    from swarmplan.errors import InputError

    try:
        from swarmplan import viz
    except ImportError as exc:  # pragma: no cover - meshcat is a core dependency
        raise InputError(f"the viewer needs meshcat: {exc} (pip install meshcat)") from None

    replay = viz.load_plan_replay(args.plan)
    viewer = viz.Viewer.connect(args.zmq_url) if args.zmq_url else viz.Viewer.start()
    with viewer:
        summary = viz.show_plan(viewer, replay, fps=args.fps, max_frames=args.max_frames)
        serving = viewer.server is not None and not (args.html or args.no_wait)
        if serving or args.zmq_url:  # a started server ends with this command: no dead URL
            print(f"meshcat: {viewer.url}", flush=True)
        print(
            f"animation: {summary.frames} keyframes, {summary.duration_s:.1f} s at "
            f"{summary.fps:g} fps",
            file=sys.stderr,
        )
        if args.html:
            path = viz.write_html(viewer, args.html)
            print(f"wrote {path}", flush=True)
        if serving:
            print("serving the viewer; press Ctrl+C to stop", file=sys.stderr, flush=True)
            viewer.wait_for_interrupt()
    return 0
