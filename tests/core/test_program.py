"""Program genomes and their mutation operators keep every invariant."""

import numpy as np
import pytest

from matpg.core.archive import BehaviourArchive
from matpg.core.program import (
    FIELD_P,
    ProgramParams,
    ProgramPool,
    mutate_genome,
    mutate_unique,
    random_line,
    random_program,
)
from matpg.kernels.constants import N_INSTRUCTIONS, OPERAND_TYPES
from tests import naive


def _valid(lines, params):
    assert lines.dtype == np.int32 and lines.shape[1] == 10
    assert 1 <= len(lines) <= params.max_lines
    assert np.all((0 <= lines[:, 0]) & (lines[:, 0] < N_INSTRUCTIONS))
    assert np.all((0 <= lines[:, 1]) & (lines[:, 1] < 8))
    for line in lines:
        for slot in range(4):
            src, loc = line[2 + 2 * slot], line[3 + 2 * slot]
            assert 0 <= loc < params.n_locations
            kind = OPERAND_TYPES[line[0], slot]
            if kind == 1:
                assert src in (0, 2)
            elif kind == 2:
                assert src == 1
            else:
                assert src in (0, 1, 2)


def test_random_lines_are_valid(rng):
    params = ProgramParams(n_obs=19)
    assert params.n_locations == 19
    lines = np.stack([random_line(params, rng) for _ in range(2000)])
    _valid(lines, params)
    # Every instruction, destination and location is drawn.
    assert len(np.unique(lines[:, 0])) == 20
    assert len(np.unique(lines[:, 1])) == 8
    assert len(np.unique(lines[:, 3])) == 19


def test_initial_lengths(rng):
    params = ProgramParams(n_obs=17)
    lengths = [len(random_program(params, rng)[0]) for _ in range(400)]
    assert min(lengths) >= 1 and max(lengths) <= 100
    assert max(lengths) > 90 and min(lengths) < 10


def test_mutation_always_changes_and_stays_valid(rng):
    params = ProgramParams(n_obs=19, init_max_lines=30, max_lines=40)
    lines, constants = random_program(params, rng)
    for _ in range(3000):
        new_lines, new_constants = mutate_genome(lines, constants, params, rng)
        _valid(new_lines, params)
        changed = (new_lines.shape != lines.shape or not np.array_equal(new_lines, lines)
                   or not np.array_equal(new_constants, constants))
        assert changed
        lines, constants = new_lines, new_constants
    assert np.all(np.isfinite(constants))


def test_mutation_leaves_parent_untouched(rng):
    params = ProgramParams(n_obs=5)
    lines, constants = random_program(params, rng)
    before = lines.copy(), constants.copy()
    mutate_genome(lines, constants, params, rng)
    assert np.array_equal(lines, before[0]) and np.array_equal(constants, before[1])


def test_single_line_program_is_never_emptied(rng):
    params = ProgramParams(n_obs=5, p_add=0.0)
    lines = random_line(params, rng)[None, :]
    constants = np.zeros(10)
    for _ in range(200):
        lines, constants = mutate_genome(lines, constants, params, rng)
        assert len(lines) == 1


def test_constant_mutation_factor_ranges(rng):
    # Only constants change: delta in [0.5, 2], sign flipped with p 0.1.
    params = ProgramParams(n_obs=5, p_delete=0, p_add=0, p_mutate=0, p_swap=0, p_constant=1)
    lines = random_line(params, rng)[None, :]
    constants = np.ones(10)
    ratios = []
    for _ in range(2000):
        _, c = mutate_genome(lines, constants, params, rng)
        k = int(np.flatnonzero(c != constants)[0])
        ratios.append(c[k] / constants[k])
    ratios = np.array(ratios)
    assert np.all((np.abs(ratios) >= 0.5) & (np.abs(ratios) <= 2.0))
    assert 0.07 < np.mean(ratios < 0) < 0.13
    assert 0.45 < np.mean(np.abs(ratios) <= 1.0) < 0.55


def test_pool_compaction_keeps_genomes(rng):
    params = ProgramParams(n_obs=5)
    pool = ProgramPool(10, capacity=4, line_capacity=16)
    genomes = [random_program(params, rng) for _ in range(30)]
    ids = [pool.add(*g) for g in genomes]
    keep = np.array(ids[::3])
    remap = pool.compact(keep)
    assert pool.n_programs == len(keep)
    for old in keep:
        lines, constants = pool.genome(remap[old])
        assert np.array_equal(lines, genomes[old][0])
        assert np.array_equal(constants, genomes[old][1])
    assert np.all(remap[[i for i in ids if i not in keep]] == -1)


