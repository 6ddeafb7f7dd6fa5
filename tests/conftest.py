"""Shared fixtures: the repository paths and the paper scene."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
ROBOTS = ROOT / "robots"


@pytest.fixture(scope="session")
def paper_scene():
    from swarmplan.scene import load_scene

    return load_scene(SCENES / "paper.toml")


@pytest.fixture(scope="session")
def table1_robot():
    from swarmplan.robot import Robot

    return Robot.from_urdf(ROBOTS / "table1_arm.urdf")
