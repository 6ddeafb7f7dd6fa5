"""Reading input files safely and writing output files atomically.

Reading: :func:`read_file_bytes` refuses what is not a regular file (a FIFO would block,
``/dev/zero`` would never end) or is larger than a bound, before opening it.

Writing: every output goes to a temporary file in its own folder and is renamed into place
(:func:`os.replace`, atomic on POSIX), so a reader never sees half a file and a failed write
(disk full, ``ulimit -f``, Ctrl-C) leaves the previous file intact. :class:`OutputSet` stages
several outputs and renames them together, the one named last (``plan.json``) last, so that its
presence means the whole set is complete. A failure names the file it was writing.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

from swarmplan.errors import InputError

MAX_FILE_BYTES = 10 * 1024 * 1024
"""Largest scene or DH file read [bytes] (10 MiB; the largest shipped scene is a few kB)."""


def read_file_bytes(
    path: Path,
    error: type[InputError] = InputError,
    max_bytes: int = MAX_FILE_BYTES,
    what: str = "a TOML file",
) -> bytes:
    """Read a whole input file, refusing what is not a regular file or is too large.

    The file is checked before it is opened (opening a FIFO would block, reading /dev/zero
    would never end).

    Args:
        path: The file.
        error: The error class to raise.
        max_bytes: Largest size accepted.
        what: What the file should be, for the messages.

    Raises:
        InputError: (or ``error``) one line naming the file.
    """
    where = str(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise error("file not found", file=where) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", file=where) from None
    if stat.S_ISDIR(info.st_mode):
        raise error(f"is a directory, expected {what}", file=where)
    if not stat.S_ISREG(info.st_mode):
        raise error(f"is not a regular file (a device, FIFO or socket); give {what}", file=where)
    limit = f"the {max_bytes / 2**20:g} MiB allowed"
    if info.st_size > max_bytes:
        raise error(f"is {info.st_size / 2**20:.1f} MiB, more than {limit}", file=where)
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", file=where) from None
    if len(data) > max_bytes:  # grew since the stat
        raise error(f"is more than {limit}", file=where)
    return data


def _named(exc: OSError, path: Path) -> OSError:
    """The same OS error naming ``path`` (not the temporary file, which means nothing to a user).

    A failed ``write`` (e.g. EFBIG under ``ulimit -f``) names no file at all.
    """
    return type(exc)(exc.errno, exc.strerror or str(exc), str(path))


def _temporary(path: Path) -> Path:
    # The suffix stays last (".plan.x1y2.tmp.json"): writers that infer the format from it
    # (matplotlib's savefig) write the right one.
    fd, name = tempfile.mkstemp(
        prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
    )
    os.close(fd)
    return Path(name)


def _refuse_special(path: Path) -> None:
    """Refuse to replace a device, FIFO, socket or folder with a file.

    ``-o /dev/null`` run as root would otherwise replace the system's /dev/null. A symbolic
    link is replaced, never followed.
    """
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as exc:
        raise _named(exc, path) from None
    if stat.S_ISREG(mode) or stat.S_ISLNK(mode):
        return
    kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file (a device, FIFO or socket)"
    raise OSError(errno.EEXIST, f"is {kind}; give the path of a file to write", str(path))


def stage(path: Path, write: Callable[[Path], None]) -> Path:
    """Write ``path``'s new content to a temporary file beside it with ``write(tmp)``.

    Returns:
        The temporary file (rename it with :func:`os.replace`, or delete it).

    Raises:
        OSError: Naming ``path`` when the write fails (the temporary file is removed), or
            when ``path`` is a device, FIFO, socket or folder.
    """
    _refuse_special(path)
    try:
        tmp = _temporary(path)
    except OSError as exc:
        raise _named(exc, path) from None
    try:
        write(tmp)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError):
            raise _named(exc, path) from None
        raise
    return tmp


def write_text(path: str | Path, text: str) -> Path:
    """Write a text file (UTF-8) atomically; see the module docstring."""
    return write_with(Path(path), lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write a binary file atomically."""
    return write_with(Path(path), lambda tmp: tmp.write_bytes(data))


def write_with(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Write ``path`` atomically with ``write(tmp)`` (e.g. a figure's ``savefig``)."""
    path = Path(path)
    tmp = stage(path, write)
    try:
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise _named(exc, path) from None
    return path


class OutputSet:
    """Several outputs of one run, staged one by one and renamed into place together.

    Use as a context manager: :meth:`add` stages each output (written to a temporary file at
    once); leaving the block without an error renames them in the order added, so add the file
    whose presence means "complete" (``plan.json``) last. On an error or Ctrl-C inside the
    block nothing is renamed and the temporary files are removed: the previous outputs stay as
    they were.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []

    def add(self, path: str | Path, write: Callable[[Path], None]) -> Path:
        """Stage ``path``, written by ``write(tmp)``; return ``path``."""
        path = Path(path)
        self._staged.append((stage(path, write), path))
        return path

    def add_text(self, path: str | Path, text: str) -> Path:
        """Stage a UTF-8 text file."""
        return self.add(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))

    def _discard(self) -> None:
        for tmp, _ in self._staged:
            with contextlib.suppress(OSError):
                tmp.unlink()
        self._staged.clear()

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is not None:
            self._discard()
            return
        try:
            for tmp, path in self._staged:
                try:
                    os.replace(tmp, path)
                except OSError as exc:
                    raise _named(exc, path) from None
        finally:
            self._discard()
