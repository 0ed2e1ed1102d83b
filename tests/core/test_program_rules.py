"""The rules of ``matpg.core.program`` and ``matpg.core.archive``, stated one by one."""

import numpy as np
import pytest

from matpg.core.archive import BehaviourArchive
from matpg.core.program import (
    ProgramParams,
    ProgramPool,
    mutate_genome,
    mutate_unique,
    random_line,
    random_lines,
    random_program,
)
from matpg.kernels.constants import (
    OPERAND_TYPES,
    SOURCE_CONSTANTS,
    SOURCE_OBSERVATION,
    SOURCE_REGISTERS,
)

# ----------------------------------------------------------------- random genomes


@pytest.mark.parametrize(("n_obs", "n_constants", "want"),
                         [(3, 2, 8), (3, 0, 8), (3, 9, 9), (11, 9, 11), (5, 10, 10), (8, 8, 8)])
def test_locations_are_drawn_below_the_largest_source(n_obs, n_constants, want):
    params = ProgramParams(n_obs=n_obs, n_constants=n_constants,
                           instructions=tuple(range(11 if n_constants == 0 else 20)))
    assert params.n_locations == want
    lines = random_lines(params, np.random.default_rng(0), 3000)
    for slot in range(4):
        assert set(np.unique(lines[:, 3 + 2 * slot]).tolist()) == set(range(want)), slot


def test_random_lines_take_only_allowed_instructions_and_valid_sources():
    params = ProgramParams(n_obs=6, instructions=(1, 5, 13, 17))
    lines = random_lines(params, np.random.default_rng(1), 6000)
    assert lines.dtype == np.int32 and lines.shape == (6000, 10)
    assert set(np.unique(lines[:, 0]).tolist()) == {1, 5, 13, 17}
    assert set(np.unique(lines[:, 1]).tolist()) == set(range(8))
    kinds = OPERAND_TYPES[lines[:, 0]]
    sources = lines[:, 2::2]
    assert set(np.unique(sources[kinds == 1]).tolist()) == {SOURCE_REGISTERS, SOURCE_OBSERVATION}
    assert set(np.unique(sources[kinds == 2]).tolist()) == {SOURCE_CONSTANTS}
    unused = sources[kinds == 0]  # an unused operand may name any source, a third each
    for s in (SOURCE_REGISTERS, SOURCE_CONSTANTS, SOURCE_OBSERVATION):
        share = np.mean(unused == s)
        assert abs(share - 1 / 3) < 5 * np.sqrt(2 / 9 / len(unused)), (s, share)
    one = random_line(params, np.random.default_rng(1))
    assert one.dtype == np.int32 and one.shape == (10,)
    assert one[0] in (1, 5, 13, 17)


def test_random_programs_span_the_initial_length_range_and_the_constant_range():
    params = ProgramParams(n_obs=4, n_constants=5, init_min_lines=2, init_max_lines=4,
                           constant_low=-3.0, constant_high=-1.0)
    rng = np.random.default_rng(2)
    genomes = [random_program(params, rng) for _ in range(300)]
    assert {len(lines) for lines, _ in genomes} == {2, 3, 4}
    for lines, constants in genomes:
        assert lines.dtype == np.int32 and lines.shape[1] == 10
        assert constants.dtype == np.float64 and constants.shape == (5,)
        assert np.all((constants >= -3.0) & (constants < -1.0))
    lines, constants = random_program(ProgramParams(n_obs=4, n_constants=0,
                                                    instructions=(0, 1)), rng)
    assert constants.shape == (0,)


# ----------------------------------------------------------------- mutation


def test_mutate_unique_with_an_empty_archive_is_one_round_of_mutate_genome():
    params = ProgramParams(n_obs=4, init_max_lines=5)
    lines, constants = random_program(params, np.random.default_rng(0))
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    got = mutate_unique(lines, constants, params, a, BehaviourArchive(), 10)
    want = mutate_genome(lines, constants, params, b)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert tuple(got[2:]) == (1, 0, 0)
    assert a.bit_generator.state == b.bit_generator.state


