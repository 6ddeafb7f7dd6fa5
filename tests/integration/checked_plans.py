"""`swarmplan plan` in process, then the independent checker on what it wrote."""

from __future__ import annotations

import contextlib
import io
import time
from dataclasses import dataclass
from pathlib import Path

from swarmplan.cli import main
from tests.independent.check_plan import CheckReport, check_plan


@dataclass
class Run:
    seed: int | str
    scene: Path
    out: Path
    code: int
    stderr: str
    seconds: float
    report: CheckReport | None
    check_seconds: float = 0.0

    def line(self) -> str:
        head = f"{self.seed}: exit {self.code} in {self.seconds:.1f} s"
        if self.report is not None:
            head += f" (check {self.check_seconds:.1f} s)"
        if self.report is None:
            return f"{head}; {self.stderr.strip()}"
        return f"{head}; {self.report.summary()}"


def plan_only(scene: Path, out: Path, *extra: str, seed: int | str = "") -> Run:
    """`swarmplan plan` in process (stdout and stderr captured); no check yet."""
    stderr = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
        code = main(["plan", str(scene), "--out", str(out), *extra])
    seconds = time.perf_counter() - t0
    return Run(seed, scene, out, code, stderr.getvalue(), seconds, None)


def checked(run: Run) -> Run:
    """The run with the independent check of its plan.json, if it exited 0 (done once)."""
    if run.code == 0 and run.report is None:
        t0 = time.perf_counter()
        run.report = check_plan(run.out / "plan.json")
        run.check_seconds = time.perf_counter() - t0
    return run


def plan_and_check(scene: Path, out: Path, *extra: str, seed: int | str = "") -> Run:
    return checked(plan_only(scene, out, *extra, seed=seed))
