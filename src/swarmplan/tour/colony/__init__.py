"""The ant colony solvers: ACS/MACO (the paper's Eq. 6–14), its settings and its two colonies.

* :mod:`~swarmplan.tour.colony.maco` — :func:`~swarmplan.tour.colony.maco.solve_maco`: the solve
  loop, the groups' bests (Eq. 12), their random exchange and the choice of path.
* :mod:`~swarmplan.tour.colony.maco_settings` — the parameters of a run,
  :class:`~swarmplan.tour.colony.maco_settings.MacoSettings`, and its presets.
* :mod:`~swarmplan.tour.colony.dense_colony` — the numpy colony on full (n, n) matrices.
* :mod:`~swarmplan.tour.colony.candidate_colony` — the candidate-list colony for big problems,
  with its compiled construction in :mod:`~swarmplan.tour.colony.candidate_acs` (numba).
* :mod:`~swarmplan.tour.colony.pheromone` — τ0 and the global update (Eq. 11, 13).

The colonies improve their ants' tours with the local searches of :mod:`swarmplan.tour.search`
(the arrow runs one way: nothing there imports a colony). The public names are re-exported by
:mod:`swarmplan.tour`.
"""
