"""Ctrl-C that is never lost: hold SIGINT across code that would swallow KeyboardInterrupt.

Some libraries guard their optional imports with ``except BaseException`` (trimesh does), so a
Ctrl-C that arrives while they are imported is caught and lost, and the command runs on.
:func:`held_interrupts` replaces the SIGINT handler for the length of a block, remembers a
Ctrl-C that arrives meanwhile and raises :class:`KeyboardInterrupt` when the block ends.
:func:`import_guarded` imports a module that way.
"""

from __future__ import annotations

import importlib
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType


@contextmanager
def held_interrupts() -> Iterator[None]:
    """Hold Ctrl-C during the block; raise :class:`KeyboardInterrupt` after it if one came.

    Outside the main thread, or when SIGINT is not handled by Python's default handler (a
    caller of ours installed its own), the block runs unchanged.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if previous is not signal.default_int_handler:
        yield
        return
    received: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if received:
        raise KeyboardInterrupt


def import_guarded(name: str) -> ModuleType:
    """Import ``name`` with Ctrl-C held (see :func:`held_interrupts`); cached after the first."""
    import sys

    module = sys.modules.get(name)
    if module is not None:
        return module
    with held_interrupts():
        return importlib.import_module(name)
