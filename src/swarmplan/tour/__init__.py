"""Target ordering: the tour problem and its solvers (MACO/ACS, Held–Karp, 2-opt/Or-opt).

Build a :class:`TourProblem` (a distance matrix with blocked pairs at infinity), then call one
solver; each returns a frozen :class:`TourResult`::

    problem = TourProblem(lengths, closed=True, first=0)   # or planner.world.tour_problem(scene)
    result = solve_maco(problem, MacoSettings.preset("tuned"), seed=1)
    optimum = solve_exact(problem)

Layout: the problem (:mod:`~swarmplan.tour.problem`), the result (:mod:`~swarmplan.tour.result`),
Held–Karp (:mod:`~swarmplan.tour.exact`) and LKH-3 through elkai (:mod:`~swarmplan.tour.lkh`) sit
here; the ant colonies in :mod:`swarmplan.tour.colony`, the local searches (numpy 2-opt/Or-opt,
neighbour-list 2-opt/Or-opt/3-opt/Lin–Kernighan) in :mod:`swarmplan.tour.search`. Imports run one
way: ``colony`` → ``search`` → ``problem``/``result``.
"""

from swarmplan.tour.colony.maco import MacoSettings, solve_maco
from swarmplan.tour.exact import MAX_EXACT_NODES, solve_exact
from swarmplan.tour.lkh import lkh_available, reference_length, solve_lkh
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult
from swarmplan.tour.search.local_search import nearest_neighbour, solve_two_opt, two_opt

__all__ = [
    "MAX_EXACT_NODES",
    "MacoSettings",
    "TourProblem",
    "TourResult",
    "lkh_available",
    "nearest_neighbour",
    "reference_length",
    "solve_exact",
    "solve_lkh",
    "solve_maco",
    "solve_two_opt",
    "two_opt",
]
