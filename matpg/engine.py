"""Lockstep rollouts: a batch of episodes advances together, one kernel call per step.

A *job* is one episode: (root, seed, task, capture step). The engine keeps every slot of a
batched environment busy: a finished episode's slot is refilled by the next waiting job.
Each episode's result depends only on its own job, never on which slot, worker or batch
played it, so results are identical for any number of workers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .policy import Policy


@dataclass(frozen=True)
class Jobs:
    """Episodes to play, all arrays ``(n_jobs,)``.

    Attributes:
        roots: int32 vertex id of the agent.
        seeds: int64 episode seed (``env.reset(seed=...)``).
        tasks: int32 index into the task options list (e.g. obstacle lists).
        capture: int32 step at which to capture the observation for the behavioural
            archive, -1 for none.
    """

    roots: np.ndarray
    seeds: np.ndarray
    tasks: np.ndarray
    capture: np.ndarray

    def __len__(self) -> int:
        return len(self.roots)

    def take(self, index) -> Jobs:
        """The jobs at ``index``."""
        return Jobs(self.roots[index], self.seeds[index], self.tasks[index],
                    self.capture[index])


@dataclass
class Results:
    """Outcome of each job, arrays ``(n_jobs, ...)``.

    Attributes:
        returns: float64 episode return.
        lengths: int32 steps played.
        captured: ``(n_jobs, n_obs)`` float64 observation at the capture step (nan if none).
        info: ``(n_jobs,)`` int32 task-specific count (sections passed for obstacles).
    """

    returns: np.ndarray
    lengths: np.ndarray
    captured: np.ndarray
    info: np.ndarray

    @classmethod
    def empty(cls, n: int, n_obs: int) -> Results:
        """Results for n jobs, to be filled."""
        return cls(np.zeros(n), np.zeros(n, np.int32), np.full((n, n_obs), np.nan),
                   np.zeros(n, np.int32))

    def put(self, index, other: Results) -> None:
        """Write ``other`` (results of jobs ``index``) into self."""
        self.returns[index] = other.returns
        self.lengths[index] = other.lengths
        self.captured[index] = other.captured
        self.info[index] = other.info


def rollout(env, policy: Policy, jobs: Jobs, task_options: list | None = None) -> Results:
    """Play every job on the batched environment ``env`` (see ``matpg.tasks``).

    Args:
        env: a batched environment with ``n_sims`` slots.
        policy: the agents; ``jobs.roots`` index its vertices.
        jobs: the episodes.
        task_options: per task index, the ``options`` passed to ``env.reset``.

    Returns:
        The results, in job order.
    """
    n_jobs = len(jobs)
    out = Results.empty(n_jobs, env.n_obs)
    slot_job = np.full(env.n_sims, -1, dtype=np.int64)
    slot_t = np.zeros(env.n_sims, dtype=np.int64)
    slot_roots = np.zeros(env.n_sims, dtype=np.int32)
    next_job = 0

    def start(slot: int) -> None:
        nonlocal next_job
        j = next_job
        next_job += 1
        slot_job[slot] = j
        slot_t[slot] = 0
        slot_roots[slot] = jobs.roots[j]
        options = task_options[jobs.tasks[j]] if task_options else None
        env.reset(slot, int(jobs.seeds[j]), options)

    for slot in range(min(env.n_sims, n_jobs)):
        start(slot)
    while True:
        active = slot_job >= 0
        if not active.any():
            break
        obs = env.observations()
        capture = active & (jobs.capture[np.maximum(slot_job, 0)] == slot_t)
        for s in np.flatnonzero(capture):
            out.captured[slot_job[s]] = obs[s]
        actions = policy.act(slot_roots, obs)
        rewards, terminated = env.step(actions, active)
        idx = slot_job[active]
        out.returns[idx] += rewards[active]
        slot_t[active] += 1
        done = active & (terminated | (slot_t >= env.max_steps))
        for s in np.flatnonzero(done):
            j = slot_job[s]
            out.lengths[j] = slot_t[s]
            if hasattr(env, "episode_info"):
                out.info[j] = env.episode_info(s)
            slot_job[s] = -1
            if next_job < n_jobs:
                start(s)
    return out
