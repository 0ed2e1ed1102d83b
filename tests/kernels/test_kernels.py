"""The Numba interpreter against the pure-Python reference (tests/naive.py)."""

import numpy as np
import pytest

from matpg import kernels
from matpg.core.program import ProgramParams, ProgramPool, random_program
from tests import naive

SPECIAL = np.array([0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, np.nan, 1e308, -1e-308, 710.0, 0.5,
                    5e-324, -1e300, 1e-300, -745.0])


def random_observations(rng, n, n_obs, special=True):
    obs = rng.normal(0, 3, (n, n_obs))
    if special:
        mask = rng.random((n, n_obs)) < 0.2
        obs[mask] = rng.choice(SPECIAL, mask.sum())
    return obs


def random_pool(rng, params, n_programs, p_special=0.3, n_special=1):
    """``n_programs`` random programs; with probability ``p_special`` a program gets
    ``n_special`` special constants (nan, inf, huge, tiny, ...): the pool and genomes."""
    pool = ProgramPool(params.n_constants)
    genomes = []
    for _ in range(n_programs):
        lines, constants = random_program(params, rng)
        if rng.random() < p_special:
            for _ in range(n_special):
                constants[rng.integers(len(constants))] = rng.choice(SPECIAL)
        pool.add(lines, constants)
        genomes.append((lines, constants))
    return pool, genomes


def random_graph(rng, n_programs, n_actions=6, n_action_vertices=6, n_teams=6,
                 max_team_edges=8):
    """Action vertices ``0..n_action_vertices-1``, then teams pointing only at lower ids
    (acyclic, teams of teams): ``(kind, n_edges, edge_program, edge_target)`` arrays and
    the reference's ``vertices`` dict."""
    n_vertices, max_edges = n_action_vertices + n_teams, 30
    kind = np.zeros(n_vertices, np.int8)
    n_edges = np.zeros(n_vertices, np.int32)
    eprog = np.zeros((n_vertices, max_edges), np.int32)
    etarget = np.zeros((n_vertices, max_edges), np.int32)
    vertices = {}
    for v in range(n_vertices):
        if v < n_action_vertices:
            classes = sorted(rng.choice(n_actions, rng.integers(1, n_actions + 1),
                                        replace=False))
            edges = [(int(rng.integers(n_programs)), int(c)) for c in classes]
            vertices[v] = ("action", edges)
        else:
            kind[v] = kernels.TEAM_VERTEX
            edges = [(int(rng.integers(n_programs)), int(rng.integers(v)))
                     for _ in range(rng.integers(2, max_team_edges))]
            vertices[v] = ("team", edges)
        n_edges[v] = len(edges)
        for e, (p, t) in enumerate(edges):
            eprog[v, e], etarget[v, e] = p, t
    return kind, n_edges, eprog, etarget, vertices


@pytest.mark.parametrize("op", range(kernels.N_INSTRUCTIONS))
def test_each_instruction_matches_reference(op):
    values = np.array([0.0, -0.0, 1.5, -2.25, 3.0, np.inf, -np.inf, np.nan, 1e300, 800.0, -7.0])
    for a in values:
        for b in values:
            for c in (0.0, -1.0, 0.5, np.inf, np.nan):
                got = kernels.apply_instruction(op, a, b, c, 2.0)
                want = naive.instruction(naive.NAMES[op], a, b, c, 2.0)
                assert np.array_equal(got, want, equal_nan=True), (naive.NAMES[op], a, b, c)


def test_instruction_table_matches_reference():
    assert list(kernels.INSTRUCTIONS) == naive.NAMES
    for op, name in enumerate(naive.NAMES):
        kinds = "".join({1: "v", 2: "c"}[k] for k in kernels.OPERAND_TYPES[op] if k)
        assert kinds == naive.TYPES[name]


