"""Reading plan.json for the viewer (`swarmplan.viz.replay`), on a fixture plan.

The fixture (``tests/viz/fixture_plan.py``, also used by the viewer and browser tests) does not
use `swarmplan plan`: it goes start → targets 0, 1, 2 of the paper scene through the paper's
Table 2 configurations, with waypoints on straight joint-space lines.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from swarmplan.errors import InputError
from tests.paper_data import TABLE2_DEG, TABLE2_INITIAL_DEG
from tests.viz.fixture_plan import (
    FIXTURE_ORDER,
    PAPER_SCENE,
    STEPS,
    fixture_plan,
    write_fixture_plan,
)


# -- tests ------------------------------------------------------------------------------------
def test_fixture_plan_reads_back_in_radians(tmp_path):
    from swarmplan.viz import load_plan_replay

    replay = load_plan_replay(write_fixture_plan(tmp_path))
    assert replay.order == FIXTURE_ORDER
    assert replay.closed is False
    assert replay.scene.name == "paper"
    np.testing.assert_allclose(replay.start, np.deg2rad(TABLE2_INITIAL_DEG), atol=1e-12)
    assert [m.source for m in replay.motions] == ["start", 0, 1]
    assert [m.target for m in replay.motions] == [0, 1, 2]
    assert [m.clear for m in replay.motions] == [True, True, False]
    np.testing.assert_allclose(replay.motions[1].waypoints[-1], np.deg2rad(TABLE2_DEG[1]))


def test_closed_fixture_returns_to_the_first_target(tmp_path):
    from swarmplan.viz import load_plan_replay

    options = {"order": tuple(range(15)), "closed": True, "colliding": ()}
    replay = load_plan_replay(write_fixture_plan(tmp_path, plan_options=options))
    assert replay.closed and len(replay.motions) == 16
    assert (replay.motions[-1].source, replay.motions[-1].target) == (14, 0)
    waypoints, ends = replay.waypoints()
    np.testing.assert_allclose(waypoints[-1], np.deg2rad(TABLE2_DEG[0]), atol=1e-12)
    assert len(ends) == 16


def test_absolute_scene_path_works(tmp_path):
    from swarmplan.viz import load_plan_replay

    replay = load_plan_replay(write_fixture_plan(tmp_path / "deep" / "er", relative=False))
    assert replay.scene.path.resolve() == PAPER_SCENE.resolve()


def test_joined_waypoints_drop_repeated_ends(tmp_path):
    from swarmplan.viz import load_plan_replay

    waypoints, ends = load_plan_replay(write_fixture_plan(tmp_path)).waypoints()
    # 3 motions of STEPS waypoints; the 2 later ones start where the previous one ended.
    assert waypoints.shape == (3 * STEPS - 2, 5)
    assert ends.tolist() == [STEPS - 1, 2 * STEPS - 2, 3 * STEPS - 3]
    for k, i in enumerate(FIXTURE_ORDER):
        np.testing.assert_allclose(waypoints[ends[k]], np.deg2rad(TABLE2_DEG[i]), atol=1e-12)
    assert np.all(np.linalg.norm(np.diff(waypoints, axis=0), axis=1) > 0)


def _expect_error(path: Path, *fragments: str) -> str:
    from swarmplan.viz import load_plan_replay

    with pytest.raises(InputError) as info:
        load_plan_replay(path)
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_missing_and_malformed_files_are_input_errors(tmp_path):
    _expect_error(tmp_path / "nope.json", "nope.json", "not found")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    _expect_error(bad, "bad.json", "not valid JSON")
    listed = tmp_path / "list.json"
    listed.write_text("[1, 2]", encoding="utf-8")
    _expect_error(listed, "expected a JSON object")


def test_bad_fields_are_named(tmp_path):
    path = write_fixture_plan(tmp_path, scene_file="missing.toml")
    _expect_error(path, "scene_file", "missing.toml")
    path = write_fixture_plan(tmp_path, robot={"joints": ["a", "b"]})
    _expect_error(path, "robot.joints", "joint1")
    path = write_fixture_plan(tmp_path, tour={"order": [0, 99], "closed": False})
    _expect_error(path, "tour.order[1]", "0..14")
    plan = fixture_plan(os.path.relpath(PAPER_SCENE.resolve(), tmp_path.resolve()))
    plan["motions"][1]["waypoints_deg"][3] = [1.0, 2.0]
    (tmp_path / "plan.json").write_text(json.dumps(plan), encoding="utf-8")
    _expect_error(tmp_path / "plan.json", "motions[1].waypoints_deg[3]", "expected 5 numbers")
