"""Prefix sharing: episodes that start alike and act alike are one simulation until they differ.

Agents are memoryless (an action depends on the observation only) and the physics is
deterministic, so two episodes from the same start state (same seed and task) whose agents
chose the same actions so far are in the same state, bit for bit. Late in a run most roots
are mutated copies of a few survivors and act like their parent for a while, or a whole
episode (a team whose changed edge never wins a bid): such episodes are simulated once. A
group of jobs starts as one simulation; at every step each job's agent acts on the shared
observation, and where their actions differ (in their bits) the simulation forks: its state
is copied (``env.snapshot``/``env.restore``) to a free slot, or kept aside until one frees.
Every job gets exactly the results it gets alone (returns, lengths, captured observations,
sections), so sharing is an evaluation detail, like the number of workers.

Groups are decided before the jobs are dealt to workers (:func:`arrange`), from each job's
first action on its start observation (jobs that act differently at once share nothing):
each group goes whole to one worker, so what is simulated does not depend on how many
workers there are.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from matpg import interrupt, kernels
from matpg.evaluate.jobs import NEVER, Jobs, Lockstep, Results, actor, lockstep, row_actor


def group_ends(jobs: Jobs) -> np.ndarray | None:
    """``(n_groups,)`` int64 exclusive end index of each run of equal ``jobs.group`` (the
    places where the jobs may be cut into chunks), or None without groups."""
    if jobs.group is None:
        return None
    g = jobs.group
    return np.append(np.flatnonzero(g[1:] != g[:-1]) + 1, len(g)).astype(np.int64)


def start_observations(env, jobs: Jobs, task_options: list | None) -> np.ndarray:
    """``(n_jobs, n_obs)`` float64: each job's observation after ``env.reset`` (slot 0)."""
    out = np.empty((len(jobs), env.n_obs))
    keys = np.stack([jobs.seeds.astype(np.int64), jobs.tasks.astype(np.int64)], axis=1)
    pairs, inverse = np.unique(keys, axis=0, return_inverse=True)
    for k, (seed, t) in enumerate(pairs):
        env.reset(0, int(seed), task_options[t] if task_options else None)
        out[inverse.ravel() == k] = env.observations()[0]
    return out


def arrange(env, policy, jobs: Jobs, task_options: list | None) -> tuple[Jobs, np.ndarray]:
    """The jobs in prefix-sharing groups: same seed, task and first action.

    Args:
        env: a batched environment of the jobs' kind (only slot 0 is used, for starts).
        policy: the agents.
        jobs: the jobs (``jobs.group`` ignored).
        task_options: per task index, the ``options`` of ``env.reset``.

    Returns:
        ``(arranged, order)``: ``jobs.take(order)`` with ``group`` set, groups contiguous
        (in order of their first job), and the permutation ``order``.
    """
    n = len(jobs)
    if n == 0:
        return replace(jobs, group=np.zeros(0, dtype=np.int64)), np.zeros(0, dtype=np.int64)
    obs = start_observations(env, jobs, task_options)
    first = np.ascontiguousarray(actor(policy, jobs)(
        np.ascontiguousarray(jobs.roots, dtype=np.int32), obs))
    keys = np.concatenate([jobs.seeds.astype(np.int64)[:, None],
                           jobs.tasks.astype(np.int64)[:, None],
                           first.view(np.int64)], axis=1)
    _, first_of, group = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    group = group.ravel()
    # Groups numbered by their first job, members in job order.
    rank = np.empty(len(first_of), dtype=np.int64)
    rank[np.argsort(first_of, kind="stable")] = np.arange(len(first_of))
    group = rank[group]
    order = np.argsort(group, kind="stable")
    return replace(jobs.take(order), group=group[order].astype(np.int64)), order