def test_mutate_unique_stops_at_the_cap_after_rounds_on_top_of_each_other():
    """An archive every finite program matches (infinite tolerance): every round is
    rejected, the loop ends after ``max_rounds`` rounds with a cap hit, and the genome is
    ``max_rounds`` mutations deep."""
    params = ProgramParams(n_obs=3, init_max_lines=4, instructions=(0, 1))
    archive = BehaviourArchive(5, np.inf)
    archive.add(0, np.array([0.5, 0.25, -1.0]), 0.0)
    archive.add(1, np.array([0.1, 0.2, 0.3]), 9.0)
    lines, constants = random_program(params, np.random.default_rng(0))
    a, b = np.random.default_rng(4), np.random.default_rng(4)
    got = mutate_unique(lines, constants, params, a, archive, 7)
    want = (lines, constants)
    for _ in range(7):
        want = mutate_genome(*want, params, b)
    assert tuple(got[2:]) == (7, 7, 1)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert a.bit_generator.state == b.bit_generator.state


# ----------------------------------------------------------------- the pool


def test_a_pool_has_the_documented_dtypes_and_grows_keeping_every_genome():
    rng = np.random.default_rng(5)
    params = ProgramParams(n_obs=4, n_constants=3, init_max_lines=20)
    pool = ProgramPool(3, capacity=2, line_capacity=3)
    assert (pool.lines.dtype, pool.start.dtype, pool.length.dtype, pool.constants.dtype) == (
        np.int32, np.int64, np.int32, np.float64)
    assert pool.lines.shape == (3, 10) and pool.constants.shape == (2, 3)
    genomes = [random_program(params, rng) for _ in range(9)]
    assert max(len(g[0]) for g in genomes) > 3  # longer than the first line arena
    assert [pool.add(*g) for g in genomes] == list(range(9))
    assert pool.n_programs == 9 and pool.n_lines == sum(len(g[0]) for g in genomes)
    assert (pool.lines.dtype, pool.start.dtype, pool.length.dtype, pool.constants.dtype) == (
        np.int32, np.int64, np.int32, np.float64)
    for pid, (lines, constants) in enumerate(genomes):
        got = pool.genome(pid)
        assert np.array_equal(got[0], lines) and np.array_equal(got[1], constants)


def test_compact_keeps_the_live_programs_in_the_given_order_contiguously():
    rng = np.random.default_rng(6)
    params = ProgramParams(n_obs=4, n_constants=2, init_max_lines=6)
    pool = ProgramPool(2, capacity=4, line_capacity=8)
    genomes = [random_program(params, rng) for _ in range(10)]
    for g in genomes:
        pool.add(*g)
    capacity = len(pool.start)
    live = np.array([7, 2, 5, 0])
    remap = pool.compact(live)
    assert remap.dtype == np.int32 and remap.shape == (capacity,)
    want = np.full(capacity, -1)
    want[live] = np.arange(4)
    assert remap.tolist() == want.tolist()
    assert pool.n_programs == 4
    lengths = [len(genomes[p][0]) for p in live]
    assert pool.n_lines == sum(lengths)
    assert pool.start[:4].tolist() == np.concatenate([[0], np.cumsum(lengths)[:-1]]).tolist()
    assert pool.length[:4].tolist() == lengths
    for new, old in enumerate(live):
        lines, constants = pool.genome(new)
        assert np.array_equal(lines, genomes[old][0])
        assert np.array_equal(constants, genomes[old][1])
    extra = random_program(params, rng)  # the pool goes on growing after a compaction
    assert pool.add(*extra) == 4
    assert np.array_equal(pool.genome(4)[0], extra[0])
    assert np.array_equal(pool.genome(3)[0], genomes[0][0])
    assert (pool.lines.dtype, pool.start.dtype, pool.length.dtype, pool.constants.dtype) == (
        np.int32, np.int64, np.int32, np.float64)
    assert pool.constants.shape[1] == 2
    pool.compact(np.zeros(0, np.int64))
    assert (pool.n_programs, pool.n_lines) == (0, 0)


def test_compile_gives_one_code_block_per_program():
    rng = np.random.default_rng(7)
    params = ProgramParams(n_obs=4, n_constants=0, instructions=(0, 1, 2))
    pool = ProgramPool(0)
    for _ in range(6):
        pool.add(*random_program(params, rng))
    code, start, length = pool.compile(4)
    assert start.shape == length.shape == (6,)
    assert np.all(length <= pool.length[:6]) and length.sum() == len(code)


# ----------------------------------------------------------------- the archive


