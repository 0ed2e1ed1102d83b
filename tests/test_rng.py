"""The fast equivalents of ``matpg.rng`` give NumPy's values and leave the same state."""

import numpy as np
import pytest

from matpg import rng as streams


def _state(g):
    return g.bit_generator.state


@pytest.mark.parametrize("n", [2, 3, 5, 30, 100, 10000])
def test_choice_two_is_numpys_choice_without_replacement(n):
    a, b = np.random.default_rng(n), np.random.default_rng(n)
    for _ in range(3000):
        assert tuple(int(x) for x in a.choice(n, size=2, replace=False)) == \
            streams.choice_two(b, n)
    assert _state(a) == _state(b)


def test_cdf_is_numpys():
    """``rng.choice(len(p), p=p)`` is ``searchsorted(cdf(p), rng.random(), "right")``."""
    p = np.array([3, 5] + [2, 5] * 4, dtype=np.float64)
    p /= p.sum()
    table = np.array(streams.cdf(p))
    a, b = np.random.default_rng(1), np.random.default_rng(1)
    for _ in range(20000):
        assert int(a.choice(len(p), p=p)) == int(np.searchsorted(table, b.random(), "right"))
    assert _state(a) == _state(b)


@pytest.mark.parametrize("k", [1, 2, 8, 19, 20, 1000])
def test_scalar_and_sized_integers_draw_alike(k):
    """``integers(k, size=m)`` is m successive ``integers(k)`` (what random_line uses)."""
    a, b = np.random.default_rng(k), np.random.default_rng(k)
    for m in (1, 4, 1, 3):
        for _ in range(500):
            assert a.integers(k, size=m).tolist() == [int(b.integers(k)) for _ in range(m)]
    assert _state(a) == _state(b)