class _Sharing:
    """The slots of :func:`shared_rollout` and the jobs they play.

    Per slot: ``members`` (the jobs that share it, in job order), ``slot_t``,
    ``slot_return``, ``slot_since`` (the step of the slot's last count) and ``active``;
    ``actions`` the step's actions (``action_bits``: their bits); ``free`` the inactive
    slots (popped from the end: lowest slot first); ``pending`` work kept aside,
    ``(state, members, t, return)``. The playing jobs, slot by slot, and what the step
    loop reads of them (:meth:`rebuild`): ``live``, ``live_slot``, ``live_roots``,
    ``live_capture`` and ``rep`` (``kernels.fork_classes``'s output); ``step`` the steps of
    the batch so far; ``to_capture``, ``to_end`` the steps until the next capture, the
    next truncation.
    """

    def __init__(self, env, policy, jobs: Jobs, run: Lockstep, task_options: list | None):
        n_sims = env.n_sims
        self.env, self.jobs, self.run, self.task_options = env, jobs, run, task_options
        self.max_steps = env.max_steps
        self.capture = np.asarray(jobs.capture, dtype=np.int64)
        # The groups as runs of equal (group, seed, task).
        g, s_, t_ = jobs.group, jobs.seeds, jobs.tasks
        cut = np.flatnonzero((g[1:] != g[:-1]) | (s_[1:] != s_[:-1]) | (t_[1:] != t_[:-1])) + 1
        self.bounds = np.concatenate([[0], cut, [len(jobs)]]).astype(np.int64)
        self.next_group = 0
        self.members: list[list[int]] = [[] for _ in range(n_sims)]
        self.slot_t = np.zeros(n_sims, dtype=np.int64)
        self.slot_return = np.zeros(n_sims)
        self.slot_since = np.zeros(n_sims, dtype=np.int64)
        self.active = np.zeros(n_sims, dtype=bool)
        self.actions = np.zeros((n_sims, policy.n_actions))
        self.action_bits = self.actions.view(np.int64)
        self.free = list(range(n_sims - 1, -1, -1))
        self.pending: list[tuple] = []
        self.live = self.live_slot = self.live_roots = self.live_capture = self.rep = \
            np.zeros(0, np.int64)
        self.step = 0
        self.to_capture = self.to_end = NEVER

    def count(self, slot: int) -> None:
        """Credit the slot's steps since the last count to its lowest job."""
        self.run.out.simulated[self.members[slot][0]] += self.step - self.slot_since[slot]
        self.slot_since[slot] = self.step

    def occupy(self, slot: int, jobs_here: list[int], t: int, ret: float) -> None:
        self.members[slot] = jobs_here
        self.slot_t[slot] = t
        self.slot_return[slot] = ret
        self.slot_since[slot] = self.step
        self.active[slot] = True

    def fill(self, slot: int) -> bool:
        """Put kept-aside work, else the next group, in a free slot; False if none."""
        if self.pending:
            state, jobs_here, t, ret = self.pending.pop()
            self.env.restore(slot, state)
            self.occupy(slot, jobs_here, t, ret)
            return True
        bounds = self.bounds
        if self.next_group < len(bounds) - 1:
            a, b = int(bounds[self.next_group]), int(bounds[self.next_group + 1])
            self.next_group += 1
            options = self.task_options[self.jobs.tasks[a]] if self.task_options else None
            self.env.reset(slot, int(self.jobs.seeds[a]), options)
            self.occupy(slot, list(range(a, b)), 0, 0.0)
            return True
        return False

    def fill_free(self) -> None:
        """Fill the free slots, lowest first, while there is work."""
        free = self.free
        while free and self.fill(free[-1]):
            free.pop()

    def next_capture(self, after: int) -> int:
        """Steps until a playing job's capture step, ``after`` steps or more ahead."""
        ahead = self.live_capture - self.slot_t[self.live_slot]
        ahead = ahead[ahead >= after]
        return int(ahead.min()) if len(ahead) else NEVER

    def rebuild(self, captured: bool) -> None:
        """The playing jobs from the slots' members; ``captured``: this step's
        observations are taken already (a fork's rebuild, before the step)."""
        slots = np.flatnonzero(self.active)
        lists = [self.members[s] for s in slots]
        sizes = np.array([len(m) for m in lists], dtype=np.int64)
        live = np.fromiter((j for m in lists for j in m), dtype=np.int64, count=int(sizes.sum()))
        self.live = live
        self.live_slot = np.repeat(slots, sizes)
        self.live_roots, self.live_capture = self.run.job_roots[live], self.capture[live]
        self.rep = np.empty(len(live), dtype=np.int64)
        self.to_capture = self.next_capture(1 if captured else 0)
        self.to_end = int(self.max_steps - self.slot_t[slots].max()) if len(slots) else NEVER

    def take_captures(self, obs: np.ndarray) -> None:
        """Captures: the observation before the step, as rollout takes it."""
        live, live_slot = self.live, self.live_slot
        for i in np.flatnonzero(self.live_capture == self.slot_t[live_slot]):
            self.run.out.captured[live[i]] = obs[live_slot[i]]
        self.to_capture = self.next_capture(1)

    def fork(self, acts: np.ndarray) -> None:
        """Split the slots whose jobs disagree on this step's actions ``acts`` (``rep`` as
        ``kernels.fork_classes`` left it): each slot keeps its first job's class, and every
        other class gets a copy of its state, in a free slot or kept aside."""
        live, live_slot, rep = self.live, self.live_slot, self.rep
        env, free, members = self.env, self.free, self.members
        slot_t, slot_return = self.slot_t, self.slot_return
        seg_start = np.searchsorted(live_slot, live_slot)  # each job's slot's first job
        for src in np.unique(live_slot[rep != seg_start]):
            seg = np.flatnonzero(live_slot == src)
            classes = {}
            for i in seg:
                classes.setdefault(int(rep[i]), []).append(int(live[i]))
            self.count(src)
            first = int(rep[seg[0]])
            state = env.snapshot(int(src))  # restore() only reads it: one for every class
            for r, jobs_here in classes.items():
                if r == first:
                    continue
                if free:
                    dst = free.pop()
                    env.restore(dst, state)
                    self.occupy(dst, jobs_here, int(slot_t[src]), float(slot_return[src]))
                    self.actions[dst] = acts[r]
                else:
                    self.pending.append((state, jobs_here, int(slot_t[src]),
                                         float(slot_return[src])))
            members[src] = classes[first]
        self.rebuild(True)

    def end_episodes(self, terminated: np.ndarray) -> None:
        """Record the episodes that ended at this step (``terminated``, or truncated), free
        their slots and fill them: kept-aside work first, then new groups."""
        out, members, free = self.run.out, self.members, self.free
        done = self.active & (terminated | (self.slot_t >= self.max_steps))
        for s in np.flatnonzero(done):
            self.count(int(s))
            info = self.env.episode_info(int(s)) if self.run.has_info else 0
            for j in members[s]:
                out.returns[j] = self.slot_return[s]
                out.lengths[j] = self.slot_t[s]
                out.info[j] = info
            members[s] = []
            self.active[s] = False
            free.append(int(s))
        free.sort(reverse=True)
        self.fill_free()
        self.rebuild(False)


