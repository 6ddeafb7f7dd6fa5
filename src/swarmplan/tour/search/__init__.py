"""Local search of tours: numpy 2-opt/Or-opt, and neighbour-list 2-opt/Or-opt/3-opt/LK (numba).

* :mod:`~swarmplan.tour.search.local_search` — the nearest-neighbour tour and the exact
  best-improvement 2-opt + Or-opt on (n, n) delta matrices (small problems, the baseline).
* :mod:`~swarmplan.tour.search.neighbours` — candidate lists: each target's k nearest unblocked
  neighbours (also what the candidate-list colony's ants choose among).
* :mod:`~swarmplan.tour.search.neighbour_search` — the scalable search's design and entry point,
  :func:`~swarmplan.tour.search.neighbour_search.neighbour_two_opt`; its compiled parts are the
  array tour and its logged 2-opt swaps (:mod:`~swarmplan.tour.search.array_tour`), 3-opt moves
  and Lin–Kernighan chains (:mod:`~swarmplan.tour.search.three_opt`) and the don't-look-bits
  loop (:mod:`~swarmplan.tour.search.dont_look`).

Nothing here imports :mod:`swarmplan.tour.colony`. The public names are re-exported by
:mod:`swarmplan.tour`.
"""
