"""swarmplan: robot-arm task planning on Pinocchio and URDF.

Order target points into the shortest obstacle-free tour with a multigroup ant colony (MACO),
solve each target's inverse kinematics with quantum-behaved PSO (QPSO), and check the whole arm
against the obstacles along every motion.

Internal units are SI (metres, radians); a scene file declares its own length unit and every
output uses it.

The names below are imported on first use (PEP 562), so ``import swarmplan.cli`` stays light:
the command line starts handling Ctrl-C before Pinocchio, numpy or trimesh load.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from swarmplan.errors import InfeasibleError, SceneError, SwarmplanError

if TYPE_CHECKING:
    from swarmplan.robot import Robot
    from swarmplan.scene import Scene, load_scene

__all__ = ["InfeasibleError", "Robot", "Scene", "SceneError", "SwarmplanError", "load_scene"]
__version__ = "0.1.0"

_LAZY = {"Robot": "swarmplan.robot", "Scene": "swarmplan.scene", "load_scene": "swarmplan.scene"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'swarmplan' has no attribute {name!r}")
