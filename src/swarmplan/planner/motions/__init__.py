"""Motions: how the arm gets from one target to the next, checked as executed.

* :mod:`.edges` — the edge book: for a pair of targets, a line motion between some pair of
  their configurations (:mod:`.ladder`, :mod:`.line_tracking`, :mod:`.tracking`), else a free
  joint-space motion (:mod:`.free_motion` on OMPL's RRT-Connect, :mod:`.rrt_connect`,
  shortened by :mod:`.shortcut`);
* :mod:`.check` — the one check of every joint-space path (line, free, reconfigure, timed):
  the whole arm, and the end effector by the motion's kind;
* :mod:`.assemble` — the chosen configurations as the plan's checked motions.
"""
