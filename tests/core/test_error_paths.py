"""Error paths of the graph and the policy that no other test reaches: type and message."""

import numpy as np
import pytest

from matpg.core.graph import Graph
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX

N_OBS = 5


def _graph() -> Graph:
    """Action vertices 0 and 1, team 2 -> (0, 1), team 3 -> (2, 4): vertex 4 is not there."""
    g = Graph(capacity=4)
    g.add_vertex(ACTION_VERTEX, [0], [0])
    g.add_vertex(ACTION_VERTEX, [1], [1])
    g.add_vertex(TEAM_VERTEX, [0, 1], [0, 1])
    g.add_vertex(TEAM_VERTEX, [0, 1], [2, 4])
    return g


def test_count_targets_refuses_an_edge_at_an_id_of_n_or_more():
    g = _graph()
    with pytest.raises(IndexError, match="an edge points at vertex 4, of 4"):
        g.count_targets(np.array([2, 3]), 4)
    with pytest.raises(IndexError, match="an edge points at vertex 4, of 4"):
        g.incoming()  # n_vertices is 4
    # n = 5 holds id 4: counted.
    assert g.count_targets(np.array([2, 3]), 5).tolist() == [1, 1, 1, 0, 1]
    assert g.count_targets(np.array([2]), 2).tolist() == [1, 1]


@pytest.fixture(scope="module")
def policy():
    pop = Population(ProgramParams(n_obs=N_OBS, init_max_lines=5),
                     GraphParams(n_actions=2, n_roots=4, team_ratio=0.0))
    pop.initialise(np.random.default_rng(0))
    return pop.policy()


@pytest.mark.parametrize("shape", [(3, N_OBS + 1), (3, N_OBS - 1), (N_OBS,), (1, 3, N_OBS)])
def test_act_refuses_observations_of_another_shape(policy, shape):
    with pytest.raises(ValueError, match=rf"observations must be \(n, {N_OBS}\), found "
                                         rf"\({shape[0]},"):
        policy.act(np.zeros(shape[0], np.int32), np.zeros(shape))


@pytest.mark.parametrize("roots", [np.zeros(4, np.int32), np.zeros(2, np.int32),
                                   np.zeros((3, 1), np.int32), np.int32(0)])
def test_act_refuses_roots_of_another_shape(policy, roots):
    with pytest.raises(ValueError, match=r"roots must be \(3,\), found"):
        policy.act(roots, np.zeros((3, N_OBS)))


def test_act_refuses_roots_that_are_not_vertex_ids(policy):
    n = len(policy.vertex_kind)
    obs = np.zeros((2, N_OBS))
    for bad in ([0, n], [-1, 0], [n + 5, 1]):
        with pytest.raises(ValueError, match="roots must be vertex ids of this policy"):
            policy.act(np.array(bad), obs)
    # The first and the last vertex are agents; no rows at all is fine too.
    assert policy.act(np.array([0, n - 1]), obs).shape == (2, 2)
    assert policy.act(np.zeros(0, np.int32), np.zeros((0, N_OBS))).shape == (0, 2)


@pytest.mark.parametrize("which", ["negative", "past the graph"])
def test_populate_refuses_a_parent_that_is_no_vertex_of_the_step(which):
    """Ids past the graph (e.g. from before a removal, which renumbers the vertices) are
    no parents: cloning them would copy stale rows. Nothing is changed."""
    pop = Population(ProgramParams(n_obs=N_OBS, init_max_lines=5),
                     GraphParams(n_actions=2, n_roots=4, team_ratio=0.0))
    pop.initialise(np.random.default_rng(0))
    n = pop.graph.n_vertices
    parent = {"negative": -1, "past the graph": n}[which]
    before = pop.to_arrays()
    with pytest.raises(ValueError, match=rf"populate: parent {parent} is no vertex id "
                                         rf"\(0\.\.{n - 1}\)"):
        pop.populate(np.array([1, parent]), np.random.default_rng(1), removed=np.array([0]))
    after = pop.to_arrays()
    assert before.keys() == after.keys()
    assert all(np.array_equal(before[k], after[k]) for k in before)
