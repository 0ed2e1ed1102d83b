"""Lockstep rollouts: every slot of a batched environment busy, one kernel call per
step; :func:`play` hands grouped jobs to prefix sharing.
"""

from __future__ import annotations

import numpy as np

from matpg import interrupt
from matpg.core.policy import Policy
from matpg.evaluate.jobs import NEVER, Jobs, Lockstep, Results, actor, lockstep
from matpg.evaluate.prefix import shared_rollout


class _Slots:
    """The slots of :func:`rollout`: the job each plays (``job``, -1: none), its step
    ``t``, agent ``roots``, capture step ``capture`` and return ``ret`` so far; ``active``
    and ``n_active`` the slots playing. Jobs start in job order, as slots free."""

    def __init__(self, env, jobs: Jobs, run: Lockstep, task_options: list | None):
        n_sims = env.n_sims
        self.env, self.jobs, self.run, self.task_options = env, jobs, run, task_options
        self.max_steps = env.max_steps
        self.job = np.full(n_sims, -1, dtype=np.int64)
        self.t = np.zeros(n_sims, dtype=np.int64)
        self.roots = np.zeros(n_sims, dtype=np.int32)
        self.capture = np.full(n_sims, -1, dtype=np.int64)
        self.ret = np.zeros(n_sims)
        self.active = np.zeros(n_sims, dtype=bool)
        self.n_active = 0
        self.next_job = 0

    def start(self, slot: int) -> None:
        """The next job starts in ``slot``."""
        j = self.next_job
        self.next_job += 1
        self.job[slot] = j
        self.t[slot] = 0
        self.roots[slot] = self.run.job_roots[j]
        self.capture[slot] = self.jobs.capture[j]
        self.ret[slot] = 0.0
        self.active[slot] = True
        self.n_active += 1
        options = self.task_options[self.jobs.tasks[j]] if self.task_options else None
        self.env.reset(slot, int(self.jobs.seeds[j]), options)

    def countdowns(self) -> tuple[int, int]:
        """Steps until the next truncation and the next capture (``NEVER``: none)."""
        if self.n_active == 0:
            return NEVER, NEVER
        left = np.where(self.active, self.max_steps - self.t, NEVER)
        ahead = self.capture - self.t
        ahead = np.where(self.active & (ahead >= 0), ahead, NEVER)
        return int(left.min()), int(ahead.min())

    def take_captures(self, obs: np.ndarray) -> None:
        """The observations ``obs`` of the slots whose jobs capture at this step."""
        for s in np.flatnonzero(self.active & (self.capture == self.t)):
            self.run.out.captured[self.job[s]] = obs[s]

    def end_episodes(self, terminated: np.ndarray) -> None:
        """Record the episodes that ended at this step (``terminated``, or truncated), and
        start the next jobs in their slots."""
        out = self.run.out
        done = self.active & (terminated | (self.t >= self.max_steps))
        for s in np.flatnonzero(done):
            j = self.job[s]
            out.returns[j] = self.ret[s]
            out.lengths[j] = self.t[s]
            if self.run.has_info:
                out.info[j] = self.env.episode_info(s)
            self.job[s] = -1
            self.capture[s] = -1
            self.active[s] = False
            self.n_active -= 1
            if self.next_job < len(self.jobs):
                self.start(s)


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
    run = lockstep(env, policy, jobs, actor)
    if run.act is None:
        return run.out
    act, n_sims = run.act, env.n_sims
    slots = _Slots(env, jobs, run, task_options)
    active, slot_t, slot_roots, slot_return = slots.active, slots.t, slots.roots, slots.ret
    actions = np.zeros((n_sims, policy.n_actions))
    for slot in range(min(n_sims, len(jobs))):
        slots.start(slot)
    to_end, to_capture = slots.countdowns()
    while slots.n_active:
        interrupt.check()  # a Ctrl-C is taken here, between steps
        obs = env.observations()
        if to_capture == 0:
            slots.take_captures(obs)
        if slots.n_active == n_sims:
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
            slots.end_episodes(terminated)
            to_end, to_capture = slots.countdowns()
        elif to_capture < 0:
            to_capture = slots.countdowns()[1]
    run.out.simulated[:] = run.out.lengths
    return run.finish(env)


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
