"""The rules of ``matpg.core.policy`` and ``matpg.core.champion``, against hand-made oracles."""

import math

import numpy as np
import pytest

from matpg.config import config_from_dict, dump_config
from matpg.core.champion import champion_arrays, load_champion, reachable, save_champion
from matpg.core.population import GraphParams, Population, build_params
from matpg.core.program import ProgramParams
from tests import naive
from tests.core import graph_oracle as oracle
from tests.core.graph_oracle import ACTION, TEAM


def _line(op, dest, s0, l0, s1=0, l1=0):
    return [op, dest, s0, l0, s1, l1, 0, 0, 0, 0]


def _hand_made() -> Population:
    """Programs 0..3 bid 2 * obs[k]; program 4 bids nan (0 / 0); program 5 bids 2 * obs[0]
    after an intron. Vertices: 0 action {0: p0, 2: p1}; 1 action {1: p2}; 2 team (p0 -> 0,
    p1 -> 1); 3 team (p2 -> 2, p3 -> 1, p4 -> 0); 4 team (p4 -> 0, p4 -> 1); 5 team
    (p0 -> 0, p5 -> 1)."""
    pop = Population(ProgramParams(n_obs=4, n_constants=2, instructions=(1, 3)),
                     GraphParams(n_actions=3, n_roots=3))
    for k in range(4):
        pop.programs.add(np.array([_line(1, 0, 2, k, 2, k)], np.int32), np.zeros(2))
    pop.programs.add(np.array([_line(3, 0, 0, 1, 0, 1)], np.int32), np.zeros(2))
    pop.programs.add(np.array([_line(1, 5, 2, 1, 2, 1), _line(1, 0, 2, 0, 2, 0)], np.int32),
                     np.zeros(2))
    pop._new_vertex(ACTION, [1, 0], [2, 0])
    pop._new_vertex(ACTION, [2], [1])
    pop._new_vertex(TEAM, [0, 1], [0, 1])
    pop._new_vertex(TEAM, [2, 3, 4], [2, 1, 0])
    pop._new_vertex(TEAM, [4, 4], [0, 1])
    pop._new_vertex(TEAM, [0, 5], [0, 1])
    return pop


OBS = np.array([[0.1, 0.2, 0.9, 0.3], [0.5, 0.1, 0.2, 0.3], [0.5, 0.1, 0.9, 0.3],
                [0.1, 0.2, 0.9, 0.3], [0.4, 0.2, 0.9, 0.3]])
ROOTS = [3, 3, 3, 4, 5]
PATHS = [[3, 2, 1], [3, 1], [3, 2, 0], [4, 1], [5, 1]]
EXECUTED = [[2, 3, 4, 0, 1, 2], [2, 3, 4, 2], [2, 3, 4, 0, 1, 0, 1], [4, 4, 2], [0, 5, 2]]


def test_path_follows_the_highest_bid_ties_to_the_later_edge_and_nan_loses():
    policy = _hand_made().policy()
    for root, obs, path in zip(ROOTS, OBS, PATHS, strict=True):
        assert policy.path(root, obs) == path
    assert policy.path(0, OBS[0]) == [0]  # an action vertex is its own path
    reached = policy.reached(np.array(ROOTS), OBS)
    assert reached.dtype == np.int32 and reached.tolist() == [p[-1] for p in PATHS]


def test_executed_programs_are_every_edge_of_every_vertex_on_the_path():
    policy = _hand_made().policy()
    for root, obs, executed in zip(ROOTS, OBS, EXECUTED, strict=True):
        got = policy.executed_programs(root, obs)
        assert got.dtype == np.int64 and got.tolist() == executed
    assert policy.executed_programs(0, OBS[0]).tolist() == [0, 1]  # in class order


def test_instructions_executed_count_the_effective_lines_of_the_executed_programs():
    policy = _hand_made().policy()
    assert policy.code_length.tolist() == [1, 1, 1, 1, 1, 1]  # the intron is gone
    total = policy.instructions_executed(np.array(ROOTS), OBS)
    assert total == sum(len(e) for e in EXECUTED)
    assert policy.instructions_executed(np.array([3]), OBS[:1]) == 6


def test_act_gives_tanh_of_each_class_program_at_the_action_vertex_reached():
    policy = _hand_made().policy()
    actions = policy.act(np.array(ROOTS + [0]), np.vstack([OBS, OBS[:1]]))
    assert actions.dtype == np.float64 and actions.shape == (6, 3)
    want = np.zeros((6, 3))
    want[[0, 1, 3, 4], 1] = np.tanh(2 * OBS[[0, 1, 3, 4], 2])  # action vertex 1: class 1
    want[2, [0, 2]] = np.tanh(2 * OBS[2, [0, 1]])  # action vertex 0: classes 0 and 2
    want[5, [0, 2]] = np.tanh(2 * OBS[0, [0, 1]])
    np.testing.assert_allclose(actions, want, rtol=0, atol=1e-15)


