"""The study: seeded runs, resumable runs.jsonl, Ctrl-C, summary, figures, Dask."""

from __future__ import annotations

import json
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from swarmplan.cli import main
from swarmplan.planner.world import tour_problem
from swarmplan.study import (
    RunRecord,
    run_one,
    run_seed,
    run_study,
    study_specs,
    summarise,
)
from swarmplan.tour import MacoSettings
from tests.helpers import SCENES

PAPER = str(SCENES / "paper.toml")
FAST = ["--iterations", "15", "--ants", "24", "--workers", "1"]


@pytest.fixture(scope="module")
def paper_problem(paper_scene):
    return tour_problem(paper_scene)


def read_runs(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_seeds_are_distinct_and_stable():
    seeds = {run_seed(0, g, r) for g in (1, 2, 3) for r in range(200)}
    assert len(seeds) == 600
    assert run_seed(0, 3, 5) == run_seed(0, 3, 5) != run_seed(1, 3, 5)


def test_specs_and_reproducible_runs(paper_problem):
    specs = study_specs(MacoSettings.preset("paper", iterations=10), [1, 3], 3, random_params=True)
    assert [s.key for s in specs] == [(1, 0), (1, 1), (1, 2), (3, 0), (3, 1), (3, 2)]
    assert specs[3].settings.groups == 3 and specs[3].settings.ants == 120
    a, b = run_one(paper_problem, specs[4]), run_one(paper_problem, specs[4])
    assert a.order == b.order and a.history == b.history and a.seed == specs[4].seed
    assert 0 < a.rho <= 1 and 0 <= a.zeta <= 1 and a.rho != 0.4  # drawn per run
    record = RunRecord.from_json(json.loads(json.dumps(a.to_json(1e-3))), 1e-3)
    assert record.length == pytest.approx(a.length) and record.key == (3, 1)


def test_summary_statistics(paper_problem):
    specs = study_specs(MacoSettings.preset("paper", iterations=5, ants=12), [1], 4)
    records = [run_one(paper_problem, s) for s in specs]
    lengths = np.array([r.length for r in records]) * 1e3
    summary = summarise(records, 1e-3, optimal_length=None, paper={1: 2188.8189})["1"]
    assert summary["runs"] == 4 and summary["paper"] == 2188.8189
    assert summary["mean"] == pytest.approx(lengths.mean())
    assert summary["median"] == pytest.approx(np.median(lengths))
    assert summary["best"] == pytest.approx(lengths.min())
    assert summary["std"] == pytest.approx(lengths.std(ddof=1))


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_study_writes_runs_summary_and_figures_then_resumes(tmp_path, capsys):
    out = tmp_path / "study"
    argv = ["study", PAPER, "--runs", "2", "--groups", "1,3", *FAST, "--out", str(out)]
    assert main(argv) == 0
    runs = read_runs(out / "runs.jsonl")
    assert sorted((r["groups"], r["run"]) for r in runs) == [(1, 0), (1, 1), (3, 0), (3, 1)]
    assert all(len(r["history"]) == 15 for r in runs)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["optimal_length"] == pytest.approx(1931.7726, abs=1e-4)
    assert summary["groups"]["3"]["paper"] == 2122.6391
    for name in ("fig3_best_tour.png", "fig4_convergence.png", "fig5_histogram.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    first_lengths = {(r["groups"], r["run"]): r["length"] for r in runs}
    capsys.readouterr()
    # More runs: only the new ones are computed, and the old records are untouched.
    assert main([*argv[:3], "3", *argv[4:], "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["runs_this_session"] == 2
    runs = read_runs(out / "runs.jsonl")
    assert len(runs) == 6 and len({(r["groups"], r["run"]) for r in runs}) == 6
    assert all(
        first_lengths[(r["groups"], r["run"])] == r["length"]
        for r in runs
        if (r["groups"], r["run"]) in first_lengths
    )
    # Same command again: nothing to do.
    assert main([*argv[:3], "3", *argv[4:], "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["runs_this_session"] == 0


def test_other_settings_in_the_same_directory_are_refused(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["study", PAPER, "--runs", "1", "--groups", "1", *FAST, "--out", str(out)]) == 0
    capsys.readouterr()
    argv = ["study", PAPER, "--runs", "1", "--groups", "1", "--iterations", "16", "--ants", "24"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "other settings (settings differ)" in capsys.readouterr().err


def test_torn_last_line_is_dropped_and_the_run_redone(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["study", PAPER, "--runs", "2", "--groups", "1", *FAST, "--out", str(out)]
    assert main(argv) == 0
    lines = (out / "runs.jsonl").read_text().splitlines()
    (out / "runs.jsonl").write_text(lines[0] + "\n" + lines[1][:40])  # killed mid-write
    capsys.readouterr()
    assert main([*argv, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["runs_this_session"] == 1
    assert len(read_runs(out / "runs.jsonl")) == 2


def _ctrl_c_after_two_runs(monkeypatch):
    """Make the study command's runs raise KeyboardInterrupt once two have finished; returns the
    real ``run_study``."""
    import swarmplan.commands.study as command

    real = command.run_study

    def interrupted(problem, specs, executor, on_record):
        def keep_two(record, seen=[]):  # noqa: B006 - a counter across calls
            on_record(record)
            seen.append(record)
            if len(seen) == 2:
                raise KeyboardInterrupt

        real(problem, specs, executor, keep_two)

    monkeypatch.setattr(command, "run_study", interrupted)
    return real


def test_ctrl_c_keeps_finished_runs(tmp_path, capsys, monkeypatch):
    import swarmplan.commands.study as command

    real = _ctrl_c_after_two_runs(monkeypatch)
    out = tmp_path / "s"
    argv = ["study", PAPER, "--runs", "3", "--groups", "1,2", *FAST, "--out", str(out)]
    assert main(argv) == 130
    assert "kept 2 finished runs" in capsys.readouterr().err
    assert len(read_runs(out / "runs.jsonl")) == 2
    monkeypatch.setattr(command, "run_study", real)
    assert main([*argv, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["runs_this_session"] == 4
    runs = read_runs(out / "runs.jsonl")
    assert len(runs) == 6 and len({(r["groups"], r["run"]) for r in runs}) == 6


def test_run_study_cancels_pending_runs_on_interrupt(paper_problem):
    specs = study_specs(MacoSettings.preset("paper", iterations=3, ants=6), [1], 20)
    seen = []

    def stop(record):
        seen.append(record)
        raise KeyboardInterrupt

    with ThreadPoolExecutor(1) as executor, pytest.raises(KeyboardInterrupt):
        run_study(paper_problem, specs, executor, stop)
    assert len(seen) == 1


@pytest.mark.parametrize(
    ("flags", "words"),
    [
        (["--groups", "1,x"], "--groups"),
        (["--groups", "0"], "--groups"),
        (["--runs", "0"], "--runs"),
        (["--workers", "0"], "--workers"),
        (["--seed", "-1"], "--seed"),
    ],
)
def test_bad_study_options(tmp_path, capsys, flags, words):
    argv = ["study", PAPER, "--iterations", "2", "--ants", "6", "--runs", "1"]
    assert main([*argv, *flags, "--out", str(tmp_path / "s")]) == 2
    assert words in capsys.readouterr().err


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_dask_scheduler(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        out = tmp_path / "dask"
        argv = ["study", PAPER, "--runs", "2", "--groups", "1,2", "--iterations", "10"]
        argv += ["--ants", "24", "--scheduler", cluster.scheduler_address, "--out", str(out)]
        assert main([*argv, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["runs_this_session"] == 4
    # The same seeds give the same runs as local processes.
    local = tmp_path / "local"
    argv = ["study", PAPER, "--runs", "2", "--groups", "1,2", "--iterations", "10", "--ants", "24"]
    assert main([*argv, "--workers", "1", "--out", str(local)]) == 0
    key = lambda r: (r["groups"], r["run"])  # noqa: E731
    a = sorted(read_runs(out / "runs.jsonl"), key=key)
    b = sorted(read_runs(local / "runs.jsonl"), key=key)
    assert [r["length"] for r in a] == [r["length"] for r in b]


def test_unreachable_scheduler_is_a_clear_error(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    import swarmplan.commands.study as command

    monkeypatch.setattr(command, "SCHEDULER_TIMEOUT_S", 1.0)
    argv = ["study", PAPER, "--runs", "1", "--iterations", "2", "--ants", "6"]
    argv += ["--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "s")]
    assert main(argv) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err


def test_ctrl_c_on_a_dask_cluster_keeps_finished_runs_and_closes_the_client(
    tmp_path, capsys, monkeypatch
):
    distributed = pytest.importorskip("distributed")
    _ctrl_c_after_two_runs(monkeypatch)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        out = tmp_path / "dask"
        argv = ["study", PAPER, "--runs", "3", "--groups", "1,2", "--iterations", "10"]
        argv += ["--ants", "24", "--scheduler", cluster.scheduler_address, "--out", str(out)]
        assert main(argv) == 130
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "interrupted; kept 2 finished runs" in err
        assert len(read_runs(out / "runs.jsonl")) == 2
        scheduler = cluster.scheduler

        def ours() -> set:  # the scheduler's own pseudo-client stays
            return set(scheduler.clients) - {"fire-and-forget"}

        deadline = time.monotonic() + 10
        while (ours() or scheduler.tasks) and time.monotonic() < deadline:
            time.sleep(0.05)  # the scheduler learns of the closed client asynchronously
        assert not ours() and not scheduler.tasks  # client gone, runs released; cluster up
