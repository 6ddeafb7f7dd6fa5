"""Timing: the plan's motions time-parametrised under the joint limits (TOPP-RA).

* :mod:`.trajectory` — the trajectory stage: every motion timed, smooth paths re-checked;
* :mod:`.methods` — one motion's timing methods (TOPP-RA spline and blend, rest at corners);
* :mod:`.timed_motion`, :mod:`.law`, :mod:`.toppra_paths`, :mod:`.toppra_run` — the timed
  motion, its timing law, the geometric paths and the TOPP-RA run.
"""
