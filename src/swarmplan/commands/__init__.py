"""Sub-commands of the ``swarmplan`` command line, one module each (see :mod:`swarmplan.cli`)."""
