"""The thin wrapper between the population and the kernels: checks arrays, calls ``act``.

A :class:`Policy` is a frozen snapshot of every agent of a generation (compiled programs
and the graph), plain arrays only, so it pickles cheaply and is sent once per generation
to each worker.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matpg import kernels


@dataclass(frozen=True, eq=False)
class Policy:
    """Compiled programs and graph of a population.

    Attributes:
        code: ``(n_effective, 6)`` int32 effective lines, see ``kernels.compile_programs``.
        code_start: ``(n_programs,)`` int64.
        code_length: ``(n_programs,)`` int32.
        constants: ``(n_programs, max(n_constants, 1))`` float64.
        vertex_kind: ``(n_vertices,)`` int8, ``kernels.ACTION_VERTEX`` or ``TEAM_VERTEX``.
        vertex_n_edges: ``(n_vertices,)`` int32.
        edge_program: ``(n_vertices, max_edges)`` int32.
        edge_target: ``(n_vertices, max_edges)`` int32 action class or destination vertex.
        n_obs: observation size the programs were compiled for.
        n_actions: number of action classes.
    """

    code: np.ndarray
    code_start: np.ndarray
    code_length: np.ndarray
    constants: np.ndarray
    vertex_kind: np.ndarray
    vertex_n_edges: np.ndarray
    edge_program: np.ndarray
    edge_target: np.ndarray
    n_obs: int
    n_actions: int

    def act(self, roots: np.ndarray, observations: np.ndarray) -> np.ndarray:
        """Actions ``(n, n_actions)`` float64 of agent ``roots[i]`` on ``observations[i]``.

        Raises:
            ValueError: if shapes do not match.
        """
        observations = np.ascontiguousarray(observations, dtype=np.float64)
        roots = np.ascontiguousarray(roots, dtype=np.int32)
        if observations.ndim != 2 or observations.shape[1] != self.n_obs:
            raise ValueError(
                f"observations must be (n, {self.n_obs}), found {observations.shape}")
        if roots.shape != (observations.shape[0],):
            raise ValueError(f"roots must be ({observations.shape[0]},), found {roots.shape}")
        if len(roots) and (roots.min() < 0 or roots.max() >= len(self.vertex_kind)):
            raise ValueError("roots must be vertex ids of this policy")
        return kernels.act(roots, observations, self.code, self.code_start,
                           self.code_length, self.constants, self.vertex_kind,
                           self.vertex_n_edges, self.edge_program, self.edge_target,
                           self.n_actions)

    def reached(self, roots: np.ndarray, observations: np.ndarray) -> np.ndarray:
        """``(n,)`` int32 action vertex that agent ``roots[i]`` reaches on ``observations[i]``."""
        return kernels.reached_vertices(
            np.ascontiguousarray(roots, dtype=np.int32),
            np.ascontiguousarray(observations, dtype=np.float64), self.code, self.code_start,
            self.code_length, self.constants, self.vertex_kind, self.vertex_n_edges,
            self.edge_program, self.edge_target)

    def run_programs(self, programs: np.ndarray, observations: np.ndarray) -> np.ndarray:
        """Raw results ``(n_obs_rows, n_programs)`` of programs on observations."""
        return kernels.run_programs(np.ascontiguousarray(programs, dtype=np.int32),
                                    np.ascontiguousarray(observations, dtype=np.float64),
                                    self.code, self.code_start, self.code_length,
                                    self.constants)

    def path(self, root: int, observation: np.ndarray) -> list[int]:
        """Vertices from ``root`` to the action vertex that :meth:`act` reaches on one
        observation: each team follows its highest bid (nan bids are -inf), ties to the
        later edge, as ``kernels._follow``."""
        obs = np.ascontiguousarray(observation, dtype=np.float64)[None, :]
        out = [int(root)]
        while self.vertex_kind[out[-1]] == kernels.TEAM_VERTEX:
            v = out[-1]
            n = int(self.vertex_n_edges[v])
            bids = self.run_programs(self.edge_program[v, :n], obs)[0]
            bids = np.where(np.isnan(bids), -np.inf, bids)
            out.append(int(self.edge_target[v, n - 1 - int(np.argmax(bids[::-1]))]))
        return out

    def executed_programs(self, root: int, observation: np.ndarray) -> np.ndarray:
        """Programs that :meth:`act` executes for agent ``root`` on one observation, in
        execution order (int64): every edge of each team on the path (all bid), then
        every edge of the action vertex reached."""
        return np.concatenate([self.edge_program[v, :int(self.vertex_n_edges[v])]
                               for v in self.path(root, observation)]).astype(np.int64)

    def instructions_executed(self, roots: np.ndarray, observations: np.ndarray) -> int:
        """Effective instructions that :meth:`act` executes on these inputs."""
        return int(kernels.count_instructions(
            np.ascontiguousarray(roots, dtype=np.int32),
            np.ascontiguousarray(observations, dtype=np.float64), self.code_start,
            self.code_length, self.code, self.constants, self.vertex_kind,
            self.vertex_n_edges, self.edge_program, self.edge_target))


__all__ = [
    "Policy",
]
