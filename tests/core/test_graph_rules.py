"""The rules of ``matpg.core.graph.Graph``, each against a hand-made or pure-Python oracle."""

import numpy as np
import pytest

from matpg.core.graph import MAX_EDGES, Graph
from tests.core import graph_oracle as oracle
from tests.core.graph_oracle import ACTION, TEAM


def _random_graph(rng, n=60, capacity=8) -> Graph:
    """A random DAG straight into a Graph (teams point at earlier vertices, repeats
    allowed), grown past its first capacity."""
    g = Graph(capacity=capacity)
    for v in range(n):
        if v >= 6 and rng.random() < 0.6:
            k = int(rng.integers(1, 6))
            g.add_vertex(TEAM, rng.integers(1, 500, size=k), rng.integers(0, v, size=k))
        else:
            classes = rng.choice(6, size=int(rng.integers(1, 5)), replace=False)
            g.add_vertex(ACTION, rng.integers(1, 500, size=len(classes)), classes)
    return g


def test_a_new_graph_has_the_documented_dtypes_and_shapes():
    g = Graph(capacity=5)
    assert MAX_EDGES == 30
    assert (g.kind.dtype, g.n_edges.dtype) == (np.int8, np.int32)
    assert (g.edge_program.dtype, g.edge_target.dtype) == (np.int32, np.int32)
    assert g.kind.shape == g.n_edges.shape == (5,)
    assert g.edge_program.shape == g.edge_target.shape == (5, MAX_EDGES)
    assert g.n_vertices == 0


def test_a_graph_grown_past_its_capacity_keeps_every_vertex_and_its_dtypes():
    rng = np.random.default_rng(0)
    g = Graph(capacity=2)
    added = []
    for v in range(9):
        k = int(rng.integers(1, 5))
        programs, targets = rng.integers(0, 99, size=k), rng.integers(0, max(v, 1), size=k)
        assert g.add_vertex(TEAM, programs, targets) == v  # ids are row indices, in order
        added.append((programs.tolist(), targets.tolist()))
    assert g.n_vertices == 9 and len(g.kind) >= 9
    assert (g.kind.dtype, g.n_edges.dtype) == (np.int8, np.int32)
    assert (g.edge_program.dtype, g.edge_target.dtype) == (np.int32, np.int32)
    assert g.edge_program.shape[1] == g.edge_target.shape[1] == MAX_EDGES
    for v, (programs, targets) in enumerate(added):
        got = g.edges(v)
        assert (got[0].tolist(), got[1].tolist()) == (programs, targets)


def test_action_edges_are_stored_sorted_by_class_each_with_its_own_program():
    g = Graph()
    v = g.add_vertex(ACTION, [40, 10, 30, 20], [5, 0, 3, 1])
    programs, classes = g.edges(v)
    assert classes.tolist() == [0, 1, 3, 5]
    assert programs.tolist() == [10, 20, 30, 40]
    assert programs.dtype == classes.dtype == np.int32
    g.set_edges(v, [7, 8, 9], [4, 2, 3])
    programs, classes = g.edges(v)
    assert (classes.tolist(), programs.tolist()) == ([2, 3, 4], [8, 9, 7])


def test_team_edges_keep_the_order_they_are_given():
    g = Graph()
    for _ in range(6):
        g.add_vertex(ACTION, [0], [0])
    t = g.add_vertex(TEAM, [40, 10, 30], [5, 0, 3])
    assert [x.tolist() for x in g.edges(t)] == [[40, 10, 30], [5, 0, 3]]
    g.set_edges(t, [3, 1, 2, 9], [4, 4, 1, 0])
    assert [x.tolist() for x in g.edges(t)] == [[3, 1, 2, 9], [4, 4, 1, 0]]


def test_edges_returns_copies():
    g = Graph()
    v = g.add_vertex(ACTION, [4, 5], [1, 2])
    programs, classes = g.edges(v)
    programs[:] = 99
    classes[:] = 0
    assert [x.tolist() for x in g.edges(v)] == [[4, 5], [1, 2]]


def test_set_edges_zeroes_the_slots_beyond_the_new_edge_count():
    g = Graph()
    for _ in range(4):
        g.add_vertex(ACTION, [1], [0])
    t = g.add_vertex(TEAM, [5, 6, 7, 8], [0, 1, 2, 3])
    g.set_edges(t, [9, 11], [3, 2])
    assert g.n_edges[t] == 2
    assert g.edge_program[t].tolist() == [9, 11] + [0] * (MAX_EDGES - 2)
    assert g.edge_target[t].tolist() == [3, 2] + [0] * (MAX_EDGES - 2)


@pytest.mark.parametrize("seed", range(4))
def test_incoming_and_roots_count_team_edges_only(seed):
    """Incoming counts every team edge (repeats included) and no action edge (its target
    is a class); roots are the vertices no team edge points at."""
    g = _random_graph(np.random.default_rng(seed))
    tab = oracle.table(g)
    inc = g.incoming()
    assert inc.dtype == np.int32 and inc.shape == (g.n_vertices,)
    want = oracle.incoming(tab)
    assert inc.tolist() == [want[v] for v in range(g.n_vertices)]
    roots = g.roots()
    assert roots.dtype == np.int64
    assert roots.tolist() == oracle.roots(tab)


