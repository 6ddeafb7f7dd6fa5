"""`swarmplan plan` on the two hard Table-1 scenes, pillars24 (closed) and forest30 (open).

Both have more targets than the exact solver takes, so plan.json reports LKH-3's tour on the
same edge costs as the reference (with the ``lkh`` extra). Every target of both has a
configuration at least 10 mm clear in an exhaustive grid of its self-motion (the scenes' own
comments); both must plan complete and pass the independent checker (``tests/independent``).

Marked ``heavy``: the two plans take 2–3 minutes each on 2 cores, more than CI's 10 minutes can
hold beside the rest, so the default ``pytest`` leaves them out; ``pytest -m heavy`` runs them.
"""

from __future__ import annotations

import json

import pytest

from swarmplan.cli import main
from swarmplan.tour import lkh_available
from tests.helpers import SCENES
from tests.independent.check_plan import check_plan


@pytest.fixture(
    scope="module",
    params=[pytest.param(n, marks=pytest.mark.xdist_group(n)) for n in ("pillars24", "forest30")],
)  # one worker plans each scene (pytest-xdist, --dist loadgroup)
def planned(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param)
    code = main(["plan", str(SCENES / f"{request.param}.toml"), "--out", str(out)])
    return code, json.loads((out / "plan.json").read_text()), out


@pytest.mark.slow
@pytest.mark.heavy
def test_hard_scene_plans_complete_and_passes_the_independent_check(planned):
    code, plan, out = planned
    assert code == 0 and plan["ok"], plan["problems"]
    report = check_plan(out / "plan.json")
    assert report.ok, report.summary()
    assert report.min_clearance >= plan["link_margin"] * (1 - 1e-6)


@pytest.mark.slow
@pytest.mark.heavy
def test_hard_scene_reports_the_lkh_reference(planned):
    _, plan, _ = planned
    tour = plan["tour"]
    assert tour["optimal_length"] is None  # beyond the exact solver
    if not lkh_available():
        assert tour["reference_length"] is None and tour["reference_gap"] is None
        pytest.skip("elkai is not installed (pip install 'swarmplan[lkh]'): no reference")
    gap = tour["ordering_length"] / tour["reference_length"] - 1
    assert tour["reference_gap"] == pytest.approx(gap, abs=1e-12)
    assert abs(tour["reference_gap"]) < 0.02  # MACO within 2 % of LKH on the same costs
