"""A meshcat server bound to 127.0.0.1 only: ``python -m swarmplan.viz.server [--parent-pid P]``.

meshcat 0.3.2's ``meshcat.servers.zmqserver`` binds ZeroMQ to 127.0.0.1 but lets Tornado serve
HTTP on every interface. This entry point runs the same bridge with the HTTP listener bound to
the loopback address, and prints ``zmq_url=…`` and ``web_url=…`` lines like meshcat's server.

With ``--parent-pid`` the server stops by itself once that process is gone (checked every
second), so a viewer killed without cleanup does not leave its server running.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys

import tornado.ioloop
from meshcat.servers.zmqserver import ZMQWebSocketBridge

HOST = "127.0.0.1"


class LocalBridge(ZMQWebSocketBridge):
    """meshcat's ZeroMQ↔WebSocket bridge with its web server on :data:`HOST` only."""

    def make_app(self):  # a tornado Application
        """Build the Tornado app; its ``listen`` binds to :data:`HOST`."""
        app = super().make_app()
        listen = app.listen

        def listen_local(port: int, **kwargs: object) -> object:
            return listen(port, address=HOST, **kwargs)

        app.listen = listen_local
        return app


def main(argv: list[str] | None = None) -> int:
    """Run the server until interrupted or until the parent process is gone."""
    parser = argparse.ArgumentParser(prog="python -m swarmplan.viz.server")
    parser.add_argument("--parent-pid", type=int, help="stop when this process has ended")
    args = parser.parse_args(argv)
    bridge = LocalBridge(host=HOST)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    if args.parent_pid:

        def check_parent() -> None:
            if os.getppid() != args.parent_pid:
                bridge.ioloop.stop()

        tornado.ioloop.PeriodicCallback(check_parent, 1000).start()
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
