"""Report: what a plan says about itself — problems, summary, plan.json, CSV tables, plots.

* :mod:`.problems` — why a plan is not complete and clear, one line each;
* :mod:`.plan_json` — plan.json, the Table-2/Table-3 CSVs, the plots and the terminal summary;
* :mod:`.trajectory_report` — trajectory.csv, trajectory.png and the trajectory's summary.
"""
