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

from matpg import kernels
from matpg.evaluate.jobs import NEVER, Jobs, Results, actor, physics_seconds, row_actor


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
    n_jobs = len(jobs)
    n_sims = env.n_sims
    max_steps = env.max_steps
    out = Results.empty(n_jobs, env.n_obs)
    if n_jobs == 0:
        return out
    physics_before = physics_seconds(env)
    act = row_actor(policy, jobs)
    has_info = hasattr(env, "episode_info")
    job_roots = np.ascontiguousarray(jobs.roots, dtype=np.int32)
    capture = np.asarray(jobs.capture, dtype=np.int64)
    # The groups as runs of equal (group, seed, task).
    g, s_, t_ = jobs.group, jobs.seeds, jobs.tasks
    cut = np.flatnonzero((g[1:] != g[:-1]) | (s_[1:] != s_[:-1]) | (t_[1:] != t_[:-1])) + 1
    bounds = np.concatenate([[0], cut, [n_jobs]]).astype(np.int64)
    next_group = 0
    members: list[list[int]] = [[] for _ in range(n_sims)]
    slot_t = np.zeros(n_sims, dtype=np.int64)
    slot_return = np.zeros(n_sims)
    slot_since = np.zeros(n_sims, dtype=np.int64)  # the step of the slot's last count
    active = np.zeros(n_sims, dtype=bool)
    actions = np.zeros((n_sims, policy.n_actions))
    action_bits = actions.view(np.int64)
    free = list(range(n_sims - 1, -1, -1))  # popped from the end: lowest slot first
    pending: list[tuple] = []  # (state, members, t, return) kept aside
    # The playing jobs, slot by slot, and what the step loop reads of them (rebuild()).
    live = live_slot = live_roots = live_capture = rep = np.zeros(0, np.int64)
    step = 0  # steps of the batch so far
    to_capture = to_end = NEVER  # steps until the next capture, the next truncation

    def count(slot: int) -> None:
        """Credit the slot's steps since the last count to its lowest job."""
        out.simulated[members[slot][0]] += step - slot_since[slot]
        slot_since[slot] = step

    def occupy(slot: int, jobs_here: list[int], t: int, ret: float) -> None:
        members[slot] = jobs_here
        slot_t[slot] = t
        slot_return[slot] = ret
        slot_since[slot] = step
        active[slot] = True

    def fill(slot: int) -> bool:
        """Put kept-aside work, else the next group, in a free slot; False if none."""
        nonlocal next_group
        if pending:
            state, jobs_here, t, ret = pending.pop()
            env.restore(slot, state)
            occupy(slot, jobs_here, t, ret)
            return True
        if next_group < len(bounds) - 1:
            a, b = int(bounds[next_group]), int(bounds[next_group + 1])
            next_group += 1
            options = task_options[jobs.tasks[a]] if task_options else None
            env.reset(slot, int(jobs.seeds[a]), options)
            occupy(slot, list(range(a, b)), 0, 0.0)
            return True
        return False

    def next_capture(after: int) -> int:
        """Steps until a playing job's capture step, ``after`` steps or more ahead."""
        ahead = live_capture - slot_t[live_slot]
        ahead = ahead[ahead >= after]
        return int(ahead.min()) if len(ahead) else NEVER

    def rebuild(captured: bool) -> None:
        """The playing jobs from the slots' members; ``captured``: this step's
        observations are taken already (a fork's rebuild, before the step)."""
        nonlocal live, live_slot, live_roots, live_capture, rep, to_capture, to_end
        slots = np.flatnonzero(active)
        lists = [members[s] for s in slots]
        sizes = np.array([len(m) for m in lists], dtype=np.int64)
        live = np.fromiter((j for m in lists for j in m), dtype=np.int64, count=int(sizes.sum()))
        live_slot = np.repeat(slots, sizes)
        live_roots, live_capture = job_roots[live], capture[live]
        rep = np.empty(len(live), dtype=np.int64)
        to_capture = next_capture(1 if captured else 0)
        to_end = int(max_steps - slot_t[slots].max()) if len(slots) else NEVER

    while free and fill(free[-1]):
        free.pop()
    rebuild(False)
    while len(live):
        obs = env.observations()
        if to_capture == 0:
            # Captures: the observation before the step, as rollout takes it.
            for i in np.flatnonzero(live_capture == slot_t[live_slot]):
                out.captured[live[i]] = obs[live_slot[i]]
            to_capture = next_capture(1)
        acts = act(live_roots, live_slot, obs)
        bits = np.ascontiguousarray(acts).view(np.int64)
        if kernels.fork_classes(live_slot, bits, action_bits, rep):
            seg_start = np.searchsorted(live_slot, live_slot)  # each job's slot's first job
            for src in np.unique(live_slot[rep != seg_start]):
                seg = np.flatnonzero(live_slot == src)
                classes = {}
                for i in seg:
                    classes.setdefault(int(rep[i]), []).append(int(live[i]))
                count(src)
                first = int(rep[seg[0]])
                state = env.snapshot(int(src))  # restore() only reads it: one for every class
                for r, jobs_here in classes.items():
                    if r == first:
                        continue
                    if free:
                        dst = free.pop()
                        env.restore(dst, state)
                        occupy(dst, jobs_here, int(slot_t[src]), float(slot_return[src]))
                        actions[dst] = acts[r]
                    else:
                        pending.append((state, jobs_here, int(slot_t[src]),
                                        float(slot_return[src])))
                members[src] = classes[first]
            rebuild(True)
        # ``free`` holds exactly the inactive slots: none free, the full-batch path.
        rewards, terminated = env.step(actions, None if not free else active)
        # Free slots get 0 (the env's rewards there) and times that occupy() resets.
        slot_return += rewards
        slot_t += 1
        step += 1
        to_capture -= 1
        to_end -= 1
        if to_end == 0 or terminated.any():
            done = active & (terminated | (slot_t >= max_steps))
            for s in np.flatnonzero(done):
                count(int(s))
                info = env.episode_info(int(s)) if has_info else 0
                for j in members[s]:
                    out.returns[j] = slot_return[s]
                    out.lengths[j] = slot_t[s]
                    out.info[j] = info
                members[s] = []
                active[s] = False
                free.append(int(s))
            free.sort(reverse=True)
            while free and fill(free[-1]):
                free.pop()
            rebuild(False)
    out.physics_seconds = physics_seconds(env) - physics_before
    return out


__all__ = ["arrange", "group_ends", "shared_rollout", "start_observations"]
