"""Lockstep rollouts: every slot of a batched environment busy, one kernel call per
step; :func:`play` hands grouped jobs to prefix sharing.
"""

from __future__ import annotations

import numpy as np

from matpg.core.policy import Policy
from matpg.evaluate.jobs import NEVER, Jobs, Results, actor, physics_seconds
from matpg.evaluate.prefix import shared_rollout


def rollout(env, policy: Policy, jobs: Jobs, task_options: list | None = None) -> Results:
    """Play every job on the batched environment ``env`` (see ``matpg.envs.batch``).

    Every slot plays one episode at a time; a slot whose episode ends starts the next
    job. Every job is simulated on its own (``jobs.group`` is not looked at: :func:`play`
    hands grouped jobs to prefix sharing). While every slot is busy, a
    step is one ``act`` call and one ``env.step(actions, None)`` (the environment's
    full-batch path) plus a few in-place array operations; episode ends and observation
    captures are found by countdowns, not by scanning the slots at every step.

    Args:
        env: a batched environment with ``n_sims`` slots: ``reset(slot, seed, options)``,
            ``observations() -> (n_sims, n_obs)``, ``step(actions, active | None) ->
            (rewards, terminated)``, ``n_sims``, ``n_obs``, ``max_steps``; optionally
            ``episode_info(slot) -> int``.
        policy: the agents; ``jobs.roots`` index its vertices.
        jobs: the episodes.
        task_options: per task index, the ``options`` passed to ``env.reset``.

    Returns:
        The results, in job order.

    Raises:
        ValueError: if a root is not a vertex of ``policy``.
    """
    n_jobs = len(jobs)
    n_sims = env.n_sims
    max_steps = env.max_steps
    out = Results.empty(n_jobs, env.n_obs)
    if n_jobs == 0:
        return out
    physics_before = physics_seconds(env)
    act = actor(policy, jobs)
    has_info = hasattr(env, "episode_info")
    job_roots = np.ascontiguousarray(jobs.roots, dtype=np.int32)
    slot_job = np.full(n_sims, -1, dtype=np.int64)
    slot_t = np.zeros(n_sims, dtype=np.int64)
    slot_roots = np.zeros(n_sims, dtype=np.int32)
    slot_capture = np.full(n_sims, -1, dtype=np.int64)
    slot_return = np.zeros(n_sims)
    active = np.zeros(n_sims, dtype=bool)
    actions = np.zeros((n_sims, policy.n_actions))
    n_active = 0
    next_job = 0

    def start(slot: int) -> None:
        nonlocal next_job, n_active
        j = next_job
        next_job += 1
        slot_job[slot] = j
        slot_t[slot] = 0
        slot_roots[slot] = job_roots[j]
        slot_capture[slot] = jobs.capture[j]
        slot_return[slot] = 0.0
        active[slot] = True
        n_active += 1
        options = task_options[jobs.tasks[j]] if task_options else None
        env.reset(slot, int(jobs.seeds[j]), options)

    def countdowns() -> tuple[int, int]:
        """Steps until the next truncation and the next capture (``NEVER``: none)."""
        if n_active == 0:
            return NEVER, NEVER
        left = np.where(active, max_steps - slot_t, NEVER)
        ahead = slot_capture - slot_t
        ahead = np.where(active & (ahead >= 0), ahead, NEVER)
        return int(left.min()), int(ahead.min())

    for slot in range(min(n_sims, n_jobs)):
        start(slot)
    to_end, to_capture = countdowns()
    while n_active:
        obs = env.observations()
        if to_capture == 0:
            for s in np.flatnonzero(active & (slot_capture == slot_t)):
                out.captured[slot_job[s]] = obs[s]
        if n_active == n_sims:
            actions = act(slot_roots, obs)
            rewards, terminated = env.step(actions, None)
        else:
            ids = np.flatnonzero(active)
            actions[ids] = act(slot_roots[ids], obs[ids])
            rewards, terminated = env.step(actions, active)
        slot_return += rewards
        slot_t += 1
        to_end -= 1
        to_capture -= 1
        if to_end <= 0 or terminated.any():
            done = active & (terminated | (slot_t >= max_steps))
            for s in np.flatnonzero(done):
                j = slot_job[s]
                out.returns[j] = slot_return[s]
                out.lengths[j] = slot_t[s]
                if has_info:
                    out.info[j] = env.episode_info(s)
                slot_job[s] = -1
                slot_capture[s] = -1
                active[s] = False
                n_active -= 1
                if next_job < n_jobs:
                    start(s)
            to_end, to_capture = countdowns()
        elif to_capture < 0:
            to_capture = countdowns()[1]
    out.simulated[:] = out.lengths
    out.physics_seconds = physics_seconds(env) - physics_before
    return out


def play(env, policy: Policy, jobs: Jobs, task_options: list | None = None) -> Results:
    """Play ``jobs`` on ``env``: grouped jobs on an environment that can copy a simulation
    (``snapshot``/``restore``) by :func:`matpg.evaluate.prefix.shared_rollout`, each
    distinct behaviour simulated once; others by :func:`rollout`. The results are the same
    bits either way."""
    if jobs.group is not None and hasattr(env, "snapshot") and hasattr(env, "restore"):
        return shared_rollout(env, policy, jobs, task_options)
    return rollout(env, policy, jobs, task_options)


__all__ = [
    "play",
    "rollout",
]