def test_act_refuses_misshapen_inputs_and_unknown_roots():
    policy = _hand_made().policy()
    with pytest.raises(ValueError):
        policy.act(np.array([3]), np.zeros((1, 3)))
    with pytest.raises(ValueError):
        policy.act(np.array([3]), np.zeros(4))
    with pytest.raises(ValueError):
        policy.act(np.array([3, 3]), np.zeros((1, 4)))
    for bad in (-1, 6):
        with pytest.raises(ValueError):
            policy.act(np.array([bad]), np.zeros((1, 4)))
    assert policy.act(np.array([5]), np.zeros((1, 4))).shape == (1, 3)  # the last vertex
    assert policy.act(np.zeros(0, np.int32), np.zeros((0, 4))).shape == (0, 3)


ARITHMETIC = [0, 1, 2, 3, 4, 10, 11, 12, 13, 14]  # no libm call: results exact anywhere


def _evolved(seed=0, n_roots=30, generations=3, **program) -> Population:
    cfg = config_from_dict({"graph": {"algorithm": "matpg", "n_roots": n_roots,
                                      "p_destination_is_action": 0.5},
                            "program": {"init_max_lines": 6, "instructions": ARITHMETIC,
                                        **program}})
    pop = Population(*build_params(cfg, 4, 6))
    rng = np.random.default_rng(seed)
    pop.initialise(rng)
    for _ in range(generations):
        roots = pop.roots()
        teams = roots[pop.graph.kind[roots] == TEAM]
        pop.populate(teams, rng, np.zeros(0, np.int64))
    return pop


def _naive_path(pop, genomes, root, obs):
    path = [root]
    while pop.graph.kind[path[-1]] == TEAM:
        best, target = -math.inf, None
        programs, targets = pop.graph.edges(path[-1])
        for p, t in zip(programs, targets, strict=True):
            b = naive.bid(naive.run_genome(*genomes[p], obs))
            if b >= best:
                best, target = b, int(t)
        path.append(target)
    return path


def test_policy_paths_programs_and_actions_are_those_of_the_pure_python_interpreter():
    pop = _evolved(generations=5)
    genomes = oracle.genomes(pop)
    tab = oracle.table(pop.graph)
    vertices = {v: ("team" if k == TEAM else "action", e) for v, (k, e) in tab.items()}
    policy = pop.policy()
    rng = np.random.default_rng(1)
    roots = np.repeat(pop.roots(), 3)
    obs = rng.normal(size=(len(roots), 4))
    actions = policy.act(roots, obs)
    total = 0
    for i, root in enumerate(roots.tolist()):
        path = _naive_path(pop, genomes, root, obs[i])
        assert policy.path(root, obs[i]) == path
        executed = [p for v in path for p, _ in tab[v][1]]
        assert policy.executed_programs(root, obs[i]).tolist() == executed
        total += int(policy.code_length[executed].sum())
        want = naive.act_graph(root, obs[i], genomes, vertices)
        np.testing.assert_allclose(actions[i], want, rtol=1e-12, atol=1e-12)
    assert policy.instructions_executed(roots, obs) == total
    assert max(len(policy.path(int(r), o)) for r, o in zip(roots, obs, strict=True)) > 2


def test_run_programs_gives_raw_results_per_observation_and_program():
    policy = _hand_made().policy()
    out = policy.run_programs(np.array([0, 3, 4, 5]), OBS)
    assert out.dtype == np.float64 and out.shape == (len(OBS), 4)
    assert out[:, :2].tolist() == (2 * OBS[:, [0, 3]]).tolist()
    assert np.all(np.isnan(out[:, 2]))  # raw: nan is kept
    assert out[:, 3].tolist() == (2 * OBS[:, 0]).tolist()


def test_an_action_roots_champion_is_that_vertex_and_its_programs_alone():
    pop = _hand_made()
    arrays = champion_arrays(pop, 1)
    assert int(arrays["root"]) == 0 and arrays["vertex_kind"].tolist() == [ACTION]
    assert arrays["edge_program"][0, :1].tolist() == [0]
    assert arrays["edge_target"][0, :1].tolist() == [1]
    assert arrays["program_length"].tolist() == [1]
    assert arrays["program_lines"].tolist() == [_line(1, 0, 2, 2, 2, 2)]


# ----------------------------------------------------------------- champions


def test_reachable_is_every_vertex_below_a_root_ascending():
    pop = _evolved(seed=1)
    tab = oracle.table(pop.graph)
    for root in pop.roots().tolist():
        got = reachable(pop, root)
        assert got.dtype == np.int64 and got.tolist() == oracle.reachable(tab, root)
    assert reachable(_hand_made(), 3).tolist() == [0, 1, 2, 3]
    assert reachable(_hand_made(), 1).tolist() == [1]


