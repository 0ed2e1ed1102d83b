"""Slow pure-Python oracles of the graph rules, written from the docstrings alone."""

import numpy as np

from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams, random_program
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX

ACTION, TEAM = int(ACTION_VERTEX), int(TEAM_VERTEX)


def table(graph) -> dict:
    """``{vertex: (kind, [(program, target), ...])}`` read edge by edge from ``graph``."""
    out = {}
    for v in range(graph.n_vertices):
        edges = [(int(graph.edge_program[v, e]), int(graph.edge_target[v, e]))
                 for e in range(int(graph.n_edges[v]))]
        out[v] = (int(graph.kind[v]), edges)
    return out


def incoming(tab: dict) -> dict:
    """Team edges pointing at each vertex (repeats counted); action edges point at none."""
    count = dict.fromkeys(tab, 0)
    for kind, edges in tab.values():
        if kind == TEAM:
            for _, t in edges:
                count[t] += 1
    return count


def roots(tab: dict) -> list:
    """Vertices no team edge points at, ascending."""
    return sorted(v for v, n in incoming(tab).items() if n == 0)


def reachable(tab: dict, root: int) -> list:
    """Vertices reachable from ``root`` through team edges (root included), ascending."""
    seen, stack = {root}, [root]
    while stack:
        kind, edges = tab[stack.pop()]
        if kind == TEAM:
            for _, t in edges:
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
    return sorted(seen)


def removal(tab: dict, removed) -> dict:
    """What deleting the roots ``removed`` leaves (old ids): the orphans (action vertices
    whose every incoming edge came from a removed team), the kept vertices, their edges
    (team edges to deleted vertices dropped, order kept) and the roots among them."""
    removed = {int(r) for r in removed}
    before = incoming(tab)
    after = incoming({v: kv for v, kv in tab.items() if v not in removed})
    orphans = sorted(v for v in tab if tab[v][0] == ACTION and before[v] > 0
                     and after.get(v, 0) == 0 and v not in removed)
    gone = removed | set(orphans)
    kept = sorted(v for v in tab if v not in gone)
    edges = {}
    for v in kept:
        kind, e = tab[v]
        edges[v] = (kind, e if kind == ACTION else [(p, t) for p, t in e if t not in gone])
    return {"orphans": orphans, "kept": kept, "table": edges, "roots": roots(edges)}


def genomes(pop) -> list:
    """``[(lines, constants), ...]`` copies of every program of ``pop``, by id."""
    out = []
    for p in range(pop.programs.n_programs):
        lines, constants = pop.programs.genome(p)
        out.append((lines.copy(), constants.copy()))
    return out


def random_dag(rng, n_vertices=40, n_actions=6, n_tasks=1, p_team=0.6, n_obs=4,
               share=0.2) -> Population:
    """A population whose graph is a random DAG built vertex by vertex: the first eight
    are action vertices (so that class ids are also ids of action vertices), then each is
    a team (2..5 edges to earlier vertices, repeats allowed) with probability ``p_team``,
    else an action vertex (1..4 distinct classes). Edges get fresh programs, or with
    probability ``share`` the program of an earlier edge. Scores are random."""
    pp = ProgramParams(n_obs=n_obs, init_max_lines=4, instructions=(0, 1, 2, 4))
    gp = GraphParams(n_actions=n_actions, n_roots=10, team_ratio=0.3)
    pop = Population(pp, gp, n_tasks=n_tasks)
    used = []

    def program():
        if used and rng.random() < share:
            return used[int(rng.integers(len(used)))]
        pid = pop.programs.add(*random_program(pp, rng))
        used.append(pid)
        return pid

    for v in range(n_vertices):
        if v >= 8 and rng.random() < p_team:
            k = int(rng.integers(2, 6))
            # mostly recent vertices, so that chains of teams form
            low = max(0, v - 12) if rng.random() < 0.7 else 0
            targets = rng.integers(low, v, size=k)
            pop._new_vertex(TEAM, [program() for _ in range(k)], targets)
        else:
            classes = rng.choice(n_actions, size=int(rng.integers(1, 5)), replace=False)
            pop._new_vertex(ACTION, [program() for _ in classes], classes)
    n = pop.graph.n_vertices
    pop.score_sum[:n] = rng.normal(size=(n, n_tasks))
    pop.score_count[:n] = rng.integers(0, 9, size=n)
    return pop


def random_removal(rng, pop, p=0.5) -> np.ndarray:
    """A random subset of ``pop``'s roots, both kinds, ascending int64."""
    r = pop.roots()
    return np.sort(r[rng.random(len(r)) < p]).astype(np.int64)
