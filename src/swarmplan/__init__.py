"""swarmplan: robot-arm task planning on Pinocchio and URDF.

Order target points into the shortest obstacle-free tour with a multigroup ant colony (MACO),
solve each target's inverse kinematics with quantum-behaved PSO (QPSO), and check the whole arm
against the obstacles along every motion.

Internal units are SI (metres, radians); a scene file declares its own length unit and every
output uses it. The small API::

    import swarmplan

    scene = swarmplan.load_scene("scenes/paper.toml")   # or swarmplan.Scene.build(...)
    result = swarmplan.plan(scene, seed=0)              # a frozen swarmplan.Plan
    swarmplan.write_plan(result, "out/paper")           # plan.json, CSVs, plots

The names below are imported on first use (PEP 562), so ``import swarmplan.cli`` stays light:
the command line starts handling Ctrl-C before Pinocchio, numpy or trimesh load.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmplan.errors import InfeasibleError, SceneError, SwarmplanError
from swarmplan.lazy import lazy_names

if TYPE_CHECKING:
    from swarmplan.planner import Motion, Plan, plan, write_plan
    from swarmplan.robot import Robot
    from swarmplan.scene import Box, Cylinder, Mesh, Scene, Sphere, load_scene

__all__ = [
    "Box",
    "Cylinder",
    "InfeasibleError",
    "Mesh",
    "Motion",
    "Plan",
    "Robot",
    "Scene",
    "SceneError",
    "Sphere",
    "SwarmplanError",
    "load_scene",
    "plan",
    "write_plan",
]
__version__ = "0.1.0"

_LAZY = {
    "Box": "swarmplan.scene",
    "Cylinder": "swarmplan.scene",
    "Mesh": "swarmplan.scene",
    "Motion": "swarmplan.planner",
    "Plan": "swarmplan.planner",
    "Robot": "swarmplan.robot",
    "Scene": "swarmplan.scene",
    "Sphere": "swarmplan.scene",
    "load_scene": "swarmplan.scene",
    "plan": "swarmplan.planner",
    "write_plan": "swarmplan.planner",
}

__getattr__, __dir__ = lazy_names(globals(), _LAZY)
