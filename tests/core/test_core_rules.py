"""The rules of ``matpg.core.population``, each against a hand-made or pure-Python oracle."""

import numpy as np
import pytest

from matpg.config import config_from_dict
from matpg.core.archive import BehaviourArchive
from matpg.core.graph import MAX_EDGES
from matpg.core.population import GraphParams, Population, build_params
from matpg.core.program import ProgramParams, mutate_unique, random_program
from tests.core import graph_oracle as oracle
from tests.core.graph_oracle import ACTION, TEAM

SMALL = dict(n_obs=4, init_max_lines=4, instructions=(0, 1, 2, 4))


def _pop(n_roots=30, team_ratio=0.34, seed=0, n_tasks=1, pp=None, **graph) -> Population:
    pop = Population(ProgramParams(**(SMALL | (pp or {}))),
                     GraphParams(n_actions=6, n_roots=n_roots, team_ratio=team_ratio, **graph),
                     n_tasks=n_tasks)
    pop.initialise(np.random.default_rng(seed))
    return pop


def _split(pop, rng):
    """Per kind: parents (a quarter of the roots), the rest removed (and deleted)."""
    roots = pop.roots()
    kinds = pop.graph.kind[roots]
    pools, removed = {}, []
    for kind in (TEAM, ACTION):
        sub = roots[kinds == kind]
        if len(sub):
            pools[kind] = rng.choice(sub, size=max(1, len(sub) // 4), replace=False)
            removed.append(np.setdiff1d(sub, pools[kind]))
    return pools, np.sort(np.concatenate(removed)).astype(np.int64)


def _generation(pop, rng):
    pools, removed = _split(pop, rng)
    targets = {TEAM: pop.gp.n_team_roots, ACTION: pop.gp.n_roots - pop.gp.n_team_roots}
    pop.refill(pools, targets, removed, rng)
    pop.remove_roots(removed)


def _evolved(seed=0, generations=3, **kw) -> Population:
    pop = _pop(seed=seed, **kw)
    rng = np.random.default_rng(seed + 100)
    for _ in range(generations):
        _generation(pop, rng)
    return pop


def _owners(tab) -> dict:
    """program -> set of vertices with an edge running it."""
    out: dict = {}
    for v, (_, edges) in tab.items():
        for p, _ in edges:
            out.setdefault(p, set()).add(v)
    return out


# ----------------------------------------------------------------- parameters


@pytest.mark.parametrize(("n_roots", "ratio", "teams", "actions"),
                         [(1500, 0.33333, 499, 1000), (150, 0.33333, 49, 100),
                          (7, 0.5, 3, 3), (10, 0.0, 0, 10), (9, 0.34, 3, 5)])
def test_team_and_action_root_counts_are_floors(n_roots, ratio, teams, actions):
    gp = GraphParams(n_actions=6, n_roots=n_roots, team_ratio=ratio)
    assert (gp.n_team_roots, gp.n_action_roots) == (teams, actions)


def test_build_params_carries_the_sizes_and_the_resolved_team_ratio():
    for algo, ratio in (("matpg", 0.33333), ("maple", 0.0)):
        cfg = config_from_dict({"graph": {"algorithm": algo, "n_roots": 40},
                                "program": {"n_constants": 3, "max_lines": 150}})
        pp, gp = build_params(cfg, 17, 5)
        assert (pp.n_obs, pp.n_constants, pp.max_lines) == (17, 3, 150)
        assert (gp.n_actions, gp.n_roots, gp.team_ratio) == (5, 40, ratio)
        assert gp.max_team_edges == cfg.graph.max_team_edges


# ----------------------------------------------------------------- initialisation


@pytest.mark.parametrize(("init_edges", "want_edges"), [(3, 3), (8, 6), (1, 1)])
def test_initialise_builds_teams_over_two_private_action_vertices_then_action_roots(
        init_edges, want_edges):
    pop = _pop(n_roots=10, team_ratio=0.34, init_action_edges=init_edges)
    t = pop.gp.n_team_roots
    assert t == 3
    tab = oracle.table(pop.graph)
    # vertex order: (action, action, team) per team, then the n_roots - T action roots
    assert [tab[v][0] for v in tab] == [ACTION, ACTION, TEAM] * t + [ACTION] * (10 - t)
    for i in range(t):
        team = 3 * i + 2
        assert [target for _, target in tab[team][1]] == [team - 2, team - 1]
    for kind, edges in tab.values():
        if kind == ACTION:
            classes = [c for _, c in edges]
            assert len(classes) == want_edges and classes == sorted(set(classes))
    # every edge has its own fresh program
    programs = [p for _, edges in tab.values() for p, _ in edges]
    assert sorted(programs) == list(range(pop.programs.n_programs))
    assert oracle.incoming(tab) == {v: int(v in {3 * i + j for i in range(t) for j in (0, 1)})
                                    for v in tab}
    assert pop.roots().tolist() == oracle.roots(tab)
    assert len(pop.roots()) == 10
    n = pop.graph.n_vertices
    assert not pop.score_sum[:n].any() and not pop.score_count[:n].any()


# ----------------------------------------------------------------- scores


def test_record_adds_returns_and_counts_and_mean_scores_divides_them():
    pop = _pop(n_roots=6, team_ratio=0.0, n_tasks=2)
    roots = pop.roots()
    pop.record(roots[:2], np.array([[3.0, -6.0], [1.0, 2.0]]), np.array([3, 1]))
    pop.record(roots[:1], np.array([[5.0, 2.0]]), np.array([1]))
    means = pop.mean_scores(roots[:3])
    assert means.shape == (3, 2)
    assert means.tolist() == [[2.0, -1.0], [1.0, 2.0], [-np.inf, -np.inf]]
    assert pop.score_count[roots[:3]].tolist() == [4, 1, 0]
    assert pop.score_count.dtype == np.int32 and pop.score_sum.dtype == np.float64


def test_new_vertices_start_unscored_even_in_rows_freed_by_a_removal():
    pop = _pop(n_roots=20, team_ratio=0.34, n_tasks=2)
    rng = np.random.default_rng(1)
    n = pop.graph.n_vertices
    pop.score_sum[:n] = 7.0
    pop.score_count[:n] = 3
    pools, removed = _split(pop, rng)
    remap = pop.remove_roots(removed)
    assert pop.graph.n_vertices < n  # rows n_vertices.. hold the removed ones' scores
    before = pop.graph.n_vertices
    parents = remap[np.concatenate(list(pools.values()))].astype(np.int64)
    assert np.all(parents >= 0)
    children = pop.populate(parents, rng, np.zeros(0, np.int64))
    new = np.arange(before, pop.graph.n_vertices)
    assert len(new) >= len(children) > 0
    assert not pop.score_sum[new].any() and not pop.score_count[new].any()
    assert np.all(pop.mean_scores(children) == -np.inf)
    assert pop.score_sum.shape[1] == 2 and len(pop.score_sum) >= pop.graph.n_vertices
    assert len(pop.score_count) >= pop.graph.n_vertices
    assert pop.score_count.dtype == np.int32 and pop.score_sum.dtype == np.float64


def test_score_arrays_grow_with_the_graph_keeping_old_scores():
    pop = _pop(n_roots=6, team_ratio=0.0, n_tasks=3)
    n = pop.graph.n_vertices
    pop.score_sum[:n] = np.arange(3 * n).reshape(n, 3)
    pop.score_count[:n] = np.arange(n) + 1
    programs, classes = pop.graph.edges(0)
    for _ in range(1100):  # past the first capacity (1024 rows)
        pop._new_vertex(ACTION, programs, classes)
    nv = pop.graph.n_vertices
    assert pop.score_sum.shape[0] >= nv and pop.score_count.shape[0] >= nv
    assert pop.score_sum.shape[1] == 3
    assert pop.score_sum.dtype == np.float64 and pop.score_count.dtype == np.int32
    assert pop.score_sum[:n].tolist() == np.arange(3 * n).reshape(n, 3).tolist()
    assert pop.score_count[:n].tolist() == (np.arange(n) + 1).tolist()
    assert not pop.score_sum[n:nv].any() and not pop.score_count[n:nv].any()


# ----------------------------------------------------------------- removal


def test_roots_are_int64_ascending_and_root_kinds_are_their_vertex_kinds():
    pop = _evolved(generations=2)
    roots = pop.roots()
    assert roots.dtype == np.int64 and np.all(np.diff(roots) > 0)
    assert roots.tolist() == oracle.roots(oracle.table(pop.graph))
    assert pop.root_kinds(roots).tolist() == pop.graph.kind[roots].tolist()


@pytest.mark.parametrize("seed", range(6))
def test_orphans_and_roots_after_removal_are_those_of_a_pure_python_deletion(seed):
    """Removed roots go; action vertices whose every incoming edge came from removed teams
    go with them (orphans); teams left without incoming edges become (emergent) roots;
    removing an action root takes nothing else (its edges point at classes)."""
    rng = np.random.default_rng(seed)
    pop = oracle.random_dag(rng, n_vertices=60)
    tab = oracle.table(pop.graph)
    for _ in range(8):
        removed = oracle.random_removal(rng, pop, p=rng.uniform(0.2, 0.9))
        want = oracle.removal(tab, removed)
        orphans = pop.orphaned_actions(removed)
        assert orphans.tolist() == want["orphans"]
        after = pop.roots_after_removal(removed)
        assert after.tolist() == want["roots"]
        assert oracle.table(pop.graph) == tab  # predictions edit nothing


def test_emergent_roots_and_orphans_on_a_hand_made_graph():
    pop = oracle.random_dag(np.random.default_rng(0), n_vertices=0)
    p = pop.programs.add(*random_program(pop.pp, np.random.default_rng(1)))
    for _ in range(6):  # 0..5, whose ids are also the six classes
        pop._new_vertex(ACTION, [p], [0])
    a = pop._new_vertex(ACTION, [p] * 6, range(6))  # 6: an action root naming every class
    t1 = pop._new_vertex(TEAM, [p, p], [0, 1])        # 7: over 0 and 1 (alone)
    t2 = pop._new_vertex(TEAM, [p, p, p], [1, 2, 3])  # 8: over 1, 2, 3 (3 shared)
    t3 = pop._new_vertex(TEAM, [p, p], [t1, 4])       # 9: over team 7 and 4
    t4 = pop._new_vertex(TEAM, [p, p, p], [t2, t2, 3])  # 10: twice over team 8, and 3
    t5 = pop._new_vertex(TEAM, [p, p], [t2, 5])       # 11: over team 8 and 5
    assert pop.roots().tolist() == [a, t3, t4, t5]
    assert pop.orphaned_actions(np.array([a])).tolist() == []
    assert pop.roots_after_removal(np.array([a])).tolist() == [t3, t4, t5]
    assert pop.orphaned_actions(np.array([t3])).tolist() == [4]
    assert pop.roots_after_removal(np.array([t3])).tolist() == [a, t1, t4, t5]
    assert pop.orphaned_actions(np.array([t4])).tolist() == []  # 3 is under team 8 too
    assert pop.roots_after_removal(np.array([t4])).tolist() == [a, t3, t5]
    assert pop.orphaned_actions(np.array([t4, t5])).tolist() == [5]
    assert pop.roots_after_removal(np.array([t4, t5])).tolist() == [a, t2, t3]
    assert pop.roots_after_removal(np.array([a, t3, t4, t5])).tolist() == [t1, t2]
    remap = pop.remove_roots(np.array([a, t4, t5]))
    assert remap.tolist() == [0, 1, 2, 3, 4, -1, -1, 5, 6, 7, -1, -1]
    assert pop.roots().tolist() == [6, 7]  # teams 8 and 9, renumbered
    assert pop.graph.incoming().tolist() == [1, 2, 1, 1, 1, 1, 0, 0]


@pytest.mark.parametrize("seed", range(5))
def test_remove_roots_leaves_the_graph_programs_scores_and_archive_of_the_oracle(seed):
    rng = np.random.default_rng(seed)
    pop = oracle.random_dag(rng, n_vertices=70, n_tasks=2)
    pop.programs.add(*random_program(pop.pp, rng))  # a program no edge runs
    tab = oracle.table(pop.graph)
    genomes = oracle.genomes(pop)
    for pid in rng.choice(pop.programs.n_programs, size=8, replace=False):
        pop.archive.add(int(pid), rng.normal(size=4), float(pid))
    keys = [e[0] for e in pop.archive.entries]
    sums, counts = pop.score_sum.copy(), pop.score_count.copy()
    removed = oracle.random_removal(rng, pop, p=0.6)
    want = oracle.removal(tab, removed)
    n = pop.graph.n_vertices
    predicted = pop.roots_after_removal(removed)
    remap = pop.remove_roots(removed)
    kept = want["kept"]
    new_id = {old: i for i, old in enumerate(kept)}
    assert remap.dtype == np.int32 and remap.shape == (n,)
    assert remap.tolist() == [new_id.get(v, -1) for v in range(n)]
    assert pop.graph.n_vertices == len(kept)
    # the programs left are the live ones, in their old order, genomes unchanged
    live = sorted({p for v in kept for p, _ in want["table"][v][1]})
    new_pid = {old: i for i, old in enumerate(live)}
    assert pop.programs.n_programs == len(live)
    got = oracle.table(pop.graph)
    for old in kept:
        kind, edges = want["table"][old]
        targets = [t if kind == ACTION else new_id[t] for _, t in edges]
        assert got[new_id[old]] == (kind, [(new_pid[p], t) for (p, _), t in
                                           zip(edges, targets, strict=True)])
    for old, new in new_pid.items():
        lines, constants = pop.programs.genome(new)
        assert np.array_equal(lines, genomes[old][0])
        assert np.array_equal(constants, genomes[old][1])
    # zero padding after the edges
    for v in range(pop.graph.n_vertices):
        k = pop.graph.n_edges[v]
        assert not pop.graph.edge_program[v, k:].any() and not pop.graph.edge_target[v, k:].any()
    # scores follow their vertex
    assert pop.score_sum[:len(kept)].tolist() == sums[kept].tolist()
    assert pop.score_count[:len(kept)].tolist() == counts[kept].tolist()
    # archive keys follow their program; freed programs' keys are negative and private
    new_keys = [e[0] for e in pop.archive.entries]
    dead = {}
    for old, new in zip(keys, new_keys, strict=True):
        if old in new_pid:
            assert new == new_pid[old]
        else:
            assert new < 0 and dead.setdefault(old, new) == new
    assert len(set(dead.values())) == len(dead)
    # the roots are those predicted, and the oracle's
    assert pop.roots().tolist() == remap[predicted].tolist()
    assert pop.roots().tolist() == [new_id[r] for r in want["roots"]]


def test_removing_a_non_root_is_refused_and_changes_nothing():
    pop = _evolved(generations=1)
    pop.archive.add(1, np.ones(4), 0.5)
    before = {k: v.copy() for k, v in pop.to_arrays().items()}
    inner = np.flatnonzero(pop.graph.incoming() > 0)
    with pytest.raises(RuntimeError):
        pop.remove_roots(np.array([pop.roots()[0], inner[0]]))
    after = pop.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)


def test_removing_nothing_only_frees_the_programs_no_edge_runs():
    pop = _pop(n_roots=8)
    rng = np.random.default_rng(2)
    tab = oracle.table(pop.graph)
    n_programs = pop.programs.n_programs
    genomes = oracle.genomes(pop)
    extra = pop.programs.add(*random_program(pop.pp, rng))
    pop.archive.add(extra, np.ones(4), 1.0)
    pop.archive.add(2, np.ones(4), 1.0)
    remap = pop.remove_roots(np.zeros(0, np.int64))
    assert remap.tolist() == list(range(len(tab)))
    assert oracle.table(pop.graph) == tab
    assert pop.programs.n_programs == n_programs
    assert all(np.array_equal(pop.programs.genome(p)[0], genomes[p][0]) for p in range(
        n_programs))
    keys = [e[0] for e in pop.archive.entries]
    assert keys[0] < 0 and keys[1] == 2


# ----------------------------------------------------------------- populate


def _tournament_split(pop, rng):
    """Per kind: survivors, winners (parents, removed but not deleted) and losers
    (removed and deleted), as the tournament's outcome."""
    roots = pop.roots()
    kinds = pop.graph.kind[roots]
    parents, removed, deleted = [], [], []
    for kind in (TEAM, ACTION):
        sub = rng.permutation(roots[kinds == kind])
        k = len(sub) // 3
        parents.append(sub[k:2 * k])
        removed.append(sub[k:])
        deleted.append(sub[2 * k:])
    return (np.concatenate(parents), np.sort(np.concatenate(removed)),
            np.sort(np.concatenate(deleted)))


@pytest.mark.parametrize("seed", range(3))
def test_populate_adds_one_root_child_per_parent_and_never_edits_existing_vertices(seed):
    rng = np.random.default_rng(seed)
    pop = _evolved(seed=seed, generations=2, p_destination_is_action=0.5,
                   p_edge_destination_change=0.5)
    winners, removed, deleted = _tournament_split(pop, rng)
    parents = rng.choice(winners, size=len(winners) + 5)  # repeats allowed
    tab, genomes = oracle.table(pop.graph), oracle.genomes(pop)
    n, n_programs = pop.graph.n_vertices, pop.programs.n_programs
    children = pop.populate(parents, rng, removed, deleted)
    assert children.dtype == np.int64 and children.shape == parents.shape
    assert np.all(children >= n) and np.all(np.diff(children) > 0)
    assert pop.graph.kind[children].tolist() == pop.graph.kind[parents].tolist()
    after = oracle.table(pop.graph)
    assert {v: after[v] for v in range(n)} == tab  # pre-existing vertices as they were
    assert all(np.array_equal(pop.programs.genome(p)[0], genomes[p][0])
               for p in range(n_programs))
    assert set(children.tolist()) <= set(oracle.roots(after))
    inc = oracle.incoming(after)
    child_set = set(children.tolist())
    for v in range(n, pop.graph.n_vertices):
        if v not in child_set:  # an action vertex cloned for one child team's edge
            assert after[v][0] == ACTION and inc[v] == 1
            assert any(t == v for c in children for _, t in after[c][1])
    for c in children:
        for _, t in after[c][1]:
            if after[c][0] == TEAM:
                assert t < n or t not in child_set  # no edge to another child
                assert t not in set(removed.tolist())  # never at a root to be removed
                assert t != c
    assert pop.graph.topological_order_ok()
    # removing the roots then breaks no child's edge
    edges = pop.graph.n_edges[children].tolist()
    remap = pop.remove_roots(removed)
    assert np.all(remap[children] >= 0)
    assert pop.graph.n_edges[remap[children]].tolist() == edges
    assert set(remap[children].tolist()) <= set(pop.roots().tolist())


def test_deleted_roots_and_their_orphans_are_no_source_of_copied_edges():
    """Edges added to a child are copies of edges of pre-existing vertices, never of
    deleted roots nor of the action vertices their deletion orphans."""
    pop = _pop(n_roots=60, seed=3, p_edge_addition=0.9, p_edge_destination_change=0.0,
               p_clone_action_vertex=0.0, p_action_edge_addition=0.9,
               p_action_class_swap=0.0, p_change_action_class=0.0)
    rng = np.random.default_rng(4)
    tab = oracle.table(pop.graph)
    owners = _owners(tab)  # one owner per program after initialisation
    winners, removed, deleted = _tournament_split(pop, rng)
    banned = set(deleted.tolist()) | set(pop.orphaned_actions(deleted).tolist())
    n_programs = pop.programs.n_programs
    children = pop.populate(winners, rng, removed, deleted)
    after = oracle.table(pop.graph)
    sources = set()
    for parent, child in zip(winners, children, strict=True):
        allowed = set(tab[int(parent)][1])
        for p, t in after[int(child)][1]:
            if p < n_programs:  # an old program: the parent's edge, or a copied one
                (owner,) = owners[p]
                assert owner not in banned, (p, owner)
                assert tab[owner][0] == tab[int(parent)][0]  # from a vertex of its kind
                assert (p, t) in set(tab[owner][1])
                if (p, t) not in allowed:
                    sources.add(tab[owner][0])
    assert sources == {ACTION, TEAM}  # both kinds copied edges


def test_new_team_destinations_are_pre_existing_teams_that_stay():
    """A changed destination that is a team is a pre-existing team that is neither
    deleted nor to be removed (a tournament winner may breed, it is still removed)."""
    pop = _evolved(seed=1, generations=2, n_roots=45, p_program_mutation=1.0,
                   p_edge_destination_change=1.0, p_destination_is_action=0.0,
                   p_clone_action_vertex=0.0)
    rng = np.random.default_rng(5)
    winners, removed, deleted = _tournament_split(pop, rng)
    n = pop.graph.n_vertices
    teams = set(np.flatnonzero(pop.graph.kind[:n] == TEAM).tolist())
    allowed = teams - set(removed.tolist())
    parents = winners[pop.graph.kind[winners] == TEAM]
    children = pop.populate(np.repeat(parents, 40), rng, removed, deleted)
    targets = {t for c in children for t in pop.graph.edges(c)[1].tolist()}
    assert targets == allowed  # each of them, and only them


def test_new_action_destinations_are_clones_of_the_action_roots_left_after_deletion():
    """A changed destination that is an action vertex is a fresh copy of an action root
    that stays once the deleted roots are gone: a winner's may be copied, a loser's not."""
    pop = _evolved(seed=2, generations=2, n_roots=60, p_program_mutation=1.0,
                   p_edge_destination_change=1.0, p_destination_is_action=1.0,
                   p_clone_action_vertex=0.0)
    rng = np.random.default_rng(6)
    winners, removed, deleted = _tournament_split(pop, rng)
    tab = oracle.table(pop.graph)
    n = pop.graph.n_vertices
    left = pop.roots_after_removal(deleted)
    allowed = {int(r) for r in left if tab[int(r)][0] == ACTION}
    by_edges = {}
    for v in allowed | {int(r) for r in pop.roots()}:
        by_edges.setdefault(tuple(tab[v][1]), set()).add(v)
    parents = winners[pop.graph.kind[winners] == TEAM]
    children = pop.populate(np.repeat(parents, 6), rng, removed, deleted)
    after = oracle.table(pop.graph)
    origins = set()
    for c in children:
        for _, t in after[int(c)][1]:
            assert t >= n and after[t][0] == ACTION  # a fresh clone
            (origin,) = by_edges[tuple(after[t][1])]
            assert origin in allowed
            origins.add(origin)
    assert origins & set(winners.tolist())  # winners' action roots are copied too


def _action_only(max_edges, n_actions, seed=0):
    pop = Population(ProgramParams(**SMALL),
                     GraphParams(n_actions=n_actions, n_roots=40, max_action_edges=max_edges,
                                 p_action_edge_deletion=0.0, p_action_edge_addition=0.9))
    rng = np.random.default_rng(seed)
    pop.initialise(rng)
    children = pop.populate(pop.roots(), rng, np.zeros(0, np.int64))
    return pop, children, rng


def test_action_edges_grow_up_to_max_action_edges():
    pop, children, _ = _action_only(max_edges=4, n_actions=6)
    counts = pop.graph.n_edges[children]
    assert counts.min() >= 3 and counts.max() == 4  # three at first, no deletion


def test_a_max_action_edges_beyond_the_class_count_is_the_class_count():
    """Addition stops at min(max_action_edges, n_actions): a larger maximum makes the very
    same draws and population as a maximum equal to the class count."""
    a, children, rng_a = _action_only(max_edges=9, n_actions=5)
    b, _, rng_b = _action_only(max_edges=5, n_actions=5)
    assert a.graph.n_edges[children].max() == 5
    x, y = a.to_arrays(), b.to_arrays()
    assert all(np.array_equal(x[k], y[k]) for k in x)
    assert rng_a.bit_generator.state == rng_b.bit_generator.state


def _action_children(seed=0, **graph):
    pop = _pop(n_roots=20, team_ratio=0.0, seed=seed, p_action_edge_deletion=0.0,
               p_action_edge_addition=0.0, p_action_class_swap=0.0, **graph)
    parents = pop.roots()
    tab, n_programs = oracle.table(pop.graph), pop.programs.n_programs
    children = pop.populate(parents, np.random.default_rng(seed + 1), np.zeros(0, np.int64))
    after = oracle.table(pop.graph)
    return [(tab[int(p)][1], after[int(c)][1]) for p, c in zip(parents, children, strict=True)
            ], n_programs, pop


def test_each_action_edge_is_mutated_when_p_action_edge_mutation_is_one():
    pairs, n_programs, pop = _action_children(p_action_edge_mutation=1.0,
                                              p_change_action_class=0.0)
    for parent, child in pairs:
        assert [c for _, c in child] == [c for _, c in parent]  # classes kept
        assert all(p >= n_programs for p, _ in child)  # every program a new one
    assert pop.mutation_stats["programs"] == sum(len(c) for _, c in pairs)


def test_one_action_edge_is_mutated_when_p_action_edge_mutation_is_tiny():
    pairs, n_programs, pop = _action_children(p_action_edge_mutation=0.02,
                                              p_change_action_class=0.0)
    for parent, child in pairs:
        assert [c for _, c in child] == [c for _, c in parent]
        new = [p >= n_programs for p, _ in child]
        assert sum(new) == 1
        assert [e for e, n in zip(child, new, strict=True) if not n] == [
            e for e, n in zip(parent, new, strict=True) if not n]  # the others untouched
    assert pop.mutation_stats["programs"] == len(pairs)


def test_a_mutated_action_edge_changes_class_to_an_absent_one_with_p_change_action_class():
    pairs, n_programs, _ = _action_children(p_action_edge_mutation=1.0,
                                            p_change_action_class=1.0)
    changed, gained = 0, set()
    for parent, child in pairs:
        classes = [c for _, c in child]
        assert len(classes) == len(parent) and classes == sorted(set(classes))
        changed += len(set(classes) - {c for _, c in parent})
        gained |= set(classes) - {c for _, c in parent}
    assert changed > len(pairs)
    assert gained == set(range(6))  # any absent class may be drawn


def test_classes_are_swapped_only_between_three_or_more_edges():
    """Class swaps (p_action_class_swap) need more than two edges: a two-edge vertex keeps
    each untouched program on its class, a three-edge one may move it to another."""
    moved = {}
    for n_edges in (2, 3):
        pop = _pop(n_roots=30, team_ratio=0.0, init_action_edges=n_edges,
                   p_action_edge_deletion=0.0, p_action_edge_addition=0.0,
                   p_action_class_swap=0.9, p_action_edge_mutation=0.02,
                   p_change_action_class=0.0)
        tab, n_programs = oracle.table(pop.graph), pop.programs.n_programs
        parents = pop.roots()
        children = pop.populate(parents, np.random.default_rng(2), np.zeros(0, np.int64))
        after = oracle.table(pop.graph)
        moved[n_edges] = sum(1 for p, c in zip(parents, children, strict=True)
                             for e in after[int(c)][1]
                             if e[0] < n_programs and e not in set(tab[int(p)][1]))
    assert moved[2] == 0 and moved[3] > 0


def test_team_mutation_at_p_program_mutation_one_mutates_every_edge():
    pop = _evolved(seed=4, generations=1, p_program_mutation=1.0, p_clone_action_vertex=0.0,
                   p_edge_destination_change=0.0)
    teams = pop.roots()[pop.root_kinds(pop.roots()) == TEAM]
    n, n_programs = pop.graph.n_vertices, pop.programs.n_programs
    children = pop.populate(teams, np.random.default_rng(0), np.zeros(0, np.int64))
    assert pop.graph.n_vertices == n + len(teams)  # no clone
    for c in children:
        programs, targets = pop.graph.edges(c)
        assert np.all(programs >= n_programs) and np.all(targets < n)
        assert pop.gp.min_team_edges <= len(programs) <= pop.gp.max_team_edges


def test_team_mutation_at_p_clone_one_points_each_action_edge_at_a_mutated_clone():
    pop = _evolved(seed=5, generations=1, p_program_mutation=1.0, p_clone_action_vertex=1.0)
    teams = pop.roots()[pop.root_kinds(pop.roots()) == TEAM]
    tab, n, n_programs = oracle.table(pop.graph), pop.graph.n_vertices, pop.programs.n_programs
    children = pop.populate(teams, np.random.default_rng(0), np.zeros(0, np.int64))
    after = oracle.table(pop.graph)
    clones = 0
    for c in children:
        for p, t in after[int(c)][1]:
            if t >= n:  # a clone: the program kept, the clone's own edges mutated
                clones += 1
                assert p < n_programs and after[t][0] == ACTION
                assert any(q >= n_programs for q, _ in after[t][1])
                classes = [k for _, k in after[t][1]]
                assert classes == sorted(set(classes))
            else:  # a team edge: its program mutated
                assert tab[t][0] == TEAM and p >= n_programs
    assert clones > len(children)


# ----------------------------------------------------------------- refill


@pytest.mark.parametrize("seed", range(3))
def test_refill_brings_each_kind_to_its_target_once_the_removed_roots_are_gone(seed):
    rng = np.random.default_rng(seed)
    pop = _evolved(seed=seed, generations=2, n_roots=40)
    pools, removed = _split(pop, rng)
    targets = {TEAM: pop.gp.n_team_roots, ACTION: pop.gp.n_roots - pop.gp.n_team_roots}
    n = pop.graph.n_vertices
    children = pop.refill(pools, targets, removed, rng)
    assert children.dtype == np.int64
    assert set(pop.graph.kind[children].tolist()) == {TEAM, ACTION}
    assert np.all(children >= n)
    kinds = pop.graph.kind[pop.roots_after_removal(removed)]
    assert (int((kinds == TEAM).sum()), int((kinds == ACTION).sum())) == (
        targets[TEAM], targets[ACTION])
    predicted = pop.roots_after_removal(removed)
    remap = pop.remove_roots(removed)
    assert pop.roots().tolist() == remap[predicted].tolist()
    assert set(remap[children].tolist()) <= set(pop.roots().tolist())


def test_refill_adds_nothing_when_the_targets_are_met_or_no_pool_can_breed():
    pop = _pop(n_roots=12)
    tab = oracle.table(pop.graph)
    roots = pop.roots()
    teams, actions = roots[pop.root_kinds(roots) == TEAM], roots[pop.root_kinds(roots) == ACTION]
    met = {TEAM: len(teams), ACTION: len(actions) - 2}
    out = pop.refill({TEAM: teams, ACTION: actions}, met, np.zeros(0, np.int64),
                     np.random.default_rng(0))
    assert out.dtype == np.int64 and out.shape == (0,)
    assert oracle.table(pop.graph) == tab
    # teams wanted, but only action parents: only action children
    out = pop.refill({ACTION: actions}, {TEAM: len(teams) + 3, ACTION: len(actions) + 2},
                     np.zeros(0, np.int64), np.random.default_rng(0))
    assert len(out) == 2 and np.all(pop.graph.kind[out] == ACTION)
    out = pop.refill({ACTION: actions}, {ACTION: 99}, np.zeros(0, np.int64),
                     np.random.default_rng(0), max_rounds=0)
    assert out.dtype == np.int64 and out.shape == (0,)


def test_refill_counts_the_roots_left_after_removal_not_the_roots_now():
    pop = _pop(n_roots=12, team_ratio=0.0)
    roots = pop.roots()
    out = pop.refill({ACTION: roots[:2]}, {ACTION: 12}, roots[:5], np.random.default_rng(0))
    assert len(out) == 5  # five go, five come
    out = pop.refill({ACTION: roots[:2]}, {ACTION: 12}, roots[:5], np.random.default_rng(0))
    assert len(out) == 0


# ----------------------------------------------------------------- programs


def test_mutated_program_appends_a_unique_copy_and_counts_its_rounds():
    pop = _pop(n_roots=6, team_ratio=0.0)
    lines, constants = (x.copy() for x in pop.programs.genome(2))
    n = pop.programs.n_programs
    rng, twin = np.random.default_rng(9), np.random.default_rng(9)
    pid = pop.mutated_program(2, rng)
    assert pid == n and pop.programs.n_programs == n + 1
    want = mutate_unique(lines, constants, pop.pp, twin, BehaviourArchive(), 100)
    got = pop.programs.genome(pid)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert np.array_equal(pop.programs.genome(2)[0], lines)  # the parent untouched
    assert pop.mutation_stats == {"programs": 1, "rounds": 1, "rejections": 0, "cap_hits": 0}
    pop.reset_mutation_stats()
    assert pop.mutation_stats == {"programs": 0, "rounds": 0, "rejections": 0, "cap_hits": 0}


def test_mutated_program_counts_rejections_and_cap_hits():
    """With an archive every finite program matches (infinite tolerance), each call ends at
    the cap: archive_max_retries rounds, all rejected, one cap hit."""
    pop = Population(ProgramParams(n_obs=3, init_max_lines=3, instructions=(0, 1)),
                     GraphParams(n_actions=3, n_roots=4, archive_max_retries=4,
                                 archive_tolerance=np.inf))
    pop.initialise(np.random.default_rng(0))
    pop.archive.add(0, np.array([0.5, -0.25, 0.125]), 0.0)
    rng = np.random.default_rng(1)
    pop.mutated_program(0, rng)
    pop.mutated_program(1, rng)
    assert pop.mutation_stats == {"programs": 2, "rounds": 8, "rejections": 8, "cap_hits": 2}


def test_policy_is_a_snapshot_of_the_graph_and_the_programs():
    pop = _evolved(generations=1, pp={"n_constants": 3, "instructions": (0, 1, 11)})
    policy = pop.policy()
    nv, n = pop.graph.n_vertices, pop.programs.n_programs
    assert (policy.n_obs, policy.n_actions) == (4, 6)
    assert policy.vertex_kind.tolist() == pop.graph.kind[:nv].tolist()
    assert policy.vertex_n_edges.tolist() == pop.graph.n_edges[:nv].tolist()
    assert policy.edge_program.shape == policy.edge_target.shape == (nv, MAX_EDGES)
    assert np.array_equal(policy.edge_program, pop.graph.edge_program[:nv])
    assert np.array_equal(policy.edge_target, pop.graph.edge_target[:nv])
    assert policy.constants.shape == (n, 3)
    assert np.array_equal(policy.constants, pop.programs.constants[:n])
    assert policy.code_start.shape == policy.code_length.shape == (n,)
    saved = policy.edge_program.copy(), policy.edge_target.copy(), policy.vertex_n_edges.copy()
    root = int(pop.roots()[-1])
    pop.graph.set_edges(root, [0], [1])
    pop.graph.kind[0] = 1 - pop.graph.kind[0]
    assert policy.vertex_kind[0] != pop.graph.kind[0]
    assert all(np.array_equal(a, b) for a, b in zip(
        saved, (policy.edge_program, policy.edge_target, policy.vertex_n_edges), strict=True))
    none = _pop(n_roots=4, team_ratio=0.0, pp={"n_constants": 0})
    c = none.policy().constants
    assert c.shape == (none.programs.n_programs, 1) and not c.any()


# ----------------------------------------------------------------- checkpoints


def test_to_arrays_has_the_documented_keys_dtypes_and_shapes():
    pop = _evolved(generations=2, n_tasks=2, pp={"n_constants": 3})
    pop.archive.add(1, np.ones(4), 0.5)
    pop.generation = 7
    a = pop.to_arrays()
    nv, n = pop.graph.n_vertices, pop.programs.n_programs
    spec = {"program_lines": (np.int32, (pop.programs.n_lines, 10)),
            "program_start": (np.int64, (n,)), "program_length": (np.int32, (n,)),
            "program_constants": (np.float64, (n, 3)), "vertex_kind": (np.int8, (nv,)),
            "vertex_n_edges": (np.int32, (nv,)), "edge_program": (np.int32, (nv, MAX_EDGES)),
            "edge_target": (np.int32, (nv, MAX_EDGES)), "score_sum": (np.float64, (nv, 2)),
            "score_count": (np.int32, (nv,)), "archive_keys": (np.int64, (1,)),
            "archive_obs": (np.float64, (1, 4)), "archive_results": (np.float64, (1,))}
    assert set(a) == set(spec) | {"generation"}
    for k, (dtype, shape) in spec.items():
        assert (a[k].dtype, a[k].shape) == (dtype, shape), k
    assert int(a["generation"]) == 7 and a["generation"].shape == ()
    assert int(a["program_length"].sum()) == pop.programs.n_lines


def test_a_population_restored_from_its_arrays_is_the_same_and_evolves_the_same():
    pop = _evolved(generations=2, n_tasks=2)
    rng = np.random.default_rng(3)
    n = pop.graph.n_vertices
    pop.record(np.arange(n), rng.normal(size=(n, 2)), rng.integers(0, 5, size=n))
    for pid in (0, 5, 9):
        pop.archive.add(pid, rng.normal(size=4), float(pid))
    pop.archive.add(-3, rng.normal(size=4), 1.0)
    pop.generation = 4
    copy = Population.from_arrays(pop.to_arrays(), pop.pp, pop.gp)
    assert copy.generation == 4 and copy.n_tasks == 2
    assert oracle.table(copy.graph) == oracle.table(pop.graph)
    assert [(e[0], e[1].tolist(), e[2]) for e in copy.archive.entries] == [
        (e[0], e[1].tolist(), e[2]) for e in pop.archive.entries]
    a, b = pop.to_arrays(), copy.to_arrays()
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    for p in (pop, copy):
        p.reset_mutation_stats()
        _generation(p, np.random.default_rng(8))
    a, b = pop.to_arrays(), copy.to_arrays()
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert copy.mutation_stats == pop.mutation_stats


@pytest.mark.parametrize("how", ["from_arrays", "remove_roots"])
def test_every_vertex_is_pre_existing_for_a_mutation_after_a_load_or_a_removal(how):
    """After ``from_arrays`` or ``remove_roots`` every vertex may give edges to a team
    mutated in place (edges are added up to ``max_team_edges``)."""
    pop = _pop(n_roots=30, seed=1, max_team_edges=6, p_edge_addition=0.99,
               p_clone_action_vertex=0.0, p_edge_destination_change=0.0)
    if how == "from_arrays":
        pop = Population.from_arrays(pop.to_arrays(), pop.pp, pop.gp)
    else:
        pop.remove_roots(pop.roots()[:1])
    teams = pop.roots()[pop.root_kinds(pop.roots()) == TEAM]
    rng = np.random.default_rng(0)
    for t in teams[:4]:
        pop.mutate_team(int(t), rng)
        assert pop.graph.n_edges[t] == 6


# ----------------------------------------------------------------- more rules


def test_graph_params_fix_the_edge_bounds_and_the_retry_cap():
    gp = GraphParams(n_actions=4)
    assert (gp.max_action_edges, gp.min_team_edges, gp.archive_max_retries) == (6, 2, 100)
    assert gp.team_ratio == 0.0 and gp.n_team_roots == 0
    with pytest.raises(TypeError):
        GraphParams()  # the action count has no default


def test_record_gegelati_weighs_the_old_mean_with_the_updated_count():
    """Merged mean ``(m (c + n) + m0 n) / (c + 2 n)`` over ``c + n`` episodes, with ``m``
    the new mean over ``c`` episodes and ``m0`` the old one over ``n``; a first record is
    the new mean."""
    pop = _pop(n_roots=4, team_ratio=0.0, n_tasks=2)
    roots = pop.roots()[:2]
    pop.record_gegelati(roots, np.array([[6.0, -3.0], [4.0, 8.0]]), np.array([3, 2]))
    assert pop.mean_scores(roots).tolist() == [[2.0, -1.0], [2.0, 4.0]]
    assert pop.score_count[roots].tolist() == [3, 2]
    pop.record_gegelati(roots[:1], np.array([[10.0, 0.0]]), np.array([1]))
    # m = (10, 0), c = 1; m0 = (2, -1), n = 3: ((10 * 4 + 2 * 3) / 7, (0 - 3) / 7)
    np.testing.assert_allclose(pop.mean_scores(roots[:1])[0], [46 / 7, -3 / 7], rtol=1e-15)
    assert pop.score_count[roots].tolist() == [4, 2]
    np.testing.assert_allclose(pop.score_sum[roots[0]], 4 * np.array([46 / 7, -3 / 7]))


def test_to_arrays_returns_copies():
    pop = _evolved(generations=1)
    pop.archive.add(0, np.ones(4), 1.0)
    before = {k: np.array(v, copy=True) for k, v in pop.to_arrays().items()}
    mutable = pop.to_arrays()
    for a in mutable.values():
        if a.ndim:
            a[...] = 0 if a.dtype.kind in "iu" else 0.5
    after = pop.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)


