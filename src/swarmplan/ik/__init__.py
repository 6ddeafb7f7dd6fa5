"""Inverse kinematics: the paper's least-movement cost (Eq. 5), QPSO, PSO, DLS, sequences.

Build an :class:`IKProblem`, solve it with :func:`solve_qpso`, :func:`solve_pso` or
:func:`solve_dls` (all return an :class:`IKResult`), or chain a whole target list with
:func:`solve_sequence`.
"""

from swarmplan.ik.dls import DLSSettings, solve_dls
from swarmplan.ik.problem import ClearanceFn, IKCost, IKProblem
from swarmplan.ik.pso import PSOSettings, solve_pso
from swarmplan.ik.qpso import QPSOSettings, solve_qpso
from swarmplan.ik.refine import RefineSettings
from swarmplan.ik.result import IKResult
from swarmplan.ik.sequence import SequenceResult, SequenceStep, SolverSettings, solve_sequence

__all__ = [
    "ClearanceFn",
    "DLSSettings",
    "IKCost",
    "IKProblem",
    "IKResult",
    "PSOSettings",
    "QPSOSettings",
    "RefineSettings",
    "SequenceResult",
    "SequenceStep",
    "SolverSettings",
    "solve_dls",
    "solve_pso",
    "solve_qpso",
    "solve_sequence",
]
