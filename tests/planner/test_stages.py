"""Stage timings: ``with stages.stage(name)`` reports start and end and adds up wall time."""

from __future__ import annotations

import time

import pytest

from swarmplan.planner.stages import Stages


def test_a_stage_reports_start_and_done_and_is_timed():
    events = []
    stages = Stages(lambda stage, info: events.append((stage, dict(info))))
    with stages.stage("order"):
        time.sleep(0.02)
    stages.step("order", 1, None)
    with stages.stage("order"):  # a stage entered twice adds up
        time.sleep(0.02)
    assert [e[1]["event"] for e in events] == ["start", "done", "step", "start", "done"]
    assert events[2][1] == {"event": "step", "done": 1, "total": None}
    assert stages.timings["order"] >= 0.04
    assert events[-1][1]["seconds"] == stages.timings["order"]


def test_a_failing_stage_keeps_its_time_and_reports_no_done():
    events = []
    stages = Stages(lambda stage, info: events.append(info["event"]))
    with pytest.raises(RuntimeError), stages.stage("ik"):
        raise RuntimeError("boom")
    assert events == ["start"] and "ik" in stages.timings
