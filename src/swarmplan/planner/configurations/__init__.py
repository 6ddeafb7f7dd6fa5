"""Configurations: each target's set of whole-arm-clear IK solutions, and the paper's chain.

* :mod:`.sets` — one target's configuration set (QPSO from several anchors, self-motion
  sampling, clearance rescue);
* :mod:`.parallel` — the sets of many targets, in worker processes;
* :mod:`.chain` — the paper's least-movement chain in tour order, and its clearance rescue.
"""
