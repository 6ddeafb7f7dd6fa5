"""The scene layer: the TOML schema, its units and sections, and the validated :class:`Scene`.

:func:`load_scene` reads a file once, validates it (one line naming the file and the field on
any problem) and converts it to SI; :meth:`Scene.build` makes the same scene from Python values
(:mod:`~swarmplan.scene.tables` writes them as the table a file would hold, and the same code
validates it). Nothing below this package (``collision/``, ``tour/``, ``ik/``) imports it; the
planner turns a scene into their inputs.
"""

from swarmplan.scene.load import Scene, load_scene
from swarmplan.scene.shapes import Box, Cylinder, Mesh, Obstacle, Sphere

__all__ = ["Box", "Cylinder", "Mesh", "Obstacle", "Scene", "Sphere", "load_scene"]