def test_count_targets_counts_repeats_and_only_the_vertices_edges():
    g = Graph()
    for _ in range(5):
        g.add_vertex(ACTION, [1], [0])
    a = g.add_vertex(TEAM, [1, 2, 3], [4, 4, 1])
    b = g.add_vertex(TEAM, [1, 2], [1, 3])
    g.edge_target[b, 2:] = 2  # stale slots beyond n_edges are never counted
    g.edge_program[b, 2:] = 2
    counts = g.count_targets(np.array([a, b]), g.n_vertices)
    assert counts.dtype == np.int32 and counts.shape == (g.n_vertices,)
    assert counts.tolist() == [0, 2, 0, 1, 2, 0, 0]
    assert g.count_targets(np.array([a]), 5).tolist() == [0, 1, 0, 0, 2]
    assert g.count_targets(np.zeros(0, np.int64), 3).tolist() == [0, 0, 0]
    with pytest.raises(IndexError):
        g.count_targets(np.array([a]), 4)  # an edge points at vertex 4


def test_live_programs_are_the_sorted_unique_programs_of_actual_edges():
    g = Graph()
    g.add_vertex(ACTION, [7, 3], [0, 1])
    g.add_vertex(ACTION, [3], [2])
    t = g.add_vertex(TEAM, [12, 7, 12], [0, 1, 0])
    g.edge_program[t, 3:] = 99  # stale slots are no edges
    live = g.live_programs()
    assert live.dtype == np.int64
    assert live.tolist() == [3, 7, 12]  # program 0 of the zero padding is not live either


@pytest.mark.parametrize("seed", range(5))
def test_compact_renumbers_keeps_edge_order_and_drops_edges_to_removed_vertices(seed):
    rng = np.random.default_rng(seed)
    g = _random_graph(rng)
    tab = oracle.table(g)
    n = g.n_vertices
    keep = np.sort(rng.choice(n, size=int(rng.integers(1, n)), replace=False))
    remap = g.compact(keep)
    assert remap.dtype == np.int32 and remap.shape == (n,)
    new_id = {int(old): i for i, old in enumerate(keep)}
    assert remap.tolist() == [new_id.get(v, -1) for v in range(n)]
    assert g.n_vertices == len(keep)
    got = oracle.table(g)
    for old, new in new_id.items():
        kind, edges = tab[old]
        if kind == TEAM:  # targets follow the renumbering, edges to removed ones go
            edges = [(p, new_id[t]) for p, t in edges if t in new_id]
        # action edges are classes: never renumbered
        assert got[new] == (kind, edges), old
        k = len(edges)
        assert not g.edge_program[new, k:].any() and not g.edge_target[new, k:].any()


def test_compact_on_a_hand_made_graph():
    g = Graph()
    g.add_vertex(ACTION, [1, 2], [0, 3])   # 0
    g.add_vertex(ACTION, [3], [1])         # 1 (removed)
    g.add_vertex(ACTION, [4], [2])         # 2
    g.add_vertex(TEAM, [5, 6, 7], [0, 1, 2])  # 3
    g.add_vertex(TEAM, [8, 9], [3, 1])     # 4
    remap = g.compact(np.array([0, 2, 3, 4]))
    assert remap.tolist() == [0, -1, 1, 2, 3]
    assert oracle.table(g) == {0: (ACTION, [(1, 0), (2, 3)]), 1: (ACTION, [(4, 2)]),
                               2: (TEAM, [(5, 0), (7, 1)]), 3: (TEAM, [(8, 2)])}


def test_remap_programs_renames_every_edge_and_leaves_the_padding_alone():
    g = Graph()
    g.add_vertex(ACTION, [2, 5], [0, 1])
    g.add_vertex(TEAM, [5, 2], [0, 0])
    remap = np.array([-1, -1, 0, -1, -1, 1], dtype=np.int32)
    g.remap_programs(remap)
    assert g.edges(0)[0].tolist() == [0, 1] and g.edges(1)[0].tolist() == [1, 0]
    assert not g.edge_program[:2, 2:].any()


def test_reaches_action_and_acyclicity_on_hand_made_graphs():
    g = Graph()
    a = g.add_vertex(ACTION, [0], [0])
    t = g.add_vertex(TEAM, [0, 1], [a, a])
    u = g.add_vertex(TEAM, [0, 1], [t, a])
    assert g.reaches_action(u) and g.reaches_action(t) and g.reaches_action(a)
    assert g.topological_order_ok()
    empty = g.add_vertex(TEAM, [], [])
    above = g.add_vertex(TEAM, [0, 1], [u, empty])
    assert not g.reaches_action(empty) and not g.reaches_action(above)
    assert g.reaches_action(u) and g.topological_order_ok()
    g.set_edges(t, [0, 1], [a, u])  # t -> u -> t
    assert not g.topological_order_ok()
    assert not g.reaches_action(u)
    g.set_edges(t, [0, 1], [a, t])  # a self-loop
    assert not g.topological_order_ok()
    g.set_edges(t, [0, 1], [a, a])
    assert g.topological_order_ok()


@pytest.mark.parametrize("seed", range(3))
def test_random_dags_are_acyclic_and_reach_actions(seed):
    g = _random_graph(np.random.default_rng(seed))
    assert g.topological_order_ok()
    assert all(g.reaches_action(int(r)) for r in g.roots())
    # closing any chain into a loop is seen
    tab = oracle.table(g)
    teams = [v for v, (k, e) in tab.items() if k == TEAM and any(tab[t][0] == TEAM
                                                                  for _, t in e)]
    v = teams[-1]
    child = next(t for _, t in tab[v][1] if tab[t][0] == TEAM)
    programs, targets = g.edges(child)
    g.set_edges(child, list(programs) + [1], list(targets) + [v])
    assert not g.topological_order_ok()
