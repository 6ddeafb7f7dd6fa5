"""The plan's seed tree: distinct streams, no aliasing between the scene's seeds and --seed."""

from __future__ import annotations

import numpy as np
import pytest

from swarmplan.planner.seeds import Seeds


def test_scene_seed_and_run_seed_do_not_alias():
    # before the seed tree, [ik] seed = 1 with --seed 0 planned the same as 0 with 1
    assert Seeds(ik=1, run=0).seed("chain") != Seeds(ik=0, run=1).seed("chain")
    assert Seeds(order=1, run=0).seed("order") != Seeds(order=0, run=1).seed("order")
    assert Seeds(order=1).seed("order") != Seeds(ik=1).seed("order")


def test_streams_are_reproducible_and_distinct():
    seeds = Seeds(order=3, ik=5, run=7)
    assert seeds.seed("set", 4, 2) == Seeds(order=3, ik=5, run=7).seed("set", 4, 2)
    drawn = {seeds.seed(name, i) for name in ("set", "rescue", "free") for i in range(50)}
    assert len(drawn) == 150  # 32-bit words: a collision among 150 has probability ~3e-6
    np.testing.assert_array_equal(seeds.rng("x", 1).random(5), seeds.rng("x", 1).random(5))
    assert not np.array_equal(seeds.rng("x", 1).random(5), seeds.rng("x", 2).random(5))


def test_a_stream_is_numpy_seedsequence_of_the_words():
    # the documented derivation, recomputed here: [order, ik, run, *keys], names as CRC-32
    import zlib

    words = [3, 5, 7, zlib.crc32(b"set"), 4]
    expected = int(np.random.SeedSequence(words).generate_state(1)[0])
    assert Seeds(order=3, ik=5, run=7).seed("set", 4) == expected


def test_negative_keys_are_refused():
    with pytest.raises(ValueError, match="non-negative"):
        Seeds().seed("set", -1)