def test_populate_treats_every_removed_root_as_deleted_by_default():
    def child_arrays(deleted):
        pop = _evolved(seed=6, generations=1, n_roots=40)
        rng = np.random.default_rng(7)
        winners, removed, _ = _tournament_split(pop, rng)
        if isinstance(deleted, str):
            deleted = removed
        pop.populate(winners, rng, removed, deleted)
        return pop.to_arrays()

    default, explicit, none = (child_arrays(d) for d in (None, "removed", np.zeros(0, int)))
    assert all(np.array_equal(default[k], explicit[k]) for k in default)
    assert not all(np.array_equal(default[k], none[k]) for k in default)  # it matters here


def test_refill_draws_parents_from_each_pool_with_replacement_then_populates():
    """One round of refill (no teams: no root is captured) is ``populate`` of parents
    drawn as ``pool[rng.integers(len(pool), size=missing)]`` per kind, in the targets'
    order, with ``removed`` and ``deleted`` passed on."""
    def start():
        pop = _pop(n_roots=24, team_ratio=0.0, seed=8)
        roots = pop.roots()
        return pop, roots[:4], roots[4:14], roots[9:14]

    pop, pool, removed, deleted = start()
    children = pop.refill({ACTION: pool}, {ACTION: 24}, removed, np.random.default_rng(9),
                          deleted=deleted)
    twin, pool, removed, deleted = start()
    rng = np.random.default_rng(9)
    parents = pool[rng.integers(len(pool), size=10)]
    want = twin.populate(parents, rng, removed, deleted)
    assert children.tolist() == want.tolist()
    a, b = pop.to_arrays(), twin.to_arrays()
    assert all(np.array_equal(a[k], b[k]) for k in a)
