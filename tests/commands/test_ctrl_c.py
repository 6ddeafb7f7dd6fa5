"""Ctrl-C at any moment (issue 13, item 8): exit 130 with one line, no traceback, no outputs.

Subprocesses get SIGINT early (while the heavy modules load: numpy, Pinocchio, and through
a DH table yourdfpy and trimesh, whose import guards used to swallow it) and mid-run (while
the planner works). The in-process :func:`swarmplan.io.interrupts.held_interrupts` is tested
in ``tests/io/test_interrupts.py``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.helpers import ROBOTS, SCENES


def dh_scene(tmp_path: Path) -> Path:
    """The paper scene with its arm from the DH table (so trimesh is imported on the way)."""
    text = (SCENES / "paper.toml").read_text()
    text = text.replace(
        'urdf = "../robots/table1_arm.urdf"', f'dh = "{ROBOTS / "table1_arm.toml"}"'
    )
    path = tmp_path / "paper_dh.toml"
    path.write_text(text)
    return path


def _default_sigint() -> None:
    """In the child, before exec: SIGINT as on a terminal. A runner started in the background
    of a non-interactive shell ignores SIGINT, and its children would inherit that."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


pytestmark = pytest.mark.usefixtures("python_handles_sigint")  # in this process too


def start(argv: list[str], cwd: Path, new_group: bool = False) -> subprocess.Popen:
    """``swarmplan`` in a subprocess (``new_group``: leading its own process group, as a
    terminal's foreground job)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "swarmplan.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        env=env,
        preexec_fn=_default_sigint,
        start_new_session=new_group,
    )


@pytest.mark.parametrize("delay_s", [0.3, 0.8, 1.5])
def test_early_ctrl_c_exits_130_with_one_line(tmp_path, delay_s):
    process = start(["plan", str(dh_scene(tmp_path)), "--out", str(tmp_path / "o")], tmp_path)
    time.sleep(delay_s)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 130, (out, err)
    assert err.strip().splitlines() == ["swarmplan plan: interrupted"], err
    assert not (tmp_path / "o" / "plan.json").exists()


@pytest.mark.slow
def test_mid_run_ctrl_c_exits_130_with_one_line(tmp_path):
    process = start(
        ["plan", str(SCENES / "paper.toml"), "--out", str(tmp_path / "o"), "--progress"], tmp_path
    )
    assert process.stderr is not None
    lines = []
    for line in process.stderr:  # wait until the planner is at work
        lines.append(line)
        if "[configurations] started" in line:
            break
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=120)
    err = "".join(lines) + rest
    assert process.returncode == 130, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == "swarmplan plan: interrupted"
    assert not (tmp_path / "o" / "plan.json").exists()


@pytest.mark.slow
def test_commands_do_not_import_trimesh_unless_needed():
    code = (
        "import sys; from swarmplan.cli import main; "
        f"assert main(['check', {str(SCENES / 'paper.toml')!r}]) == 0; "
        "print('trimesh' in sys.modules, 'yourdfpy' in sys.modules)"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stdout.strip().endswith("False False"), run.stderr


def test_a_ctrl_c_wrapped_in_another_exception_is_still_a_ctrl_c(monkeypatch, capsys):
    # Python turns a KeyboardInterrupt inside __set_name__ (a class body being imported) into a
    # RuntimeError whose cause is the interrupt: exit 130 with the interrupt's line
    from swarmplan import cli
    from swarmplan.commands import check

    def interrupted_import(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise RuntimeError("Error calling __set_name__ on 'Field' instance") from exc

    monkeypatch.setattr(check, "run", interrupted_import)
    assert cli.main(["check", str(SCENES / "paper.toml")]) == 130
    assert capsys.readouterr().err == "swarmplan check: interrupted\n"
    # a bug of ours is not mistaken for one
    monkeypatch.setattr(check, "run", lambda args: 1 / 0)
    assert cli.main(["check", str(SCENES / "paper.toml")]) == 1
    assert "internal error: ZeroDivisionError" in capsys.readouterr().err


def test_the_process_entry_point_exits_130_whatever_follows(tmp_path):
    # run() leaves with 130 as soon as main returns it, even if the interpreter would end
    # itself otherwise (here: a KeyboardInterrupt pending in an atexit hook)
    code = (
        "import atexit, sys; from swarmplan import cli; "
        "atexit.register(lambda: (_ for _ in ()).throw(KeyboardInterrupt)); "
        "cli.main = lambda: 130; cli.run()"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 130 and run.stderr == "", run.stderr


def _running_in_group(pgid: int) -> list[str]:
    """The processes of group ``pgid`` that still run (zombies, which no longer do, are left
    out: an orphan's exit status waits for a reaper this container may not have)."""
    running = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            running.append(stat.parent.name)
    return running


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "at_work"),
    [
        (["plan", str(SCENES / "forest30.toml"), "--workers", "2"], "[configurations] started"),
        (
            ["study", str(SCENES / "paper.toml"), "--runs", "40", "--groups", "1,2,3"],
            "[study] started",
        ),
    ],
    ids=["plan", "study"],
)
def test_ctrl_c_to_the_group_stops_the_workers_with_one_line(tmp_path, argv, at_work):
    # a terminal sends Ctrl-C to the whole foreground group: the command and its 2 workers
    process = start([*argv, "--out", str(tmp_path / "o"), "--progress"], tmp_path, new_group=True)
    assert process.stderr is not None
    for line in process.stderr:
        if at_work in line:
            break
    time.sleep(2.0)  # the workers are up and at work
    os.killpg(process.pid, signal.SIGINT)
    _, rest = process.communicate(timeout=60)
    assert process.returncode == 130, rest
    lines = rest.strip().splitlines()
    progress = f"swarmplan {argv[0]}: ["
    assert "Traceback" not in rest and all(line.startswith(progress) for line in lines[:-1]), rest
    assert lines[-1].startswith(f"swarmplan {argv[0]}: interrupted"), rest
    deadline = time.monotonic() + 0.5  # multiprocessing's resource tracker ends on our exit
    while _running_in_group(process.pid) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not _running_in_group(process.pid), "a worker outlived the command"
