"""meshcat viewer: the scene, the robot's URDF visuals, targets, tours, live progress, animation.

Typical use::

    from swarmplan import viz

    with viz.Viewer.start() as viewer:          # server on 127.0.0.1; viewer.url for the browser
        viz.show_scene(viewer, scene)           # robot at the start, obstacles, numbered targets
        viz.show_tour(viewer, scene, order, start_point=scene.robot.fk(scene.start))
        viz.animate(viewer, scene.robot, waypoints_rad, fps=30)
        viz.write_html(viewer, "out/plan.html")  # self-contained page, animation included

The viewer never feeds back into solving; progress reaches it through callbacks, e.g. a
:class:`LiveProgress` (throttled :func:`show_best_tour` and :func:`show_swarm_points`).
"""

from swarmplan.viz import _meshcat  # noqa: F401  (first: quiet meshcat import)
from swarmplan.viz.animation import AnimationSummary, animate, keyframe_indices
from swarmplan.viz.colors import (
    APPROACH_RGB,
    LIVE_TOUR_RGB,
    OBSTACLE_RGB,
    ROBOT_RGB,
    SWARM_RGB,
    TARGET_RGB,
    TOUR_RGB,
)
from swarmplan.viz.draw import (
    clear_live,
    set_camera,
    show_best_tour,
    show_obstacles,
    show_robot,
    show_scene,
    show_swarm_points,
    show_targets,
    show_tour,
    write_html,
)
from swarmplan.viz.live import LiveProgress
from swarmplan.viz.replay import COLLIDING_RGB, PlanReplay, load_plan_replay, show_plan
from swarmplan.viz.viewer import Viewer, ViewerError

__all__ = [
    "APPROACH_RGB",
    "COLLIDING_RGB",
    "LIVE_TOUR_RGB",
    "OBSTACLE_RGB",
    "ROBOT_RGB",
    "SWARM_RGB",
    "TARGET_RGB",
    "TOUR_RGB",
    "AnimationSummary",
    "LiveProgress",
    "PlanReplay",
    "Viewer",
    "ViewerError",
    "animate",
    "clear_live",
    "keyframe_indices",
    "load_plan_replay",
    "set_camera",
    "show_best_tour",
    "show_obstacles",
    "show_plan",
    "show_robot",
    "show_scene",
    "show_swarm_points",
    "show_targets",
    "show_tour",
    "write_html",
]
