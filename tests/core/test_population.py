"""MAPLE and MATPG populations: initialisation and mutation keep every graph invariant."""

import numpy as np
import pytest

from matpg.core.champion import champion_arrays
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX
from tests.helpers import grown_root


def check_invariants(pop: Population) -> None:
    g = pop.graph
    n = g.n_vertices
    assert g.topological_order_ok(), "cycle"
    n_prog = pop.programs.n_programs
    for v in range(n):
        k = g.n_edges[v]
        programs = g.edge_program[v, :k]
        targets = g.edge_target[v, :k]
        assert np.all((0 <= programs) & (programs < n_prog)), "dangling program"
        if g.kind[v] == ACTION_VERTEX:
            assert 1 <= k <= 6
            assert len(set(targets.tolist())) == k, "class twice"
            assert np.all(np.diff(targets) > 0), "classes not ordered"
            assert np.all((0 <= targets) & (targets < pop.gp.n_actions))
        else:
            assert 2 <= k <= pop.gp.max_team_edges
            assert np.all((0 <= targets) & (targets < n)), "dangling vertex"
            assert v not in targets
    for r in pop.roots():
        assert g.reaches_action(int(r))


def _pop(n_roots=60, team_ratio=0.0, n_obs=7, seed=0):
    pop = Population(ProgramParams(n_obs=n_obs, init_max_lines=20),
                     GraphParams(n_actions=6, n_roots=n_roots, team_ratio=team_ratio))
    pop.initialise(np.random.default_rng(seed))
    return pop


def test_maple_initialisation():
    pop = _pop()
    roots = pop.roots()
    assert len(roots) == 60
    assert np.all(pop.graph.kind[roots] == ACTION_VERTEX)
    assert np.all(pop.graph.n_edges[roots] == 3)
    check_invariants(pop)


def test_matpg_initialisation_sizes():
    pop = _pop(n_roots=1500, team_ratio=0.33333)
    roots = pop.roots()
    kinds = pop.graph.kind[roots]
    assert (kinds == TEAM_VERTEX).sum() == 499
    assert (kinds == ACTION_VERTEX).sum() == 1001
    # each team has two private action vertices
    assert pop.graph.n_vertices == 499 * 3 + 1001
    check_invariants(pop)


