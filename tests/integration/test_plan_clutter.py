"""`swarmplan plan` on two cluttered arm scenes: a post in the middle of a UR5's workspace and
targets under a shelf board for a Panda.

Both scenes must plan complete, every motion clear, and pass the independent checker
(``tests/independent``, which shares no code with swarmplan). They must also really be cluttered:
many target pairs blocked for the end effector under the paper's segment rule (``swarmplan
collide``), never a line motion across a blocked pair, and the arm passing within a few
centimetres of the clutter.

The plans are marked ``heavy`` (1.5–3 minutes each on 2 cores, more than CI's 10 minutes can hold
beside the rest): the default ``pytest`` leaves them out, ``pytest -m heavy`` runs them. The
checks of the scenes themselves stay in the fast tier.
"""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from swarmplan.cli import main
from tests.helpers import SCENES
from tests.independent.check_plan import check_plan

CLUTTER = {
    # scene: (the clutter obstacle, least blocked pairs, the arm comes closer than this [unit])
    "ur5_post": ("post", 10, 0.03),
    "panda_under_shelf": ("shelf board", 20, 30.0),
}


def _scene(name: str) -> dict:
    return tomllib.loads((SCENES / f"{name}.toml").read_text())


def _obstacle(doc: dict, name: str) -> dict:
    (found,) = [o for o in doc["obstacles"] if o.get("name") == name]
    return found


# ---- the scenes themselves (fast) ------------------------------------------------------------


def test_ur5_post_stands_among_the_targets_and_is_taller_than_all():
    doc = _scene("ur5_post")
    post = _obstacle(doc, "post")
    assert post["type"] == "cylinder" and 0.04 <= post["radius"] <= 0.06
    targets = np.array(doc["targets"]["points"])
    assert 10 <= len(targets) <= 14
    assert post["z"][1] > targets[:, 2].max()  # no way over it
    centre = np.array(post["center"])
    # targets on every side of it: in each quadrant around its axis
    dx, dy = (targets[:, :2] - centre).T
    quadrant = (np.floor(np.arctan2(dy, dx) / (np.pi / 2)) % 4).astype(int)
    assert set(quadrant) == {0, 1, 2, 3}
    # the post stands between the base and some targets (closer to the base than they are)
    assert (np.linalg.norm(targets[:, :2], axis=1) > np.linalg.norm(centre) + 0.1).sum() >= 3


def test_panda_under_shelf_has_targets_under_the_board():
    doc = _scene("panda_under_shelf")
    board = _obstacle(doc, "shelf board")
    centre, size = np.array(board["center"]), np.array(board["size"])
    assert size[2] <= 30  # a thin board [mm]
    targets = np.array(doc["targets"]["points"])
    assert 10 <= len(targets) <= 14
    low, high = centre - size / 2, centre + size / 2
    footprint = np.all((targets[:, :2] > low[:2]) & (targets[:, :2] < high[:2]), axis=1)
    under = footprint & (targets[:, 2] < low[2])
    above = footprint & (targets[:, 2] > high[2])
    assert under.sum() >= 5 and above.sum() >= 2
    assert (~footprint).sum() >= 2  # and some beside it


@pytest.mark.parametrize("name", list(CLUTTER))
def test_clutter_blocks_many_end_effector_segments(name, capsys):
    obstacle, least, _ = CLUTTER[name]
    assert main(["collide", str(SCENES / f"{name}.toml"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert len(report["blocked"]) >= least, report["blocked"]
    details = report["blocked_details"]
    assert all(obstacle in d["obstacles"] for d in details)
    assert sum(d["clearance"] < 0 for d in details) >= least // 2  # straight through it
    assert report["start"]["clear"] and report["problems"] == []


# ---- the plans (slow: each plans and is checked independently, about a minute) ---------------


@pytest.fixture(
    scope="module",
    params=[pytest.param(n, marks=pytest.mark.xdist_group(n)) for n in CLUTTER],
)  # one worker plans each scene (pytest-xdist, --dist loadgroup)
def planned(request, tmp_path_factory):
    name = request.param
    out = tmp_path_factory.mktemp(name)
    code = main(["plan", str(SCENES / f"{name}.toml"), "--out", str(out)])
    plan = json.loads((out / "plan.json").read_text())
    report = check_plan(out / "plan.json") if code == 0 else None
    return name, code, plan, report


@pytest.mark.slow
@pytest.mark.heavy
def test_clutter_scene_plans_complete_and_every_motion_clear(planned):
    name, code, plan, _ = planned
    assert code == 0 and plan["ok"] is True, plan["problems"]
    assert plan["problems"] == []
    assert sorted(plan["tour"]["order"]) == list(range(len(_scene(name)["targets"]["points"])))
    for m in plan["motions"]:
        assert m["clear"] and m["kind"] in ("line", "free", "reconfigure"), m
        assert m["min_clearance"] >= plan["link_margin"] - 1e-9


@pytest.mark.slow
@pytest.mark.heavy
def test_clutter_plan_passes_the_independent_check(planned):
    _, code, plan, report = planned
    assert code == 0
    assert report.ok, report.summary()
    assert report.min_clearance >= plan["link_margin"] * (1 - 1e-6)


@pytest.mark.slow
@pytest.mark.heavy
def test_clutter_plan_works_around_the_clutter(planned, capsys):
    name, code, plan, report = planned
    obstacle, _, near = CLUTTER[name]
    assert code == 0
    assert main(["collide", str(SCENES / f"{name}.toml"), "--json"]) == 0
    blocked = {tuple(sorted(p)) for p in json.loads(capsys.readouterr().out)["blocked"]}
    between = [m for m in plan["motions"] if "start" not in (m["from"], m["to"])]
    # a pair whose segment meets the clutter is never taken as a line; the tour either avoids
    # such pairs or takes a free motion there (the planner may find a tour of line motions only)
    for m in between:
        if tuple(sorted((m["from"], m["to"]))) in blocked:
            assert m["kind"] == "free", m
    assert sum(m["kind"] == "line" for m in between) >= len(between) // 2
    # and the arm passes within a few centimetres of the clutter
    assert report.min_clearance < near, report.summary()
    assert obstacle in report.min_clearance_at, report.summary()
