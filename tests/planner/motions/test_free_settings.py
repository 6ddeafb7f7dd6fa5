"""FreeMotionSettings: every budget and tolerance validated when made, frozen afterwards."""

from __future__ import annotations

import dataclasses
import math

import pytest

from swarmplan.planner.motions.free_settings import FreeMotionSettings

INVALID = [
    ("planner", "prm"),
    ("max_iterations", 0),
    ("max_iterations", -5),
    ("max_time_s", 0.0),
    ("max_time_s", -1.0),
    ("max_time_s", math.nan),
    ("range", 0.0),
    ("range", -0.1),
    ("range", math.inf),
    ("range", math.nan),
    ("resolution", 0.0),
    ("resolution", 1.0),
    ("resolution", -0.01),
    ("resolution", math.nan),
    ("shortcut_attempts", -1),
    ("max_repairs", -1),
    ("repair_refinement", 0.0),
    ("repair_refinement", 1.0),
    ("repair_refinement", 1.5),
]

VALID = [
    ("max_iterations", 1),
    ("max_time_s", 1e-3),
    ("range", None),
    ("range", 0.05),
    ("resolution", 0.999),
    ("simplify", False),
    ("shortcut_attempts", 0),
    ("max_repairs", 0),
    ("repair_refinement", 0.5),
]


@pytest.mark.parametrize("name, value", INVALID, ids=[f"{n}={v}" for n, v in INVALID])
def test_a_bad_value_is_refused_naming_its_field(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        FreeMotionSettings(**{name: value})
    with pytest.raises(ValueError, match=rf"^{name} must be"):  # replace validates too
        dataclasses.replace(FreeMotionSettings(), **{name: value})


@pytest.mark.parametrize("name, value", VALID, ids=[f"{n}={v}" for n, v in VALID])
def test_values_at_the_edges_are_accepted(name, value):
    assert getattr(FreeMotionSettings(**{name: value}), name) == value


def test_settings_are_frozen_values():
    settings = FreeMotionSettings()
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.max_iterations = 5
    assert settings == FreeMotionSettings() and hash(settings) == hash(FreeMotionSettings())
    assert dataclasses.replace(settings, max_repairs=2) != settings