def _deepest_team(pop):
    tab = oracle.table(pop.graph)
    teams = [int(r) for r in pop.roots() if tab[int(r)][0] == TEAM]
    return max(teams, key=lambda r: len(oracle.reachable(tab, r)))


@pytest.mark.parametrize("seed", [2, 3])
def test_champion_arrays_hold_the_reachable_vertices_renumbered_with_their_programs(seed):
    pop = _evolved(seed=seed)
    n = pop.graph.n_vertices
    rng = np.random.default_rng(seed)
    pop.score_sum[:n] = rng.normal(size=(n, 1))
    pop.score_count[:n] = rng.integers(0, 9, size=n)
    pop.archive.add(3, np.ones(4), 1.0)
    pop.generation = 6
    root = _deepest_team(pop)
    tab, genomes = oracle.table(pop.graph), oracle.genomes(pop)
    before = {k: v.copy() for k, v in pop.to_arrays().items()}
    kept = oracle.reachable(tab, root)
    assert kept != list(range(len(kept)))
    arrays = champion_arrays(pop, root)
    after = pop.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)  # pop untouched
    assert not [k for k in arrays if k.startswith("archive_")]
    assert set(arrays) == {k for k in before if not k.startswith("archive_")} | {"root"}
    for k in arrays:
        if k in before:
            assert arrays[k].dtype == before[k].dtype, k
    new_id = {old: i for i, old in enumerate(kept)}
    assert int(arrays["root"]) == new_id[root]
    assert int(arrays["generation"]) == 6
    live = sorted({p for v in kept for p, _ in tab[v][1]})
    new_pid = {old: i for i, old in enumerate(live)}
    assert len(arrays["program_start"]) == len(live)
    assert len(arrays["vertex_kind"]) == len(kept)
    for old in kept:
        new = new_id[old]
        kind, edges = tab[old]
        k = len(edges)
        assert arrays["vertex_kind"][new] == kind and arrays["vertex_n_edges"][new] == k
        want_targets = [t if kind == ACTION else new_id[t] for _, t in edges]
        assert arrays["edge_target"][new, :k].tolist() == want_targets
        assert arrays["edge_program"][new, :k].tolist() == [new_pid[p] for p, _ in edges]
    lines = arrays["program_lines"]
    for old, new in new_pid.items():
        s, length = arrays["program_start"][new], arrays["program_length"][new]
        assert np.array_equal(lines[s:s + length], genomes[old][0])
        assert np.array_equal(arrays["program_constants"][new], genomes[old][1])
    assert arrays["score_sum"].tolist() == pop.score_sum[kept].tolist()
    assert arrays["score_count"].tolist() == pop.score_count[kept].tolist()


def test_a_saved_champion_loads_as_the_same_agent(tmp_path):
    cfg = config_from_dict({"graph": {"algorithm": "matpg", "n_roots": 30,
                                      "p_destination_is_action": 0.5},
                            "program": {"init_max_lines": 6, "n_constants": 3}})
    pop = Population(*build_params(cfg, 4, 6))
    rng = np.random.default_rng(4)
    pop.initialise(rng)
    for _ in range(3):
        roots = pop.roots()
        pop.populate(roots[pop.graph.kind[roots] == TEAM], rng, np.zeros(0, np.int64))
    root = _deepest_team(pop)
    path = tmp_path / "champion.npz"
    save_champion(path, pop, root, cfg, generation=9, n_obs=4, n_actions=6)
    champ = load_champion(path)
    assert champ.generation == 9 and champ.config_yaml == dump_config(cfg)
    assert champ.config == cfg
    assert champ.population.pp.n_constants == 3 and champ.population.gp.n_actions == 6
    want = champion_arrays(pop, root)
    assert champ.root == int(want["root"])
    assert oracle.table(champ.population.graph) == {
        v: (int(want["vertex_kind"][v]),
            [(int(want["edge_program"][v, e]), int(want["edge_target"][v, e]))
             for e in range(int(want["vertex_n_edges"][v]))])
        for v in range(len(want["vertex_kind"]))}
    obs = rng.normal(size=(20, 4))
    np.testing.assert_array_equal(
        champ.policy.act(np.full(20, champ.root, np.int32), obs),
        pop.policy().act(np.full(20, root, np.int32), obs))
    with np.load(path) as z:
        assert int(z["n_obs"]) == 4 and int(z["n_actions"]) == 6


def test_load_champion_refuses_what_is_not_a_champion(tmp_path):
    with pytest.raises(ValueError, match="no such"):
        load_champion(tmp_path / "absent.npz")
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ValueError, match="not a champion"):
        load_champion(text)
    other = tmp_path / "other.npz"
    np.savez(other, vertex_kind=np.zeros(1, np.int8))
    with pytest.raises(ValueError, match="'root'"):
        load_champion(other)
