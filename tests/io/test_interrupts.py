"""Ctrl-C inside a block (issue 13, item 8): :func:`swarmplan.io.interrupts.held_interrupts`
keeps a Ctrl-C that arrives inside its block and raises it after. The command line's exit 130
is tested in ``tests/commands/test_ctrl_c.py``.
"""

from __future__ import annotations

import os
import signal
import time

import pytest

from swarmplan.io.interrupts import held_interrupts

pytestmark = pytest.mark.usefixtures("python_handles_sigint")  # in this process too


def test_held_interrupts_raise_after_the_block():
    done = []
    with pytest.raises(KeyboardInterrupt), held_interrupts():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        done.append("the block ran to its end")
    assert done == ["the block ran to its end"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