VARIANTS = [dict(n_obs=17), dict(n_obs=19, init_max_lines=10, max_lines=12),
            dict(n_obs=3, n_constants=0, instructions=tuple(range(11))),
            dict(n_obs=25, instructions=(0, 3, 11, 15)), dict(n_obs=5, instructions=(7,)),
            dict(n_obs=17, init_min_lines=1, init_max_lines=2, max_lines=3,
                 p_delete=0.9, p_add=0.2, p_constant=1.0)]


@pytest.mark.parametrize("kw", VARIANTS)
def test_mutation_kernel_draws_as_the_numpy_reference(kw):
    """The kernel's genomes and the Generator's state equal those of NumPy's calls."""
    params = ProgramParams(**kw)
    for seed in range(12):
        a, b = np.random.default_rng([seed, 1]), np.random.default_rng([seed, 1])
        lines, constants = random_program(params, np.random.default_rng(seed))
        ref = (lines, constants)
        for _ in range(40):
            lines, constants = mutate_genome(lines, constants, params, a)
            ref = naive.mutate_genome(*ref, params, b, OPERAND_TYPES, FIELD_P)
            assert np.array_equal(lines, ref[0]) and lines.dtype == np.int32
            assert np.array_equal(constants, ref[1])
        assert a.bit_generator.state == b.bit_generator.state


def test_unique_mutation_kernel_is_the_archive_loop(rng):
    """``mutate_unique``: rounds of mutation until the archive's check passes, as
    ``Population.mutated_program`` first did it (mutate, run on the archive, check)."""
    params = ProgramParams(n_obs=4, init_max_lines=6, instructions=(0, 1, 2, 11, 12))
    archive = BehaviourArchive(12, 1e-4)
    genomes = [random_program(params, rng) for _ in range(6)]
    for k in range(12):  # entries from programs' own results: their copies get rejected
        obs = rng.normal(size=4)
        pid = k % 6
        archive.add(pid, obs, naive.run_genome(*genomes[pid], obs))
    keys = [e[0] for e in archive.entries]
    archived = np.array([e[2] for e in archive.entries])
    observations = np.stack([e[1] for e in archive.entries])
    total_rejections = 0
    for seed in range(30):
        lines, constants = genomes[seed % 6]
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        got = mutate_unique(lines, constants, params, a, archive, 100)
        ref, rounds, rejections = (lines, constants), 0, 0
        for _ in range(100):
            ref = naive.mutate_genome(*ref, params, b, OPERAND_TYPES, FIELD_P)
            rounds += 1
            results = [naive.run_genome(*ref, o) for o in observations]
            if naive.is_unique(results, keys, archived, archive.tolerance):
                break
            rejections += 1
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])
        assert (got[2], got[3], got[4]) == (rounds, rejections, 0)
        assert a.bit_generator.state == b.bit_generator.state
        total_rejections += rejections
    assert total_rejections > 0  # the rejection path was taken


def test_locations_reach_every_constant_when_the_observation_is_small(rng):
    """Locations are drawn below the largest source: with 3 observations and 12 constants
    that is the constants, so every constant can be read (not only the first 8)."""
    params = ProgramParams(n_obs=3, n_constants=12)
    assert params.n_locations == 12  # max(8 registers, 12 constants, 3 observations)
    lines = np.stack([random_line(params, rng) for _ in range(2000)])
    assert set(np.unique(lines[:, 3::2]).tolist()) == set(range(12))


def test_the_archive_keeps_its_own_copy_of_each_observation():
    """An archived observation stays what it was when recorded after the caller reuses its
    buffer (rollouts write every step into buffers they reuse): the clone check reads the
    recorded executions."""
    archive = BehaviourArchive(4, 1e-4)
    buffer = np.array([1.0, 2.0, 3.0])
    archive.add(0, buffer, 0.5)
    buffer[:] = [7.0, 8.0, 9.0]
    archive.add(1, buffer, 0.25)
    buffer[:] = -1.0
    observations = archive.tables(3)[0]
    assert observations.tolist() == [[1.0, 2.0, 3.0], [7.0, 8.0, 9.0]]
    assert archive.to_arrays()["archive_obs"].tolist() == observations.tolist()