@pytest.mark.parametrize("seed", range(4))
def test_programs_match_reference(seed):
    rng = np.random.default_rng(seed)
    params = ProgramParams(n_obs=7)
    pool, genomes = random_pool(rng, params, 40)
    code, start, length = pool.compile(params.n_obs)
    obs = random_observations(rng, 6, params.n_obs)
    got = kernels.run_programs(np.arange(40, dtype=np.int32), obs, code, start, length,
                               pool.constants[:40])
    for i in range(len(obs)):
        for p, (lines, constants) in enumerate(genomes):
            want = naive.run_genome(lines, constants, obs[i])
            assert np.array_equal(got[i, p], want, equal_nan=True), (seed, i, p)
    # Introns are removed: effective code is never longer than the genome, often shorter.
    assert np.all(length <= pool.length[:40])
    assert length.sum() < pool.length[:40].sum()


def test_intron_detection_hand_case():
    # r1 = o0 + o1 (intron: r1 is never read by a line reaching r0)
    # r0 = o2 * o2 ; r2 = r0 - r0 (intron: writes r2 after) ; r0 = r0 + o0
    def line(op, dst, s0, l0, s1, l1):
        return [op, dst, s0, l0, s1, l1, 0, 0, 0, 0]
    lines = np.array([
        line(1, 1, 2, 0, 2, 1),
        line(2, 0, 2, 2, 2, 2),
        line(0, 2, 0, 0, 0, 0),
        line(1, 0, 0, 0, 2, 0),
    ], dtype=np.int32)
    pool = ProgramPool(10)
    pool.add(lines, np.zeros(10))
    code, start, length = pool.compile(3)
    assert length[0] == 2
    assert code[:, 0].tolist() == [2, 1]
    out = kernels.run_programs(np.array([0], np.int32), np.array([[1.0, 5.0, 3.0]]),
                               code, start, length, pool.constants[:1])
    assert out[0, 0] == 3.0 * 3.0 + 1.0


def test_an_overwritten_write_to_a_needed_register_is_an_intron():
    # r0 = max(o0, o0) ; r0 = max(o1, o1): the second write overwrites the first before
    # anything reads it, so the first is an intron although r0 is needed (the output).
    def copy(dst, src_kind, src):
        return [4, dst, src_kind, src, src_kind, src, 0, 0, 0, 0]
    cases = [
        # (lines, effective lines kept, in order)
        ([copy(0, 2, 0), copy(0, 2, 1)], [1]),
        # r1 = o0 ; r1 = o2 ; r0 = r1: only the last write to r1 reaches r0
        ([copy(1, 2, 0), copy(1, 2, 2), copy(0, 0, 1)], [1, 2]),
        # r0 = o0 ; r0 = max(r0, r0) ; r0 = o1: the output overwritten, the first two dead
        ([copy(0, 2, 0), copy(0, 0, 0), copy(0, 2, 1)], [2]),
        # r0 = o1 ; r0 = r0 + o0 (reads it): both needed
        ([copy(0, 2, 1), [1, 0, 0, 0, 2, 0, 0, 0, 0, 0]], [0, 1]),
    ]
    pool = ProgramPool(10)
    for lines, _ in cases:
        pool.add(np.array(lines, np.int32), np.zeros(10))
    code, start, length = pool.compile(3)
    obs = np.array([[2.0, 7.0, -3.0]])
    out = kernels.run_programs(np.arange(len(cases), dtype=np.int32), obs, code, start,
                               length, pool.constants[:len(cases)])
    for p, (lines, kept) in enumerate(cases):
        assert length[p] == len(kept), p
        # (instruction, destination, first operand: register, or 8 + observation index)
        want = [[lines[k][0], lines[k][1], lines[k][3] + (8 if lines[k][2] == 2 else 0)]
                for k in kept]
        assert code[start[p]:start[p] + length[p], :3].tolist() == want, p
        assert out[0, p] == naive.run_genome(np.array(lines, np.int32), np.zeros(10), obs[0])
    assert out[0].tolist() == [7.0, -3.0, 7.0, 9.0]


def test_act_matches_reference_on_random_graphs():
    rng = np.random.default_rng(7)
    params = ProgramParams(n_obs=5)
    n_programs = 30
    pool, genomes = random_pool(rng, params, n_programs)
    kind, n_edges, eprog, etarget, vertices = random_graph(rng, n_programs)
    n_vertices = len(kind)
    code, start, length = pool.compile(params.n_obs)
    obs = random_observations(rng, 60, params.n_obs)
    roots = rng.integers(n_vertices, size=60).astype(np.int32)
    got = kernels.act(roots, obs, code, start, length, pool.constants[:n_programs], kind,
                      n_edges, eprog, etarget, 6)
    for i in range(60):
        want = naive.act_graph(int(roots[i]), obs[i], genomes, vertices)
        assert np.array_equal(got[i], want), i


