"""swarmplan: robot-arm task planning on Pinocchio and URDF.

Order target points into the shortest obstacle-free tour with a multigroup ant colony (MACO),
solve each target's inverse kinematics with quantum-behaved PSO (QPSO), and check the whole arm
against the obstacles along every motion.

Internal units are SI (metres, radians); a scene file declares its own length unit and every
output uses it.
"""

from swarmplan.errors import InfeasibleError, SceneError, SwarmplanError
from swarmplan.robot import Robot
from swarmplan.scene import Scene, load_scene

__all__ = ["InfeasibleError", "Robot", "Scene", "SceneError", "SwarmplanError", "load_scene"]
__version__ = "0.1.0"
