"""The process's contact with the outside: files, JSON and Ctrl-C.

* :mod:`~swarmplan.io.files` — reading input files safely (regular files of bounded size) and
  writing output sets atomically (temporary files renamed into place, plan.json last);
* :mod:`~swarmplan.io.strict_json` — JSON without ``NaN``/``Infinity`` for every file and
  ``--json`` output, and the one reader of a plan.json
  (:func:`~swarmplan.io.strict_json.read_plan_json`);
* :mod:`~swarmplan.io.interrupts` — holding Ctrl-C across imports that would swallow it.

Every layer may use these (the scene loader reads files, the report writes them); they import
nothing of swarmplan's but :mod:`swarmplan.errors`.
"""