def test_act_rows_equals_act_on_the_rows_and_the_reference():
    """Several agents on one observation row (prefix sharing's jobs of one simulation):
    rows repeated, in runs and out of order, so that a row is loaded again after
    another."""
    rng = np.random.default_rng(11)
    params = ProgramParams(n_obs=5)
    n_programs = 30
    pool, genomes = random_pool(rng, params, n_programs)
    kind, n_edges, eprog, etarget, vertices = random_graph(rng, n_programs)
    code, start, length = pool.compile(params.n_obs)
    obs = random_observations(rng, 7, params.n_obs)
    rows = np.array([0, 0, 0, 1, 1, 0, 2, 3, 3, 3, 1, 4, 5, 6, 6, 2, 2, 0] * 4, np.int64)
    roots = rng.integers(len(kind), size=len(rows)).astype(np.int32)
    arrays = (code, start, length, pool.constants[:n_programs], kind, n_edges, eprog,
              etarget, 6)
    got = kernels.act_rows(roots, rows, obs, *arrays)
    assert np.array_equal(got, kernels.act(roots, obs[rows], *arrays))
    for i, r in enumerate(rows):
        want = naive.act_graph(int(roots[i]), obs[r], genomes, vertices)
        assert np.array_equal(got[i], want), i


def test_team_ties_go_to_later_edge_and_nan_bids_lose():
    # Program 0 returns o0, program 1 returns o1 (genome: r0 = o_k + 0*... via max(o_k, o_k)).
    def prog(k):
        return np.array([[4, 0, 2, k, 2, k, 0, 0, 0, 0]], np.int32), np.zeros(10)
    pool = ProgramPool(10)
    for k in range(3):
        pool.add(*prog(k))
    kind = np.array([0, 0, 1], np.int8)
    n_edges = np.array([1, 1, 2], np.int32)
    eprog = np.array([[2, 0], [2, 0], [0, 1]], np.int32)
    etarget = np.array([[0, 0], [1, 0], [0, 1]], np.int32)
    code, start, length = pool.compile(3)
    obs = np.array([[1.0, 1.0, 0.3], [np.nan, -5.0, 0.3], [2.0, np.nan, 0.3],
                    [np.nan, np.nan, 0.3]])
    got = kernels.act(np.full(4, 2, np.int32), obs, code, start, length, pool.constants[:3],
                      kind, n_edges, eprog, etarget, 6)
    # tie -> later edge -> vertex 1 (class 1); nan bid loses; all nan -> later edge.
    assert got[:, 1].tolist() == [np.tanh(0.3), np.tanh(0.3), 0.0, np.tanh(0.3)]
    assert got[:, 0].tolist() == [0.0, 0.0, np.tanh(0.3), 0.0]


def test_partition_and_copy_rows_equal_numpy():
    """The obstacle env's per-batch bookkeeping: the same ids and rows as the NumPy it
    replaced (``stepping[home[stepping] == g]``, ``dst[ids] = src[ids]``)."""
    rng = np.random.default_rng(3)
    n, groups = 64, 6
    home = rng.integers(0, groups, n)
    stepping = np.flatnonzero(rng.random(n) < 0.7)
    ids = np.full((groups, n), -1, dtype=np.int32)
    counts = np.full(groups, 99, dtype=np.int64)
    kernels.partition(stepping, home, ids, counts)
    src = rng.normal(size=(n, 9))
    for g in range(groups):
        want = stepping[home[stepping] == g]
        here = ids[g, :counts[g]]
        np.testing.assert_array_equal(here, want)
        dst, expected = np.zeros((n, 9)), np.zeros((n, 9))
        kernels.copy_rows(here, src, dst)
        expected[want] = src[want]
        np.testing.assert_array_equal(dst, expected)
    assert counts.sum() == len(stepping)
