"""Progress on stderr (issue 13, item 19): bars on a terminal, opt-in lines off it, no stdout."""

from __future__ import annotations

import io
import json
import re

import pytest

from swarmplan.cli import main
from swarmplan.commands.progress import StageProgress
from tests.commands.small_scene import write_scene


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def feed(progress: StageProgress, clock: Clock) -> None:
    progress("motions", {"event": "start"})
    for k in range(1, 31):  # a step per second for 30 s
        clock.now = float(k)
        progress("motions", {"event": "step", "done": k, "total": 30})
    progress("motions", {"event": "done", "seconds": 30.0})
    progress("order", {"event": "tour", "order": [0, 1]})  # not progress: ignored


def test_lines_are_throttled_to_one_per_interval():
    stream, clock = io.StringIO(), Clock()
    feed(StageProgress("swarmplan plan", lines=True, stream=stream, clock=clock, tty=False), clock)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "swarmplan plan: [motions] started"
    assert lines[-1] == "swarmplan plan: [motions] done in 30.0 s"
    steps = lines[1:-1]
    assert steps[0] == "swarmplan plan: [motions] 5/30 (17 %), 5 s"
    assert len(steps) == 6  # at 5, 10, ..., 30 s: at most one line per 5 s


def test_off_a_terminal_nothing_unless_asked():
    stream, clock = io.StringIO(), Clock()
    feed(StageProgress("swarmplan plan", stream=stream, clock=clock, tty=False), clock)
    assert stream.getvalue() == ""


def test_on_a_terminal_a_bar_per_stage():
    stream, clock = io.StringIO(), Clock()
    progress = StageProgress("swarmplan plan", stream=stream, clock=clock, tty=True)
    progress.bar_interval_s = 0.0  # draw every update
    feed(progress, clock)
    text = stream.getvalue()
    assert "motions" in text and "30/30" in text
    assert "swarmplan plan: [motions] done in 30.0 s" in text


def test_order_progress_goes_to_stderr_and_json_stays_clean(tmp_path, capsys):
    scene = write_scene(tmp_path)
    assert main(["order", str(scene), "--json", "--progress"]) == 0
    out, err = capsys.readouterr()
    json.loads(out)
    assert "swarmplan order: [maco] started (200 steps)" in err
    assert "swarmplan order: [maco] done in" in err
    assert main(["order", str(scene), "--json"]) == 0
    assert capsys.readouterr().err == ""  # a log stays clean without --progress


def test_ik_progress_lines(tmp_path, capsys):
    scene = write_scene(tmp_path, lambda d: d.update(ik={"preset": "fast"}))
    assert main(["ik", str(scene), "--progress"]) == 0
    err = capsys.readouterr().err
    assert "swarmplan ik: [ik] started (3 steps)" in err and "[ik] done in" in err


@pytest.mark.slow
def test_every_long_stage_of_the_planner_reports_its_steps(tmp_path):
    # a scene with a huge mesh spends minutes in the motion checks: the motions and trajectory
    # stages report each motion, so a log shows the run is alive (issue 13, item 14)
    from dataclasses import replace

    from swarmplan.planner import plan
    from swarmplan.scene import load_scene

    scene = load_scene(write_scene(tmp_path))
    scene = replace(scene, collision=replace(scene.collision, link_margin=1e-3))
    events: dict[str, list[dict]] = {}
    result = plan(
        scene, seed=0, progress=lambda stage, info: events.setdefault(stage, []).append(info)
    )
    n_motions = len(result.motions)
    for stage, total in [
        ("configurations", len(scene.targets)),
        ("motions", n_motions),
        ("trajectory", n_motions),
    ]:
        kinds = [e["event"] for e in events[stage]]
        assert kinds[0] == "start" and kinds[-1] == "done", stage
        steps = [e for e in events[stage] if e["event"] == "step"]
        assert [s["done"] for s in steps][-1] == total and {s["total"] for s in steps} == {total}


PROGRESS_LINE = re.compile(r"^swarmplan (ik|plan): \[\w+\] ")


@pytest.mark.parametrize("command", ["ik", pytest.param("plan", marks=pytest.mark.slow)])
def test_a_failing_job_ends_its_progress_with_one_error_line(tmp_path, capsys, command):
    # target 1 is 1.5 m beyond the arm's reach: the job is impossible (exit 1) after the stages
    scene = write_scene(tmp_path, lambda d: d["targets"]["points"].__setitem__(1, [0, 0, 2000]))
    argv = [command, str(scene), "--progress", "--seed", "0"]
    if command == "plan":
        argv += ["--out", str(tmp_path / "out")]
    assert main(argv) == 1
    *progress, last = capsys.readouterr().err.splitlines()
    assert progress and all(PROGRESS_LINE.match(line) for line in progress), progress
    assert last.startswith(f"swarmplan {command}: error: ") and "target 1" in last, last
    if command == "plan":  # known impossible after the sets: one pass, no edge screening
        assert not any("[screen_edges]" in line or "[repair]" in line for line in progress)
