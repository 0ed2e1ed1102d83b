"""Behaviour sharing: under common random numbers, play each distinct behaviour once.

Every root of a generation plays the same episodes (same seeds per task). Two roots whose
effective graphs are identical (same reachable structure, same effective programs once
introns are removed, same constants where the programs read them) take the same action on
every observation, bit for bit, so they play identical episodes. :func:`behaviour_ids`
gives such roots one id; :func:`share` keeps one job per (id, seed, task) and
:func:`expand` copies its results to the others. Results with sharing equal results
without it, exactly.

The key of a program is its effective code plus the values of the constants that code
reads; the key of an action vertex its (class, program) edges; the key of a team its
(program, destination) edges in order (the order decides ties). This is sufficient, not
necessary, for equal behaviour: two roots with different keys may still behave alike.
"""

from __future__ import annotations

import numpy as np

from matpg.core.policy import Policy
from matpg.evaluate.jobs import Jobs, Results
from matpg.kernels.constants import OPERAND_TYPES, TEAM_VERTEX

# Constants read by each instruction: code columns 4 (c) and 5 (d).
_N_CONSTANTS_READ = (OPERAND_TYPES == 2).sum(axis=1)


def _program_key(policy: Policy, p: int) -> bytes:
    """Key of program ``p``: its effective code and the constants that code reads."""
    s, n = int(policy.code_start[p]), int(policy.code_length[p])
    block = policy.code[s:s + n].copy()
    n_read = _N_CONSTANTS_READ[block[:, 0]]
    used = np.zeros((n, 2))
    for col in range(2):
        rows = n_read > col
        used[rows, col] = policy.constants[p, block[rows, 4 + col]]
        block[~rows, 4 + col] = 0
    return block.tobytes() + used.tobytes()


def behaviour_ids(policy: Policy, roots: np.ndarray) -> np.ndarray:
    """``(n,)`` int64: equal ids for roots whose effective graphs are identical.

    Ids are dense in order of first appearance, so they depend only on ``roots`` and the
    policy, never on a worker count.
    """
    program_ids: dict[bytes, int] = {}
    prog_memo: dict[int, int] = {}

    def prog(p) -> int:
        p = int(p)
        if p not in prog_memo:
            prog_memo[p] = program_ids.setdefault(_program_key(policy, p), len(program_ids))
        return prog_memo[p]
    vertex_ids: dict[tuple, int] = {}
    memo: dict[int, int] = {}

    def key(v: int) -> int:
        # Iterative post-order: graphs are acyclic but may be deep.
        stack = [v]
        while stack:
            u = stack[-1]
            if u in memo:
                stack.pop()
                continue
            n = int(policy.vertex_n_edges[u])
            programs = policy.edge_program[u, :n]
            targets = policy.edge_target[u, :n]
            if policy.vertex_kind[u] == TEAM_VERTEX:
                missing = [int(t) for t in targets if int(t) not in memo]
                if missing:
                    stack.extend(missing)
                    continue
                k = (1, tuple((prog(p), memo[int(t)]) for p, t in zip(programs, targets,
                                                                    strict=True)))
            else:
                k = (0, tuple((int(t), prog(p)) for p, t in zip(programs, targets,
                                                               strict=True)))
            memo[u] = vertex_ids.setdefault(k, len(vertex_ids))
            stack.pop()
        return memo[v]

    root_ids = np.array([key(int(r)) for r in roots], dtype=np.int64)
    _, first, inverse = np.unique(root_ids, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first, kind="stable"), kind="stable")
    return order[inverse].astype(np.int64)


def share(jobs: Jobs, ids: np.ndarray) -> tuple[Jobs, np.ndarray]:
    """Jobs to play and, for each job, the index of the played job that gives its result.

    Args:
        jobs: every job.
        ids: ``(n_jobs,)`` int64 behaviour id of each job's root.

    Jobs of one behaviour on one (seed, task) are played once. A job that captures an
    observation for the archive is played itself unless another with the same capture step
    is (one job captures one step); the jobs without capture copy any played job of their
    group.

    Returns:
        ``(played, source)``: the jobs to play, in order of first appearance, and
        ``(n_jobs,)`` int64 indices into them.
    """
    n = len(jobs)
    source = np.empty(n, dtype=np.int64)
    played: list[int] = []
    group_of: dict[tuple, int] = {}   # (id, seed, task) -> any played index
    capture_of: dict[tuple, int] = {}  # (id, seed, task, capture) -> played index
    # Capturing jobs first, so that the others can copy them instead of playing again.
    order = np.concatenate([np.flatnonzero(jobs.capture >= 0), np.flatnonzero(jobs.capture < 0)])
    for j in order:
        g = (int(ids[j]), int(jobs.seeds[j]), int(jobs.tasks[j]))
        c = int(jobs.capture[j])
        if c >= 0:
            k = capture_of.get(g + (c,))
            if k is None:
                k = capture_of[g + (c,)] = len(played)
                played.append(int(j))
                group_of.setdefault(g, k)
        else:
            k = group_of.get(g)
            if k is None:
                k = group_of[g] = len(played)
                played.append(int(j))
        source[j] = k
    # Play in job order (deterministic, and close to the unshared order).
    index = np.array(played, dtype=np.int64)
    rank = np.empty(len(index), dtype=np.int64)
    rank[np.argsort(index, kind="stable")] = np.arange(len(index))
    return jobs.take(np.sort(index)), rank[source]


def expand(played: Results, source: np.ndarray, jobs: Jobs) -> Results:
    """Results of every job from the played jobs' results (see :func:`share`)."""
    out = Results(played.returns[source], played.lengths[source],
                  played.captured[source], played.info[source])
    out.captured[jobs.capture < 0] = np.nan
    return out


__all__ = [
    "behaviour_ids",
    "share",
    "expand",
]
