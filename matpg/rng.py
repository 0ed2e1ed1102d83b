"""Named random streams from one seed (``numpy.random.SeedSequence``).

Every stream is a pure function of (run seed, stream name, indices), so a generation's
randomness does not depend on what ran before it: a resumed run equals an uninterrupted
one, and episode seeds never depend on which worker plays them.
"""

from __future__ import annotations

import zlib

import numpy as np

STREAMS = ("init", "variation", "selection", "evaluation", "validation", "archive")


def _stream_id(name: str) -> int:
    if name not in STREAMS:
        raise ValueError(f"unknown stream {name!r}, expected one of {STREAMS}")
    return zlib.crc32(name.encode())


def generator(seed: int, name: str, *indices: int) -> np.random.Generator:
    """The Generator of stream ``name`` at ``indices`` (e.g. the generation)."""
    ss = np.random.SeedSequence([int(seed), _stream_id(name), *map(int, indices)])
    return np.random.Generator(np.random.PCG64(ss))


def episode_seeds(seed: int, name: str, generation: int, n_tasks: int,
                  n_episodes: int) -> np.ndarray:
    """``(n_tasks, n_episodes)`` int64 episode seeds for ``env.reset(seed=...)``.

    Seed (task t, episode e) = SeedSequence([run seed, stream, generation, t, e]), so every
    root of a generation plays the same episodes (common random numbers).
    """
    out = np.empty((n_tasks, n_episodes), dtype=np.int64)
    sid = _stream_id(name)
    for t in range(n_tasks):
        for e in range(n_episodes):
            ss = np.random.SeedSequence([int(seed), sid, int(generation), t, e])
            out[t, e] = int(ss.generate_state(1, np.uint32)[0])
    return out
