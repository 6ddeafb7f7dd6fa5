"""Profile one `swarmplan plan` run with cProfile: where the planner's time goes.

    .venv/bin/python scripts/profile_plan.py scenes/panda_under_shelf.toml
    .venv/bin/python scripts/profile_plan.py scenes/paper.toml --link-margin 1 --top 40

Runs ``swarmplan plan SCENE --out DIR [OPTIONS]`` in this process under cProfile (the plan's own
summary goes to stderr as usual), then prints the ``--top`` functions of swarmplan, coal and
Pinocchio by cumulative time, and writes the raw profile to ``DIR/plan.prof`` (open it with
``python -m pstats`` or snakeviz). cProfile slows Python-heavy code more than compiled code, so
read the shares, not the seconds; the stage times the plan prints are the ones to compare.
docs/performance.md keeps what these profiles showed.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import tempfile
from pathlib import Path

from swarmplan.cli import main as swarmplan_main


def main(argv: list[str] | None = None) -> int:
    """Profile the plan; the exit code is ``swarmplan plan``'s."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", type=Path)
    parser.add_argument("--top", type=int, default=30, help="functions to print (30)")
    parser.add_argument("--out", type=Path, help="plan folder (default: a temporary one)")
    args, plan_options = parser.parse_known_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="profile_plan_"))
    profile = cProfile.Profile()
    code = profile.runcall(
        swarmplan_main, ["plan", str(args.scene), "--out", str(out), *plan_options]
    )
    profile.dump_stats(out / "plan.prof")
    text = io.StringIO()
    stats = pstats.Stats(profile, stream=text).sort_stats("cumulative")
    stats.print_stats(r"swarmplan|coal|pinocchio", args.top)
    print(text.getvalue())
    print(f"raw profile: {out / 'plan.prof'}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
