"""One seeded, quiet OMPL RRT-Connect solve in the joint-limit box: the planner's only OMPL code.

:func:`rrt_connect` builds the OMPL objects (an ``ob.RealVectorStateSpace`` bounded by the joint
limits, its ``SpaceInformation`` with the caller's state check, the problem and the planner), solves
once and returns the waypoints; :func:`seed_for_solve` derives each solve's OMPL seed. The caller
(:mod:`~swarmplan.planner.motions.free_motion`) owns the checks, counters, budgets and repairs; its
docstring records why the space is a box and how the solves are made deterministic.

Decisions (OMPL 2.0.1, nanobind bindings; see NOTES.md for the evidence):

* **Quiet.** OMPL's log level is set to ``LOG_NONE`` for the duration of each OMPL solve and
  restored after (the wheel's default is ``LOG_DEBUG``). nanobind reports "leaked instances /
  types / functions" at exit when OMPL objects are still alive then. So every OMPL object is a
  local of one helper (:func:`rrt_connect`) that deletes them in ``finally``; the callbacks handed
  to OMPL refer only to plain Python state (the caller's query, :class:`OmplQuery`), never to OMPL
  objects; the state callback copies the OMPL state into numpy and drops it before calling
  ``is_valid``. An exception raised by ``is_valid`` inside OMPL is caught, ends the solve, and is
  re-raised by the caller once the OMPL objects are gone; its traceback then reaches only OMPL-free
  frames (a callback frame's ``f_back`` is the helper's frame, hence the explicit deletes).
* **Threads.** OMPL's seed generator and log level are process-global, so OMPL solves are
  serialised by a lock; concurrent calls are safe but do not run OMPL in parallel.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Protocol

import numpy as np

from swarmplan.io.interrupts import held_interrupts

if TYPE_CHECKING:
    from swarmplan.planner.motions.free_settings import FreeMotionSettings

# A Ctrl-C while the nanobind extension initialises aborts the process ("terminate called
# after throwing an instance of 'nanobind::python_error'", signal 6): hold it until OMPL is in.
with held_interrupts():
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

_OMPL_LOCK = threading.RLock()
_OMPL_SEED_MODULUS = 2_147_483_562  # seeds 1..2**31-2 (ranlux24_base reduces seeds mod 2147483563)


class OmplQuery(Protocol):
    """The plain Python state one solve reads and updates (no OMPL object).

    Attributes:
        lower: (nq,) lower joint limits [rad].
        upper: (nq,) upper joint limits [rad].
        settings: ``range`` (RRT-Connect's step) and ``max_iterations`` (per solve) are read.
        deadline: ``time.perf_counter()`` value after which the solve stops.
        iterations: RRT-Connect iterations so far; the termination predicate adds to it.
        error: What ``valid`` raised inside OMPL, set by the state callback (``None``: nothing).
    """

    lower: np.ndarray
    upper: np.ndarray
    settings: FreeMotionSettings
    deadline: float
    iterations: int
    error: BaseException | None

    def valid(self, q: np.ndarray) -> bool:
        """The (counted) state check of ``q`` (nq,) [rad]."""
        ...


def seed_for_solve(seed: int, solve: int) -> int:
    """The OMPL seed of solve number ``solve`` of a call with ``seed``, in 1..2147483562."""
    return 1 + int(np.random.SeedSequence([seed, solve]).generate_state(1)[0] % _OMPL_SEED_MODULUS)


def rrt_connect(
    a: np.ndarray, b: np.ndarray, resolution: float, ompl_seed: int, query: OmplQuery
) -> np.ndarray | None:
    """One seeded OMPL RRT-Connect solve; every OMPL object is local and dropped on return.

    Runs under the process-wide OMPL lock with OMPL's log silenced. The OMPL locals are deleted
    explicitly in ``finally``: a Python frame entered from OMPL (``is_valid``) has this frame as
    ``f_back``, so an exception raised there and kept by the caller keeps this frame, and would
    keep its OMPL objects alive until exit (nanobind then reports leaks).

    Args:
        a: (nq,) start configuration [rad].
        b: (nq,) goal configuration [rad].
        resolution: OMPL's state-validity-checking resolution (fraction of the joint-box diagonal).
        ompl_seed: Seed for OMPL's global seed generator (:func:`seed_for_solve`).
        query: The caller's state: limits, settings, state check, counters; an exception raised by
            its ``valid`` is left in ``query.error``.

    Returns:
        (M, nq) waypoints of the exact solution, or ``None`` (budget reached or error).
    """
    nq = a.size
    with _OMPL_LOCK, _quiet_ompl():
        space = bounds = si = start = goal = pdef = planner = status = states = None
        try:
            ou.RNG.setSeed(ompl_seed)  # re-seeds OMPL's global seed generator, before any object
            space = ob.RealVectorStateSpace(nq)
            bounds = ob.RealVectorBounds(nq)
            for i in range(nq):
                bounds.setLow(i, float(query.lower[i]))
                bounds.setHigh(i, float(query.upper[i]))
            space.setBounds(bounds)
            si = ob.SpaceInformation(space)
            si.setStateValidityChecker(_validity_checker(query, nq))
            si.setStateValidityCheckingResolution(resolution)
            si.setup()
            start = si.allocState()
            goal = si.allocState()
            start[0:nq] = a.tolist()
            goal[0:nq] = b.tolist()
            pdef = ob.ProblemDefinition(si)
            pdef.setStartAndGoalStates(start, goal)
            planner = og.RRTConnect(si)
            if query.settings.range is not None:
                planner.setRange(query.settings.range)
            planner.setProblemDefinition(pdef)
            planner.setup()
            status = planner.solve(ob.PlannerTerminationCondition(_termination(query)))
            if status.getStatus() != ob.PlannerStatus.EXACT_SOLUTION or query.error is not None:
                return None
            states = pdef.getSolutionPath().getStates()
            return np.array([s[0:nq] for s in states], dtype=np.float64)
        finally:
            del space, bounds, si, start, goal, pdef, planner, status, states


def _validity_checker(query: OmplQuery, nq: int) -> Callable[[ob.State], bool]:
    """The ``is_valid`` adapter given to OMPL (refers to ``query`` only, never to OMPL)."""

    def check(state: ob.State) -> bool:
        if query.error is not None:
            return False
        q = np.array(state[0:nq], dtype=np.float64)
        del state  # keep OMPL's state out of any traceback
        try:
            return query.valid(q)
        except BaseException as exc:
            query.error = exc
            return False

    return check


def _termination(query: OmplQuery) -> Callable[[], bool]:
    """The termination predicate given to OMPL: iteration budget, error, time cap."""
    budget = query.settings.max_iterations
    count = 0

    def terminate() -> bool:
        nonlocal count
        if count >= budget or query.error is not None or time.perf_counter() > query.deadline:
            return True
        count += 1
        query.iterations += 1
        return False

    return terminate


@contextlib.contextmanager
def _quiet_ompl() -> Iterator[None]:
    """Set OMPL's log level to LOG_NONE, restoring the previous level afterwards."""
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        yield
    finally:
        ou.setLogLevel(previous)