def shared_rollout(env, policy, jobs: Jobs, task_options: list | None = None) -> Results:
    """Play ``jobs`` as ``matpg.evaluate.rollout.rollout`` does, with prefix sharing (module doc).

    Consecutive jobs of one ``jobs.group`` with the same seed and task start in one slot.
    Each step, every playing job's agent acts on its slot's observation
    (``kernels.fork_classes`` compares the actions); a slot whose jobs disagree keeps the
    first job's class and hands every other class a copy of its state: a free slot
    (``env.restore(dst, env.snapshot(src))``), or, with none free, a snapshot kept aside and
    restored when a slot frees (before any new group starts). The environment must offer
    ``snapshot(slot) -> state`` and ``restore(slot, state)`` besides the rollout interface.
    As in ``rollout``, observation captures and episode ends are found by countdowns
    (recomputed when the playing jobs change), and the agents of one slot act on its
    observation row in place (``kernels.act_rows``), not on a copy per job.

    Returns:
        The results, in job order, equal to ``rollout``'s without groups bit for bit;
        ``simulated`` counts each simulated step once (for the lowest job of its slot).
    """
    run = lockstep(env, policy, jobs, row_actor)
    if run.act is None:
        return run.out
    act = run.act
    sh = _Sharing(env, policy, jobs, run, task_options)
    active, slot_t, slot_return, free = sh.active, sh.slot_t, sh.slot_return, sh.free
    actions, action_bits = sh.actions, sh.action_bits
    sh.fill_free()
    sh.rebuild(False)
    while len(sh.live):
        interrupt.check()  # a Ctrl-C is taken here, between steps
        obs = env.observations()
        if sh.to_capture == 0:
            sh.take_captures(obs)
        acts = act(sh.live_roots, sh.live_slot, obs)
        bits = np.ascontiguousarray(acts).view(np.int64)
        if kernels.fork_classes(sh.live_slot, bits, action_bits, sh.rep):
            sh.fork(acts)
        # ``free`` holds exactly the inactive slots: none free, the full-batch path.
        rewards, terminated = env.step(actions, None if not free else active)
        # Free slots get 0 (the env's rewards there) and times that occupy() resets.
        slot_return += rewards
        slot_t += 1
        sh.step += 1
        sh.to_capture -= 1
        sh.to_end -= 1
        if sh.to_end == 0 or terminated.any():
            sh.end_episodes(terminated)
    return run.finish(env)


__all__ = ["arrange", "group_ends", "shared_rollout", "start_observations"]