def test_the_archive_is_a_fifo_of_its_size():
    archive = BehaviourArchive(3, 1e-3)
    for k in range(5):
        archive.add(k, np.full(2, float(k)), k / 10)
    assert len(archive) == 3
    assert [e[0] for e in archive.entries] == [2, 3, 4]
    obs, results, group, n_groups = archive.tables(2)
    assert obs.tolist() == [[2.0, 2.0], [3.0, 3.0], [4.0, 4.0]]
    assert results.tolist() == [0.2, 0.3, 0.4]
    assert (group.tolist(), n_groups) == ([0, 1, 2], 3)
    archive.remap(np.arange(5, dtype=np.int32))  # a renumbering keeps the size bound
    for k in range(5, 8):
        archive.add(k, np.full(2, float(k)), k / 10)
        assert len(archive) == 3
    assert [e[0] for e in archive.entries] == [5, 6, 7]


def test_tables_number_groups_by_first_appearance_and_follow_every_change():
    archive = BehaviourArchive(10, 1e-3)
    empty = archive.tables(4)
    assert empty[0].shape == (0, 4) and empty[1].shape == (0,) and empty[3] == 0
    assert empty[2].dtype == np.intp and empty[2].shape == (0,)
    assert archive.observations().shape == (0, 0)
    for key, x in ((5, 1.0), (3, 2.0), (5, 3.0), (-2, 4.0), (3, 5.0)):
        archive.add(key, np.array([x, -x]), x)
    obs, results, group, n_groups = archive.tables(2)
    assert group.dtype == np.intp and obs.dtype == results.dtype == np.float64
    assert (group.tolist(), n_groups) == ([0, 1, 0, 2, 1], 3)
    assert obs.shape == (5, 2) and results.tolist() == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert np.array_equal(archive.observations(), obs)
    archive.add(9, np.array([6.0, -6.0]), 6.0)  # a change rebuilds the tables
    assert archive.tables(2)[2].tolist() == [0, 1, 0, 2, 1, 3]
    assert archive.observations().shape == (6, 2)
    archive.remap(np.array([-1, -1, -1, 0, -1, 1, -1, -1, -1, 2], dtype=np.int32))
    assert [e[0] for e in archive.entries] == [1, 0, 1, -2, 0, 2]
    assert archive.tables(2)[2].tolist() == [0, 1, 0, 2, 1, 3]


def test_remap_gives_each_freed_program_its_own_negative_key():
    archive = BehaviourArchive(10, 1e-3)
    for key in (0, 1, 2, 1, 7, 2, 3):
        archive.add(key, np.zeros(1), 0.0)
    archive.remap(np.array([1, -1, -1, 0], dtype=np.int32))  # 1, 2 freed; 7 beyond the map
    keys = [e[0] for e in archive.entries]
    assert keys[0] == 1 and keys[6] == 0
    assert keys[3] == keys[1] and keys[5] == keys[2]  # one key per freed program
    freed = {keys[1], keys[2], keys[4]}
    assert len(freed) == 3 and all(k < 0 for k in freed)
    archive.remap(np.array([0, -1], dtype=np.int32))  # program 1 freed now: a fresh key
    again = [e[0] for e in archive.entries]
    assert again[0] < 0 and again[0] not in freed
    assert again[1:6] == keys[1:6]  # negative keys stay
    assert again[6] == 0
    assert archive.tables(1)[3] == 5


def test_archive_arrays_round_trip_and_new_freed_keys_stay_private():
    archive = BehaviourArchive(4, 1e-3)
    empty = archive.to_arrays()
    assert empty["archive_keys"].dtype == np.int64 and empty["archive_keys"].shape == (0,)
    assert empty["archive_obs"].shape == (0, 0) and empty["archive_results"].shape == (0,)
    for key, x in ((0, 1.0), (4, 2.0), (1, 3.0)):
        archive.add(key, np.array([x, x + 0.5]), -x)
    archive.remap(np.array([0, -1, -1, -1, -1], dtype=np.int32))  # 4 and 1 freed
    arrays = archive.to_arrays()
    assert arrays["archive_keys"].dtype == np.int64
    assert arrays["archive_obs"].dtype == arrays["archive_results"].dtype == np.float64
    loaded = BehaviourArchive(4, 1e-3)
    loaded.load_arrays(arrays)
    assert [(e[0], e[1].tolist(), e[2]) for e in loaded.entries] == [
        (e[0], e[1].tolist(), e[2]) for e in archive.entries]
    old = {e[0] for e in loaded.entries}
    loaded.remap(np.array([-1], dtype=np.int32))  # program 0 freed after the load
    new = loaded.entries[0][0]
    assert new < 0 and new not in old
    small = BehaviourArchive(2, 1e-3)
    small.load_arrays(arrays)
    assert [e[0] for e in small.entries] == arrays["archive_keys"][-2:].tolist()
