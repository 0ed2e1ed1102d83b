"""Named random streams (``matpg.rng``) recomputed from their documented SeedSequence entropy."""

import zlib

import numpy as np
import pytest

from matpg import rng as streams


def _reference_generator(seed, name, *indices):
    """The documented recipe: PCG64 over SeedSequence([seed, crc32(name), *indices])."""
    ss = np.random.SeedSequence([seed, zlib.crc32(name.encode()), *indices])
    return np.random.Generator(np.random.PCG64(ss))


def test_the_streams_are_the_six_named_steps_of_a_run():
    assert streams.STREAMS == ("init", "variation", "selection", "evaluation", "validation",
                               "archive")


@pytest.mark.parametrize("name", streams.STREAMS)
@pytest.mark.parametrize("indices", [(), (0,), (7,), (3, 11)])
def test_generator_is_pcg64_of_seed_stream_crc_and_indices(name, indices):
    got = streams.generator(5, name, *indices)
    want = _reference_generator(5, name, *indices)
    assert isinstance(got.bit_generator, np.random.PCG64)
    assert got.integers(0, 2**62, size=8).tolist() == want.integers(0, 2**62, size=8).tolist()
    assert got.bit_generator.state == want.bit_generator.state


def test_generator_differs_by_seed_name_and_each_index():
    def first(*args):
        return streams.generator(*args).integers(0, 2**62, size=4).tolist()

    base = first(1, "variation", 4)
    assert first(1, "variation", 4) == base  # a pure function: the same draws again
    for other in [(2, "variation", 4), (1, "selection", 4), (1, "variation", 5),
                  (1, "variation"), (1, "variation", 4, 1)]:
        assert first(*other) != base, other


def test_an_unknown_stream_is_refused_with_the_known_names():
    with pytest.raises(ValueError, match="unknown stream 'evaluate'") as e:
        streams.generator(0, "evaluate")
    assert all(n in str(e.value) for n in streams.STREAMS)
    with pytest.raises(ValueError, match="unknown stream"):
        streams.episode_seeds(0, "training", 0, 1, 1)


@pytest.mark.parametrize("seed,name,generation,n_tasks,n_episodes", [
    (0, "evaluation", 0, 1, 1), (3, "evaluation", 5, 2, 3), (11, "validation", 0, 4, 2),
    (2**40 + 1, "evaluation", 1999, 3, 1)])
def test_episode_seed_of_task_t_episode_e_is_the_first_word_of_its_seed_sequence(
        seed, name, generation, n_tasks, n_episodes):
    """Seed (t, e) = SeedSequence([seed, crc32(stream), generation, t, e]).generate_state(1,
    uint32)[0], recomputed entry by entry."""
    got = streams.episode_seeds(seed, name, generation, n_tasks, n_episodes)
    assert got.shape == (n_tasks, n_episodes) and got.dtype == np.int64
    sid = zlib.crc32(name.encode())
    for t in range(n_tasks):
        for e in range(n_episodes):
            ss = np.random.SeedSequence([seed, sid, generation, t, e])
            assert got[t, e] == int(ss.generate_state(1, np.uint32)[0]), (t, e)
    assert (got >= 0).all() and (got < 2**32).all()


def test_episode_seeds_of_fewer_tasks_or_episodes_are_a_corner_of_more():
    """Entry (t, e) depends on t and e only: a larger table extends a smaller one."""
    small = streams.episode_seeds(4, "evaluation", 2, 2, 3)
    large = streams.episode_seeds(4, "evaluation", 2, 3, 5)
    assert np.array_equal(large[:2, :3], small)
    assert len(np.unique(large)) == large.size  # no two episodes share a seed


def test_episode_seeds_change_with_the_generation_and_the_stream():
    a = streams.episode_seeds(4, "evaluation", 2, 2, 3)
    assert not np.array_equal(a, streams.episode_seeds(4, "evaluation", 3, 2, 3))
    assert not np.array_equal(a, streams.episode_seeds(4, "validation", 2, 2, 3))
    assert not np.array_equal(a, streams.episode_seeds(5, "evaluation", 2, 2, 3))


def test_cdf_is_the_normalised_cumulative_sum_ending_at_one():
    c = streams.cdf([1, 3, 0, 4])
    assert isinstance(c, list)
    assert c == [0.125, 0.5, 0.5, 1.0]
    assert streams.cdf(np.array([0.2, 0.2, 0.6]))[-1] == 1.0


@pytest.mark.parametrize("n", [2, 3, 7])
def test_choice_two_draws_two_distinct_values_below_n_with_three_draws(n):
    """Floyd's algorithm then the shuffle: three integer draws, two distinct values in
    [0, n); every ordered pair appears."""
    rng = np.random.default_rng(n)
    seen = set()
    for _ in range(400):
        a, b = streams.choice_two(rng, n)
        assert 0 <= a < n and 0 <= b < n and a != b
        seen.add((a, b))
    assert len(seen) == n * (n - 1)
    a, b = np.random.default_rng(1), np.random.default_rng(1)
    streams.choice_two(a, n)
    b.integers(n - 1), b.integers(n), b.integers(2)
    assert a.bit_generator.state == b.bit_generator.state
