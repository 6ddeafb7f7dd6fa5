"""One seed tree for a plan: every random stream is spawned from one ``SeedSequence``.

The root is ``SeedSequence([order seed, ik seed, run seed])``: the scene's ``[order] seed`` and
``[ik] seed`` and the plan's ``--seed``, as separate words, so no two different triples share a
stream (before, ``[ik] seed = 1`` with ``--seed 0`` planned the same as ``0`` with ``1``). A stage
asks for its stream by name and keys (a target index, an edge, a try), so adding a stream never
shifts another, and the same plan comes out in any process and for any number of workers.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

Key = int | str
"""A stream key: a name (hashed with CRC-32) or a non-negative integer."""


def _word(key: Key) -> int:
    if isinstance(key, str):
        return zlib.crc32(key.encode())
    if key < 0:
        raise ValueError(f"a seed key must be a non-negative integer or a name, got {key}")
    return int(key)


@dataclass(frozen=True)
class Seeds:
    """The seed tree of one plan.

    Attributes:
        order: The scene's ``[order] seed``.
        ik: The scene's ``[ik] seed``.
        run: The plan's seed (``--seed``).
    """

    order: int = 0
    ik: int = 0
    run: int = 0

    def sequence(self, *keys: Key) -> np.random.SeedSequence:
        """The ``SeedSequence`` of the stream named by ``keys``."""
        return np.random.SeedSequence([self.order, self.ik, self.run, *map(_word, keys)])

    def seed(self, *keys: Key) -> int:
        """A 32-bit seed for the stream named by ``keys`` (for solvers that take an int)."""
        return int(self.sequence(*keys).generate_state(1)[0])

    def rng(self, *keys: Key) -> np.random.Generator:
        """A numpy generator on the stream named by ``keys``."""
        return np.random.default_rng(self.sequence(*keys))
