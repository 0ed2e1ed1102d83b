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


# ------------------------------------------------------------------ fast equivalent draws
# The variation operators draw a few numbers at a time, where a Generator method's own
# overhead (argument checks, arrays of one element) costs far more than the draw. These
# give the values of the NumPy calls they name and leave the Generator in the same state
# (the same draws, in the same order; ``tests/test_rng.py`` checks both), so replacing a
# call by its equivalent changes no result.

def cdf(p) -> list[float]:
    """The cumulative distribution ``Generator.choice(n, p=p)`` searches, as a list."""
    c = np.asarray(p, dtype=np.float64).cumsum()
    c /= c[-1]
    return c.tolist()


def choice_two(rng: np.random.Generator, n: int) -> tuple[int, int]:
    """``tuple(rng.choice(n, size=2, replace=False))`` for ``2 <= n <= 10000``.

    NumPy draws without replacement by Floyd's algorithm (a value in [0, n-2], then one in
    [0, n-1] that becomes n-1 if it repeats the first) and then shuffles the pair (one
    draw in [0, 1]: 0 swaps).
    """
    first = int(rng.integers(n - 1))
    second = int(rng.integers(n))
    if second == first:
        second = n - 1
    if rng.integers(2) == 0:
        return second, first
    return first, second
