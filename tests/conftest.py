"""Shared fixtures: the paper scene, the Table-1 arm, Python's own SIGINT handler.

Paths (``ROOT``, ``SCENES``, ``ROBOTS``, ``DATA``) are constants in :mod:`tests.helpers`; test
modules import them from there, never from this file.
"""

from __future__ import annotations

import signal

import pytest

from tests.helpers import ROBOTS, SCENES


@pytest.fixture(scope="session")
def paper_scene():
    from swarmplan.scene import load_scene

    return load_scene(SCENES / "paper.toml")


@pytest.fixture(scope="session")
def table1_robot():
    from swarmplan.robot import Robot

    return Robot.from_urdf(ROBOTS / "table1_arm.urdf")


@pytest.fixture
def python_handles_sigint():
    """Python's own SIGINT handler for the length of a test (a runner started in the background
    of a non-interactive shell ignores SIGINT)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)
