"""Independent verification of swarmplan plans: a random scene generator and a plan checker.

Nothing in this package imports swarmplan. It reads scene files and plan.json as data, parses
URDFs with ``xml.etree``, does its own forward kinematics in numpy and its own collision
geometry with coal, so a bug in the planner cannot hide behind the same bug in its check.
"""
