"""Worker processes that leave Ctrl-C to the parent and never outlive it.

A terminal sends Ctrl-C (SIGINT) to every process of its foreground group: the command and
its workers. A worker that takes it prints its own traceback; a pool that is shut down without
waiting leaves its workers running their current task after the command exits. So
:func:`spawned_pool`:

* starts its workers with SIGINT *blocked* (the signal mask survives fork and exec, and a
  blocked signal is never delivered), so the parent alone handles a Ctrl-C, from the first
  instruction of each worker on; a Ctrl-C that reaches the parent while the workers start is
  held and raised once they are up;
* on any exception in its block (Ctrl-C, a worker's error) terminates the workers (SIGTERM) and
  joins them before the exception goes on; on a normal end it lets the queued work finish and
  joins them.

Workers are *spawned* (a fresh interpreter, never a fork: coal and Pinocchio run OpenMP thread
pools, which do not survive a fork). The block gets a :class:`PoolExecutor`, a
``concurrent.futures`` executor over the pool, so code written for an executor (the study also
takes Dask's) runs on it unchanged. An initializer that raises makes the pool start the worker
again and again (multiprocessing's behaviour): give it only work that cannot fail on a scene
that loaded.
"""

from __future__ import annotations

import gc
import multiprocessing
import multiprocessing.pool
import signal
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, InvalidStateError
from contextlib import contextmanager, suppress
from multiprocessing import resource_tracker
from typing import Any


class PoolExecutor(Executor):
    """A ``concurrent.futures`` executor that runs calls on a :class:`multiprocessing.pool.Pool`.

    Cancelling a future that has not started keeps its result from being recorded; the call
    itself still runs unless the pool is terminated (which :func:`spawned_pool` does on an
    exception).
    """

    def __init__(self, pool: multiprocessing.pool.Pool) -> None:
        self._pool = pool

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        """Queue ``fn(*args, **kwargs)`` on a worker; its future settles when it returns."""
        future: Future = Future()
        self._pool.apply_async(
            fn,
            args,
            kwargs,
            callback=lambda value: _settle(future, future.set_result, value),
            error_callback=lambda exc: _settle(future, future.set_exception, exc),
        )
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Nothing to do: :func:`spawned_pool` owns the workers' lifetime."""


def _settle(future: Future, setter: Callable[[Any], None], value: Any) -> None:
    """Set a future's outcome from the pool's result thread, unless it was cancelled."""
    with suppress(InvalidStateError):  # cancelled meanwhile: nobody waits for it
        setter(value)


@contextmanager
def spawned_pool(
    processes: int,
    initializer: Callable[..., None] | None = None,
    initargs: tuple = (),
) -> Iterator[PoolExecutor]:
    """A pool of ``processes`` spawned workers for the block (see the module's docstring).

    Args:
        processes: Worker processes (at least 1).
        initializer: Called in each worker once, as ``initializer(*initargs)``.
        initargs: Its arguments (pickled).

    Yields:
        An executor over the pool.
    """
    context = multiprocessing.get_context("spawn")
    pool: multiprocessing.pool.Pool | None = None
    executor: PoolExecutor | None = None
    # started first: starting it unblocks SIGINT (multiprocessing.resource_tracker)
    resource_tracker.ensure_running()
    try:
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            pool = context.Pool(processes, initializer, initargs)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)  # a held Ctrl-C is raised here
        executor = PoolExecutor(pool)
        yield executor
    except BaseException:
        if pool is not None:
            pool.terminate()
            pool.join()
            # Free the pool's semaphores now: the command may leave by os._exit (exit 130),
            # and the resource tracker would report the ones left as leaked.
            if executor is not None:
                executor._pool = None
            pool = None
            gc.collect()
        raise
    pool.close()
    pool.join()
