"""swarmplan.io.worker_pool: workers that leave Ctrl-C to the parent and never outlive it."""

from __future__ import annotations

import os
import signal
import time
from concurrent.futures import as_completed

import pytest

from swarmplan.io.worker_pool import spawned_pool


def _blocked_signals() -> list[int]:
    return sorted(signal.pthread_sigmask(signal.SIG_BLOCK, []))


def _pid_after(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as stat:  # a zombie no longer runs
        return stat.read().rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.slow  # two spawned interpreters
def test_workers_block_ctrl_c_and_the_parent_does_not():
    with spawned_pool(2) as pool:
        masks = [f.result() for f in as_completed(pool.submit(_blocked_signals) for _ in range(4))]
    assert all(signal.SIGINT in mask for mask in masks)
    assert signal.SIGINT not in _blocked_signals()


@pytest.mark.slow  # two spawned interpreters
def test_an_exception_in_the_block_terminates_the_workers():
    with pytest.raises(KeyboardInterrupt), spawned_pool(2) as pool:
        pids = {pool.submit(_pid_after, 0.2).result() for _ in range(3)}
        pool.submit(_pid_after, 60.0)  # still running when the block is left
        time.sleep(0.3)
        raise KeyboardInterrupt
    assert pids and not any(_alive(pid) for pid in pids)