@pytest.mark.parametrize("team_ratio", [0.0, 0.33333])
def test_thousands_of_mutations_keep_invariants(team_ratio):
    rng = np.random.default_rng(5)
    pop = _pop(n_roots=30, team_ratio=team_ratio)
    target_teams = pop.gp.n_team_roots
    for _gen in range(60):
        roots = pop.roots()
        kinds = pop.graph.kind[roots]
        removed, pools, targets = [], {}, {}
        for kind, target in ((TEAM_VERTEX, target_teams),
                             (ACTION_VERTEX, pop.gp.n_roots - target_teams)):
            sub = roots[kinds == kind]
            targets[kind] = target
            if not len(sub):
                continue
            pools[kind] = rng.choice(sub, size=max(1, len(sub) // 4), replace=False)
            removed.append(np.setdiff1d(sub, pools[kind]))
        removed = np.concatenate(removed)
        pop.refill(pools, targets, removed, rng)
        check_invariants(pop)
        pop.remove_roots(removed)
        check_invariants(pop)
        roots = pop.roots()
        # sub-population sizes are kept (emergent roots may add a few action roots)
        n_team = int((pop.graph.kind[roots] == TEAM_VERTEX).sum())
        assert n_team == target_teams
        assert len(roots) - n_team >= pop.gp.n_roots - target_teams
    if team_ratio:
        assert pop.graph.n_edges[pop.roots()][pop.graph.kind[pop.roots()] == TEAM_VERTEX].max() > 2


def test_removing_a_non_root_is_refused():
    pop = _pop(n_roots=9, team_ratio=0.34)
    inner = np.flatnonzero(pop.graph.incoming() > 0)
    with pytest.raises(RuntimeError):
        pop.remove_roots(inner[:1])


def test_removed_team_deletes_its_orphaned_actions_and_frees_its_child_teams():
    pop = _pop(n_roots=9, team_ratio=0.34)
    roots = pop.roots()
    teams = roots[pop.graph.kind[roots] == TEAM_VERTEX]
    n_vertices, n_roots = pop.graph.n_vertices, len(roots)
    # a team above team 1 and above team 2's first action vertex
    shared = int(pop.graph.edge_target[teams[2], 0])
    above = pop._new_vertex(TEAM_VERTEX, list(pop.graph.edge_program[teams[1], :2]),
                            [int(teams[1]), shared])
    assert int(teams[1]) not in pop.roots()
    remap = pop.remove_roots(np.array([teams[0], above]))
    # team 0's two private action vertices go with it (the original deletes an action
    # vertex left without incoming edges); team 1 is a root again; the shared action
    # vertex keeps its edge from team 2
    assert pop.graph.n_vertices == n_vertices + 1 - 4
    assert len(pop.roots()) == n_roots - 1
    assert remap[teams[1]] in pop.roots() and remap[shared] >= 0
    check_invariants(pop)


def test_checkpoint_round_trip():
    pop = _pop(n_roots=12, team_ratio=0.34)
    rng = np.random.default_rng(1)
    pop.archive.add(3, np.ones(7), 0.5)
    roots = pop.roots()
    pop.populate(roots[:4], rng, roots[4:8])
    pop.remove_roots(roots[4:8])
    copy = Population.from_arrays(pop.to_arrays(), pop.pp, pop.gp)
    a, b = pop.to_arrays(), copy.to_arrays()
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    obs = np.random.default_rng(2).normal(size=(5, 7))
    r = pop.roots().astype(np.int32)[:5]
    assert np.array_equal(pop.policy().act(r, obs), copy.policy().act(r, obs))


def test_roots_after_removal_are_the_roots_that_remove_roots_leaves():
    """The roots predicted before a removal (refill's counts, validation's candidates) are
    the roots after it: a team freed by a removed team above it is an emergent root, the
    orphaned action vertices of a removed team are not."""
    pop = _pop(n_roots=9, team_ratio=0.34)
    roots = pop.roots()
    teams = roots[pop.graph.kind[roots] == TEAM_VERTEX]
    above = pop._new_vertex(TEAM_VERTEX, list(pop.graph.edge_program[teams[1], :2]),
                            [int(teams[1]), int(pop.graph.edge_target[teams[2], 0])])
    removed = np.array([teams[0], above])
    predicted = pop.roots_after_removal(removed)
    assert int(teams[1]) in predicted
    orphans = pop.graph.edge_target[teams[0], :2]
    assert not set(orphans.tolist()) & set(predicted.tolist())
    remap = pop.remove_roots(removed)
    np.testing.assert_array_equal(remap[predicted], pop.roots())


def test_champion_arrays_keep_each_vertex_with_its_scores():
    """A champion file holds the vertices its root reaches, renumbered in ascending order,
    each with its own scores."""
    pop = _pop(n_roots=12, team_ratio=0.34)
    root = grown_root(pop, np.random.default_rng(3), team_root=True)
    n = pop.graph.n_vertices
    pop.score_sum[:n, 0] = 10.0 * np.arange(n)  # each vertex its own score
    pop.score_count[:n] = np.arange(n) + 1
    kept, stack = {root}, [root]  # the vertices reachable from the root
    while stack:
        v = stack.pop()
        if pop.graph.kind[v] == TEAM_VERTEX:
            for t in pop.graph.edge_target[v, :pop.graph.n_edges[v]].tolist():
                if t not in kept:
                    kept.add(t)
                    stack.append(t)
    kept = sorted(kept)
    assert kept != list(range(len(kept)))  # the renumbering moves vertices
    arrays = champion_arrays(pop, root)
    assert len(arrays["vertex_kind"]) == len(kept)
    assert int(arrays["root"]) == kept.index(root)
    np.testing.assert_array_equal(arrays["score_sum"][:, 0], 10.0 * np.array(kept))
    np.testing.assert_array_equal(arrays["score_count"], np.array(kept) + 1)


def test_checkpoint_arrays_have_the_same_dtypes_however_large_the_population():
    """A population grown past its first capacity (1024 vertices) writes its arrays with the
    dtypes a small one writes: episode counts stay int32, so checkpoints and champion files
    have one format whatever the population size."""
    small, large = _pop(n_roots=12), _pop(n_roots=1500, team_ratio=0.33333)
    assert large.graph.n_vertices > 1024  # grown
    a, b = small.to_arrays(), large.to_arrays()
    assert {k: v.dtype for k, v in b.items()} == {k: v.dtype for k, v in a.items()}
    assert b["score_count"].dtype == np.int32 and b["score_sum"].dtype == np.float64
