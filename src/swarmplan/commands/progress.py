"""Progress of long commands on stderr: a bar per stage on a terminal, plain lines in a log.

:class:`StageProgress` consumes the planner's callback ``progress(stage, info)``
(:data:`swarmplan.planner.stages.Progress`) and the commands' own loops through the same events:

* ``{"event": "start"}`` — a stage begins;
* ``{"event": "step", "done": k, "total": n}`` — ``k`` of ``n`` steps of the stage are done;
* ``{"event": "done", "seconds": s}`` — the stage ended after ``s`` seconds;
* ``{"event": "blocked", "edges": [...]}`` — the planner blocks edges and orders again.

Other events (a live viewer's tours and swarms) are ignored here.

Where it goes: on a terminal (stderr is a TTY) a tqdm bar per stage. Off a terminal nothing
at all unless asked (``--progress``): the command line's contract is one stderr line on exit 1
and 2, so a log stays clean by default. Asked, it writes plain lines — a stage's start, at most
one line per :data:`LINE_INTERVAL_S` within it, and its end. Never stdout: ``--json`` output
stays parseable.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

LINE_INTERVAL_S = 5.0
"""Least time between two plain progress lines of one stage [s]."""


class StageProgress:
    """Turn progress events into bars (terminal) or plain lines (``--progress``) on stderr.

    Args:
        prefix: What starts each plain line, e.g. ``"swarmplan plan"``.
        lines: Write plain lines when the stream is not a terminal (``--progress``).
        stream: Where to write (default: ``sys.stderr`` at the time of the call).
        interval_s: Least time between two step lines of one stage [s].
        clock: Monotonic clock [s] (tests pass their own).
        tty: Whether the stream is a terminal (default: ask the stream).
        bar_interval_s: Least time between two redraws of a bar [s] (tqdm's ``mininterval``).
    """

    def __init__(
        self,
        prefix: str,
        lines: bool = False,
        stream: TextIO | None = None,
        interval_s: float = LINE_INTERVAL_S,
        clock: Callable[[], float] = time.monotonic,
        tty: bool | None = None,
        bar_interval_s: float = 0.1,
    ) -> None:
        self.prefix = prefix
        self.bar_interval_s = bar_interval_s
        self.stream = stream if stream is not None else sys.stderr
        if tty is None:
            isatty = getattr(self.stream, "isatty", None)
            tty = bool(isatty()) if callable(isatty) else False
        self.mode = "bars" if tty else ("lines" if lines else "off")
        self.interval_s = interval_s
        self.clock = clock
        self._bars: dict[str, Any] = {}
        self._started: dict[str, float] = {}
        self._last_line: dict[str, float] = {}

    @property
    def enabled(self) -> bool:
        """Whether anything is written at all."""
        return self.mode != "off"

    # -- the planner's callback -------------------------------------------------------------
    def __call__(self, stage: str, info: dict) -> None:
        """Handle one event of ``stage`` (see the module docstring)."""
        if self.mode == "off":
            return
        event = info.get("event")
        if event == "start":
            self.start(stage)
        elif event == "step":
            self.step(stage, int(info.get("done", 0)), info.get("total"))
        elif event == "done":
            self.done(stage, info.get("seconds"))
        elif event == "blocked":
            edges = info.get("edges")
            self._write(f"[{stage}] the arm cannot follow edges {edges}; ordering again")

    # -- the commands' own loops ------------------------------------------------------------
    def start(self, stage: str, total: int | None = None) -> None:
        """A stage begins (``total`` steps, when known)."""
        if self.mode == "off":
            return
        now = self.clock()
        self._started[stage] = now
        self._last_line[stage] = now
        if self.mode == "bars":
            from tqdm import tqdm

            self._close_bar(stage)
            self._bars[stage] = tqdm(
                total=total,
                desc=stage,
                file=self.stream,
                leave=False,
                dynamic_ncols=True,
                mininterval=self.bar_interval_s,
            )
        else:
            self._write(f"[{stage}] started" + (f" ({total} steps)" if total else ""))

    def step(self, stage: str, done: int, total: int | None = None) -> None:
        """``done`` of ``total`` steps of ``stage`` are finished."""
        if self.mode == "off":
            return
        if stage not in self._started:
            self.start(stage, total)
        if self.mode == "bars":
            bar = self._bars.get(stage)
            if bar is not None:
                if total is not None and bar.total != total:
                    bar.total = total
                bar.update(max(0, done - bar.n))
            return
        now = self.clock()
        if now - self._last_line.get(stage, now) < self.interval_s:
            return
        self._last_line[stage] = now
        elapsed = now - self._started[stage]
        share = f" ({100.0 * done / total:.0f} %)" if total else ""
        of = f"/{total}" if total else ""
        self._write(f"[{stage}] {done}{of}{share}, {elapsed:.0f} s")

    def done(self, stage: str, seconds: float | None = None) -> None:
        """The stage ended (after ``seconds``, default: since its start)."""
        if self.mode == "off":
            return
        started = self._started.pop(stage, None)
        self._last_line.pop(stage, None)
        if seconds is None:
            seconds = self.clock() - started if started is not None else 0.0
        self._close_bar(stage)
        self._write(f"[{stage}] done in {float(seconds):.1f} s")

    def close(self) -> None:
        """Close every open bar (call on every exit path)."""
        for stage in list(self._bars):
            self._close_bar(stage)

    def __enter__(self) -> StageProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- output -----------------------------------------------------------------------------
    def _close_bar(self, stage: str) -> None:
        bar = self._bars.pop(stage, None)
        if bar is not None:
            bar.close()

    def _write(self, text: str) -> None:
        line = f"{self.prefix}: {text}"
        if self._bars:
            from tqdm import tqdm

            tqdm.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)


def add_progress_option(parser: Any) -> None:
    """Add ``--progress`` to a sub-command's parser."""
    parser.add_argument(
        "--progress",
        action="store_true",
        help="print progress lines on stderr even when it is not a terminal (a log); on a "
        "terminal a progress bar is shown anyway",
    )
