"""Program graphs: action vertices (MAPLE agents) and team vertices, as a struct of arrays.

- ``kind``: ``(capacity,)`` int8, ``ACTION_VERTEX`` or ``TEAM_VERTEX``;
- ``n_edges``: ``(capacity,)`` int32;
- ``edge_program``: ``(capacity, MAX_EDGES)`` int32, the program of each edge;
- ``edge_target``: ``(capacity, MAX_EDGES)`` int32, the action class of an action edge
  (kept sorted, each class at most once) or the destination vertex of a team edge.

Vertex ids are row indices; :meth:`Graph.compact` renumbers them once per generation.
Roots are vertices without incoming edges. The graph is acyclic by construction: a team's
edges only point at vertices that existed before the current population step.
"""

from __future__ import annotations

import numpy as np

from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX

MAX_EDGES = 30


class Graph:
    """Vertices and their outgoing edges (see module docstring)."""

    def __init__(self, capacity: int = 1024):
        self.kind = np.zeros(capacity, dtype=np.int8)
        self.n_edges = np.zeros(capacity, dtype=np.int32)
        self.edge_program = np.zeros((capacity, MAX_EDGES), dtype=np.int32)
        self.edge_target = np.zeros((capacity, MAX_EDGES), dtype=np.int32)
        self.n_vertices = 0

    def _grow(self) -> None:
        cap = len(self.kind)
        self.kind = np.concatenate([self.kind, np.zeros(cap, np.int8)])
        self.n_edges = np.concatenate([self.n_edges, np.zeros(cap, np.int32)])
        self.edge_program = np.concatenate([self.edge_program, np.zeros_like(self.edge_program)])
        self.edge_target = np.concatenate([self.edge_target, np.zeros_like(self.edge_target)])

    def add_vertex(self, kind: int, programs, targets) -> int:
        """Append a vertex with edges ``(programs[i], targets[i])``; return its id.

        Action edges are stored sorted by class.
        """
        if self.n_vertices == len(self.kind):
            self._grow()
        programs = np.asarray(programs, dtype=np.int32)
        targets = np.asarray(targets, dtype=np.int32)
        if kind == ACTION_VERTEX:
            order = np.argsort(targets, kind="stable")
            programs, targets = programs[order], targets[order]
        v = self.n_vertices
        n = len(programs)
        self.kind[v] = kind
        self.n_edges[v] = n
        self.edge_program[v, :n] = programs
        self.edge_target[v, :n] = targets
        self.n_vertices += 1
        return v

    def edges(self, v: int):
        """``(programs (n,), targets (n,))`` int32 copies of vertex v's edges."""
        n = self.n_edges[v]
        return self.edge_program[v, :n].copy(), self.edge_target[v, :n].copy()

    def set_edges(self, v: int, programs, targets) -> None:
        """Replace vertex v's edges (action edges are re-sorted by class)."""
        programs = np.asarray(programs, dtype=np.int32)
        targets = np.asarray(targets, dtype=np.int32)
        if self.kind[v] == ACTION_VERTEX:
            order = np.argsort(targets, kind="stable")
            programs, targets = programs[order], targets[order]
        n = len(programs)
        self.n_edges[v] = n
        self.edge_program[v, :n] = programs
        self.edge_target[v, :n] = targets
        self.edge_program[v, n:] = 0
        self.edge_target[v, n:] = 0

    def count_targets(self, vertices: np.ndarray, n: int) -> np.ndarray:
        """``(n,)`` int32: how many edges of ``vertices`` (teams, repeats counted) point
        at each vertex id below ``n``.

        Raises:
            IndexError: an edge points at an id ``>= n``.
        """
        vertices = np.asarray(vertices, dtype=np.int64)
        mask = np.arange(MAX_EDGES)[None, :] < self.n_edges[vertices][:, None]
        counts = np.bincount(self.edge_target[vertices][mask], minlength=n)
        if len(counts) > n:
            raise IndexError(f"an edge points at vertex {len(counts) - 1}, of {n}")
        return counts.astype(np.int32)

    def incoming(self) -> np.ndarray:
        """``(n_vertices,)`` int32 number of team edges pointing at each vertex."""
        n = self.n_vertices
        return self.count_targets(np.flatnonzero(self.kind[:n] == TEAM_VERTEX), n)

    def roots(self) -> np.ndarray:
        """Ids of vertices without incoming edges, ascending (int64)."""
        return np.flatnonzero(self.incoming() == 0)

    def live_programs(self) -> np.ndarray:
        """Sorted unique program ids referenced by any edge (int64)."""
        n = self.n_vertices
        mask = np.arange(MAX_EDGES)[None, :] < self.n_edges[:n, None]
        return np.unique(self.edge_program[:n][mask]).astype(np.int64)

    def compact(self, keep: np.ndarray) -> np.ndarray:
        """Keep vertices ``keep`` (ascending ids); renumber; drop edges to removed vertices.

        Returns:
            ``(old_n_vertices,)`` int32 map old id -> new id (-1 for removed).
        """
        keep = np.asarray(keep, dtype=np.int64)
        remap = np.full(self.n_vertices, -1, dtype=np.int32)
        remap[keep] = np.arange(len(keep), dtype=np.int32)
        self.kind[:len(keep)] = self.kind[keep]
        self.n_edges[:len(keep)] = self.n_edges[keep]
        self.edge_program[:len(keep)] = self.edge_program[keep]
        self.edge_target[:len(keep)] = self.edge_target[keep]
        self.n_vertices = len(keep)
        # Team edges follow the renumbering; those to removed vertices go, the others
        # keep their order (left-aligned, zero padding as set_edges).
        teams = np.flatnonzero(self.kind[:self.n_vertices] == TEAM_VERTEX)
        if len(teams):
            valid = np.arange(MAX_EDGES)[None, :] < self.n_edges[teams][:, None]
            new = np.where(valid, remap[np.where(valid, self.edge_target[teams], 0)], -1)
            ok = new >= 0
            order = np.argsort(~ok, axis=1, kind="stable")
            n = ok.sum(axis=1)
            kept = np.arange(MAX_EDGES)[None, :] < n[:, None]
            programs = np.take_along_axis(self.edge_program[teams], order, axis=1)
            targets = np.take_along_axis(new, order, axis=1)
            self.edge_program[teams] = np.where(kept, programs, 0)
            self.edge_target[teams] = np.where(kept, targets, 0)
            self.n_edges[teams] = n
        return remap

    def remap_programs(self, remap: np.ndarray) -> None:
        """Apply a program id map (from ``ProgramPool.compact``) to every edge."""
        n = self.n_vertices
        mask = np.arange(MAX_EDGES)[None, :] < self.n_edges[:n, None]
        self.edge_program[:n][mask] = remap[self.edge_program[:n][mask]]

    def reaches_action(self, v: int) -> bool:
        """Whether every path from v ends at an action vertex (no cycle, no empty team)."""
        seen: set[int] = set()
        stack = [(v, frozenset())]
        while stack:
            u, path = stack.pop()
            if u in path:
                return False
            if self.kind[u] == ACTION_VERTEX:
                continue
            if self.n_edges[u] == 0:
                return False
            if u in seen:
                continue
            seen.add(u)
            for t in self.edge_target[u, :self.n_edges[u]]:
                stack.append((int(t), path | {u}))
        return True

    def topological_order_ok(self) -> bool:
        """Acyclicity check: a DFS finds no back edge."""
        n = self.n_vertices
        state = np.zeros(n, dtype=np.int8)  # 0 new, 1 on stack, 2 done
        for s in range(n):
            if state[s]:
                continue
            stack = [(s, 0)]
            state[s] = 1
            while stack:
                u, i = stack.pop()
                if self.kind[u] == TEAM_VERTEX and i < self.n_edges[u]:
                    stack.append((u, i + 1))
                    w = int(self.edge_target[u, i])
                    if state[w] == 1:
                        return False
                    if state[w] == 0:
                        state[w] = 1
                        stack.append((w, 0))
                else:
                    state[u] = 2
        return True


__all__ = [
    "MAX_EDGES",
    "Graph",
]
