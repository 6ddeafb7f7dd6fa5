"""The repository scenes' plans, each planned once per session and shared by the end-to-end
tests (test_plan) and the independent check of the repository's scenes (test_random_scenes)."""

from __future__ import annotations

import pytest

from tests.helpers import SCENES
from tests.integration.checked_plans import Run, plan_only

REPO_PLANS = {
    "paper_5mm": ("paper",),
    "paper_1mm": ("paper", "--link-margin", "1", "--html", "OUT/plan.html"),
    "ur5_cell": ("ur5_cell",),
    "panda_shelf": ("panda_shelf",),
}
"""Plan name: the scene and the options (``OUT/`` names a file in the plan's output folder)."""


@pytest.fixture(scope="session")
def repo_plan(tmp_path_factory):
    """``repo_plan(key) -> Run`` of :data:`REPO_PLANS` (not checked: see ``checked``)."""
    runs: dict[str, Run] = {}

    def plan(key: str) -> Run:
        if key not in runs:
            name, *extra = REPO_PLANS[key]
            out = tmp_path_factory.mktemp(key)
            extra = [str(out / e[len("OUT/") :]) if e.startswith("OUT/") else e for e in extra]
            runs[key] = plan_only(SCENES / f"{name}.toml", out, *extra, seed=key)
        return runs[key]

    return plan
