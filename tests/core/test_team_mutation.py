"""Team mutation's edge counts (SPEC section 3, ``Population.mutate_team``): edges are
deleted with probability 1, then ``p_edge_deletion``, ``p_edge_deletion**2``, ... (down
to ``min_team_edges``), then added with probability 1, then ``p_edge_addition``, ... (up
to ``max_team_edges``). At probabilities 0 and 1 the counts are exact, so each parameter
is seen to drive its own loop."""

import numpy as np
import pytest

from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.kernels.constants import TEAM_VERTEX


def _children_edges(p_edge_deletion, p_edge_addition, seed=0):
    """``(parent edge counts, child edge counts)`` of one populate step of every team root
    of a small MATPG population, its teams given 2..8 edges (their own two, repeated)."""
    gp = GraphParams(n_actions=6, n_roots=30, team_ratio=0.34, min_team_edges=2,
                     max_team_edges=8, p_edge_deletion=p_edge_deletion,
                     p_edge_addition=p_edge_addition)
    pop = Population(ProgramParams(n_obs=4, init_max_lines=3), gp)
    rng = np.random.default_rng(seed)
    pop.initialise(rng)
    teams = np.array([r for r in pop.roots() if pop.graph.kind[r] == TEAM_VERTEX])
    assert len(teams) >= 7
    for i, v in enumerate(teams):
        programs, targets = pop.graph.edges(v)
        n = 2 + i % 7
        pop.graph.set_edges(v, np.resize(programs, n), np.resize(targets, n))
    parents = pop.graph.n_edges[teams].copy()
    assert parents.min() == 2 and parents.max() == 8
    children = pop.populate(teams, rng, np.zeros(0, np.int64))
    assert (pop.graph.kind[children] == TEAM_VERTEX).all()
    return parents, pop.graph.n_edges[children].copy()


@pytest.mark.parametrize("seed", [0, 1])
def test_edge_addition_follows_p_edge_addition(seed):
    # deletion: exactly one edge (first draw certain, then p = 0), where there is one to
    # spare; addition: p = 1 each time, so edges are added up to the maximum
    parents, children = _children_edges(p_edge_deletion=0.0, p_edge_addition=1.0, seed=seed)
    assert children.tolist() == [8] * len(children)


@pytest.mark.parametrize("seed", [0, 1])
def test_edge_deletion_follows_p_edge_deletion(seed):
    # deletion: p = 1 each time, down to the minimum (2); addition: exactly one edge
    parents, children = _children_edges(p_edge_deletion=1.0, p_edge_addition=0.0, seed=seed)
    assert children.tolist() == [3] * len(children)


def test_one_deletion_then_one_addition_keeps_the_count():
    parents, children = _children_edges(p_edge_deletion=0.0, p_edge_addition=0.0)
    # one edge out (where more than the minimum), one edge in
    assert children.tolist() == np.where(parents > 2, parents, parents + 1).tolist()
