"""`Viewer`: a meshcat visualizer with a server we own (or one we connect to) and a clean shutdown.

meshcat 0.3.2's own ``meshcat.Visualizer()`` starts ``meshcat.servers.zmqserver`` with its output
on pipes that nobody reads, serves HTTP on every interface, prints the URL on stdout, waits
without a time limit for a server that may never answer, and has no working ``close()``
(``ViewerWindow`` has no ``close``). :class:`Viewer` starts :mod:`swarmplan.viz.server` (the same
bridge, HTTP bound to 127.0.0.1) with its output in a log file, reads the URLs with a deadline,
connects to an existing server only after a bounded probe, sets send/receive time-outs on the
socket, and ends only the server process it started.

The server picks its own free ports (ZeroMQ from 6000 up, HTTP from 7000 up), so several viewers
can run at once.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import meshcat
import zmq

from swarmplan.errors import InputError, SwarmplanError

SOCKET_TIMEOUT_S = 30.0
"""Longest wait for the server to answer one command [s]."""


class ViewerError(SwarmplanError):
    """The meshcat server could not be started or stopped answering."""

    exit_code = 1


def _probe(zmq_url: str, timeout_s: float) -> str:
    """Ask a meshcat server for its web URL, giving up after ``timeout_s``."""
    socket = meshcat.visualizer.ViewerWindow.context.socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    try:
        socket.connect(zmq_url)
        socket.send(b"url")
        if not socket.poll(int(timeout_s * 1000), zmq.POLLIN):
            raise InputError(
                f"no meshcat server answered at {zmq_url} within {timeout_s:g} s "
                "(start one with `meshcat-server`, or leave out --zmq-url)",
                field="--zmq-url",
            )
        return socket.recv().decode("utf-8")
    except zmq.ZMQError as exc:
        raise InputError(f"cannot connect to {zmq_url}: {exc}", field="--zmq-url") from None
    finally:
        socket.close(linger=0)


class Viewer:
    """A meshcat visualizer on a local server.

    Use :meth:`start` (own server) or :meth:`connect` (existing server), then the drawing
    functions of :mod:`swarmplan.viz`; :meth:`close` (or a ``with`` block) ends a server that
    this viewer started. An open viewer is also closed at interpreter exit.

    Attributes:
        vis: The ``meshcat.Visualizer``.
        url: The browser URL of the viewer page.
        zmq_url: The server's ZeroMQ address.
        server: The server process when this viewer started it, else ``None``.
        log_path: The server's log file when this viewer started it.
    """

    def __init__(
        self,
        vis: meshcat.Visualizer,
        url: str,
        zmq_url: str,
        server: subprocess.Popen | None = None,
        log_path: Path | None = None,
    ) -> None:
        self.vis = vis
        self.url = url
        self.zmq_url = zmq_url
        self.server = server
        self.log_path = log_path
        self.robots: dict[str, object] = {}  # root path → pinocchio MeshcatVisualizer
        self._closed = False
        socket = vis.window.zmq_socket
        socket.setsockopt(zmq.RCVTIMEO, int(SOCKET_TIMEOUT_S * 1000))
        socket.setsockopt(zmq.SNDTIMEO, int(SOCKET_TIMEOUT_S * 1000))
        socket.setsockopt(zmq.LINGER, 0)
        atexit.register(self.close)

    # -- construction ---------------------------------------------------------------------
    @classmethod
    def start(cls, timeout_s: float = 20.0) -> Viewer:
        """Start a meshcat server on 127.0.0.1 and connect to it.

        Args:
            timeout_s: Longest wait for the server to report its addresses [s].

        Raises:
            ViewerError: If the server exits or does not report within ``timeout_s``.
        """
        fd, log_name = tempfile.mkstemp(prefix="swarmplan-meshcat-", suffix=".log")
        log_path = Path(log_name)
        env = dict(os.environ)
        package_root = str(Path(__file__).resolve().parents[2])  # the folder holding swarmplan/
        env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
        with os.fdopen(fd, "wb") as log:
            server = subprocess.Popen(
                [
                    sys.executable,
                    "-u",
                    "-m",
                    "swarmplan.viz.server",
                    "--parent-pid",
                    str(os.getpid()),
                ],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                start_new_session=True,
            )
        try:
            zmq_url, web_url = cls._wait_for_addresses(server, log_path, timeout_s)
            vis = cls._visualizer(zmq_url)
        except BaseException:
            cls._stop(server)
            raise
        return cls(vis, web_url, zmq_url, server, log_path)

    @classmethod
    def connect(cls, zmq_url: str, timeout_s: float = 5.0) -> Viewer:
        """Connect to a running meshcat server (``meshcat-server`` prints its ``zmq_url``).

        Raises:
            InputError: If nothing answers at ``zmq_url`` within ``timeout_s``.
        """
        _probe(zmq_url, timeout_s)
        vis = cls._visualizer(zmq_url)
        return cls(vis, vis.url(), zmq_url)

    @staticmethod
    def _visualizer(zmq_url: str) -> meshcat.Visualizer:
        # ViewerWindow prints the URL on stdout; keep stdout for the command's own output.
        with contextlib.redirect_stdout(io.StringIO()):
            return meshcat.Visualizer(zmq_url=zmq_url)

    @staticmethod
    def _wait_for_addresses(
        server: subprocess.Popen, log_path: Path, timeout_s: float
    ) -> tuple[str, str]:
        deadline = time.monotonic() + timeout_s
        while True:
            text = log_path.read_text(encoding="utf-8", errors="replace")
            zmq_match = re.search(r"^zmq_url=(\S+)$", text, re.MULTILINE)
            web_match = re.search(r"^web_url=(\S+)$", text, re.MULTILINE)
            if zmq_match and web_match:
                return zmq_match.group(1), web_match.group(1)
            if server.poll() is not None:
                tail = " | ".join(text.strip().splitlines()[-3:])
                raise ViewerError(
                    f"the meshcat server exited with status {server.returncode}: {tail}"
                )
            if time.monotonic() > deadline:
                raise ViewerError(f"the meshcat server did not start within {timeout_s:g} s")
            time.sleep(0.05)

    # -- use --------------------------------------------------------------------------------
    def __getitem__(self, path: str) -> meshcat.Visualizer:
        """The meshcat node at ``path`` (relative to the viewer root ``/meshcat``)."""
        return self.vis[path]

    def static_html(self) -> str:
        """The server's self-contained HTML page of the current scene (with its animation)."""
        return self.vis.static_html()

    def wait_for_interrupt(self, poll_s: float = 0.5) -> None:
        """Block until Ctrl+C, SIGTERM, or the end of the server process this viewer started."""

        def interrupt(signum: int, frame: object) -> None:
            raise KeyboardInterrupt

        in_main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGTERM, interrupt) if in_main else None
        try:
            with contextlib.suppress(KeyboardInterrupt):
                while self.server is None or self.server.poll() is None:
                    time.sleep(poll_s)
        finally:
            if in_main:
                signal.signal(signal.SIGTERM, previous)

    # -- shutdown ---------------------------------------------------------------------------
    @staticmethod
    def _stop(server: subprocess.Popen) -> None:
        if server.poll() is None:
            server.terminate()
            try:
                server.wait(timeout=5)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait(timeout=5)

    def close(self) -> None:
        """Close the connection and end the server process if this viewer started it."""
        if self._closed:
            return
        self._closed = True
        atexit.unregister(self.close)
        with contextlib.suppress(zmq.ZMQError):
            self.vis.window.zmq_socket.close(linger=0)
        if self.server is not None:
            self._stop(self.server)
            if self.log_path is not None:
                with contextlib.suppress(OSError):
                    self.log_path.unlink()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        owner = "own server" if self.server is not None else "external server"
        return f"Viewer({self.url!r}, {owner})"
