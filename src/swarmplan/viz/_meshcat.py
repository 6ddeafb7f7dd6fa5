"""Import meshcat once, hiding its import-time DeprecationWarning about ``zmq.eventloop.ioloop``.

``swarmplan.viz`` imports this module before anything else, so every later ``import meshcat``
finds it loaded.
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    warnings.filterwarnings("ignore", message=r"zmq\.eventloop\.ioloop is deprecated")
    import meshcat
    import meshcat.servers.zmqserver  # noqa: F401
