"""``swarmplan plan SCENE``: order, solve, track and check a whole task; write and show the plan.

Exit status: 0 when every target is reached and every motion is clear; 1 with a one-line reason
when the plan is not (a blocked tour, an unreachable target, a configuration or motion that does
not keep ``link_margin``); 2 on bad input. The outputs are written in every case, so a failed
plan can be inspected (``plan.json`` has ``"ok": false`` and its ``problems``).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from swarmplan.collision_settings import CollisionSettings
from swarmplan.commands.common import format_table
from swarmplan.errors import InfeasibleError, InputError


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
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<scene name>)")
    p.add_argument("--seed", type=int, default=0, help="seed of the stochastic stages")
    p.add_argument(
        "--link-margin",
        type=float,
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
        "--no-wait",
        action="store_true",
        help="with --viz: exit after sending instead of serving until Ctrl+C",
    )
    p.add_argument("--json", action="store_true", help="print plan.json on stdout")
    p.set_defaults(func=run)


def _summary(plan, paths) -> str:
    scene = plan.scene
    u, unit = scene.to_unit, scene.units
    lines = [f"scene {scene.name!r}: {len(plan.order)} targets, robot {scene.robot.source}"]
    tour = f"tour ({plan.tour.solver}): {u(plan.tour.length):.4f} {unit}"
    if plan.optimal_length is not None:
        gap = (plan.tour.length / plan.optimal_length - 1) * 100
        tour += f", exact optimum {u(plan.optimal_length):.4f} {unit} (gap {gap:.3f} %)"
    lines.append(
        tour + f"; order {' '.join(map(str, plan.order))}" + (" (closed)" if scene.closed else "")
    )
    if plan.arm_blocked:
        edges = " ".join(f"{i}-{j}" for i, j in plan.arm_blocked)
        lines.append(
            f"{len(plan.arm_blocked)} edges blocked for the whole arm (its links cannot follow "
            f"their straight segment clear of the obstacles): {edges}"
        )
        if plan.segment_optimal_length is not None:
            lines.append(
                f"  (optimum with end-effector segments only, the paper's rule: "
                f"{u(plan.segment_optimal_length):.4f} {unit})"
            )
    rows = []
    for k, (step, d, clear) in enumerate(
        zip(plan.sequence.steps, plan.target_clearance, plan.target_clear, strict=True)
    ):
        r = step.result
        rows.append(
            [
                k + 1,
                step.index,
                f"{u(r.error):.2e}",
                f"{step.movement_deg:.3f}",
                f"{u(d):.2f}",
                "yes" if clear else "NO",
                "UNREACHABLE" if step.unreachable else "",
            ]
        )
    lines.append(
        format_table(
            [
                "#",
                "target",
                f"error [{unit}]",
                "movement [deg]",
                f"clearance [{unit}]",
                "clear",
                "",
            ],
            rows,
        )
    )
    lines.append(f"total movement {plan.sequence.total_movement_deg:.3f} deg")
    mrows = [
        [
            "start" if m.start is None else m.start,
            m.end,
            len(m.waypoints),
            f"{u(m.min_clearance):.2f}",
            f"{u(m.line_error):.1e}",
            "yes" if m.clear else "NO",
        ]
        for m in plan.motions
    ]
    lines.append(
        format_table(
            ["from", "to", "waypoints", f"min clearance [{unit}]", f"line error [{unit}]", "clear"],
            mrows,
        )
    )
    lines.append("timings: " + ", ".join(f"{k} {v:.2f} s" for k, v in plan.timings.items()))
    lines.append(f"wrote {', '.join(str(p) for p in paths.values())}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Plan, write, report, show."""
    from swarmplan.plan import plan as make_plan
    from swarmplan.plan_report import write_plan
    from swarmplan.scene import load_scene

    if args.seed < 0:
        raise InputError(f"expected a seed >= 0, got {args.seed}", field="--seed")
    scene = load_scene(args.scene)
    out = Path(args.out) if args.out else Path("out") / scene.name
    try:  # fail before the work, not after it
        out.mkdir(parents=True, exist_ok=True)
        (out / ".write_test").touch()
        (out / ".write_test").unlink()
    except OSError as exc:
        raise InputError(
            f"cannot write the output folder {out}: {exc.strerror}", field="--out"
        ) from None
    if args.link_margin is not None:
        if not args.link_margin >= 0:
            raise InputError(
                f"expected a number >= 0, got {args.link_margin:g}", field="--link-margin"
            )
        collision = scene.settings.get("collision") or CollisionSettings()
        settings = dict(scene.settings)
        settings["collision"] = replace(collision, link_margin=args.link_margin * scene.scale)
        scene = replace(scene, settings=settings)
    viewer = None
    if args.viz or args.viz_live or args.zmq_url:
        from swarmplan import viz

        viewer = viz.Viewer.connect(args.zmq_url) if args.zmq_url else viz.Viewer.start()
        print(f"meshcat: {viewer.url}", file=sys.stderr if args.json else sys.stdout, flush=True)
        viz.show_scene(viewer, scene)
    live = viz.LiveProgress(viewer, scene) if viewer is not None and args.viz_live else None

    show_progress = sys.stderr.isatty()  # progress for a person; errors stay one line in logs

    def progress(stage: str, info: dict) -> None:
        if show_progress and info.get("event") == "start":
            print(f"[{stage}] ...", file=sys.stderr, flush=True)
        if show_progress and info.get("event") == "blocked":
            print(
                f"[{stage}] the arm cannot follow edges {info['edges']}; ordering again",
                file=sys.stderr,
                flush=True,
            )
        if live is not None and "order" in info:
            live.tour(info["order"])
        if live is not None and "configurations" in info:
            live.swarm_configurations(info["configurations"])

    try:
        result = make_plan(scene, seed=args.seed, progress=progress)
        paths = write_plan(result, out)
        if args.json:
            sys.stdout.write(paths["plan"].read_text(encoding="utf-8"))
        else:
            print(_summary(result, paths))
        if live is not None:
            live.flush()
        if viewer is not None or args.html:
            from swarmplan import viz

            replay = viz.load_plan_replay(paths["plan"])
            if viewer is None:
                viewer = viz.Viewer.start()
            viz.show_plan(viewer, replay)
            if args.html:
                print(f"wrote {viz.write_html(viewer, args.html)}", file=sys.stderr)
            if viewer.server is not None and (args.viz or args.viz_live) and not args.no_wait:
                print("serving the viewer; press Ctrl+C to stop", file=sys.stderr, flush=True)
                viewer.wait_for_interrupt()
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
