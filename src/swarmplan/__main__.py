"""``python -m swarmplan``: the command line, the same as the ``swarmplan`` script."""

from swarmplan.cli import run

if __name__ == "__main__":
    run()
