"""Bookkeeping of batched simulations: which slots step, copies of rows, and the
classes of agents that act alike (prefix sharing's forks).
"""

from __future__ import annotations

from numba import njit

from matpg.kernels.constants import JIT_OPTIONS


@njit(**JIT_OPTIONS)
def partition(stepping, home, ids, counts):
    """Split the simulations that step by the batch they step in (the obstacle env's one
    batch per model), in one pass instead of a comparison and a gather per batch.

    Args:
        stepping: ``(m,)`` int64 ascending simulation ids.
        home: ``(n,)`` int64 the group (batch) of every simulation.
        ids: ``(G, n)`` int32, written: row ``g`` starts with group ``g``'s simulations of
            ``stepping``, ascending (what ``mujoco.batch.Batch.step`` takes).
        counts: ``(G,)`` int64, written: how many simulations each row holds.
    """
    counts[:] = 0
    for s in stepping:
        g = home[s]
        ids[g, counts[g]] = s
        counts[g] += 1


@njit(**JIT_OPTIONS)
def copy_rows(ids, src, dst):
    """``dst[ids] = src[ids]`` for 2-D arrays (rows of simulations ``ids``), without
    NumPy's fancy-indexing temporaries (several per step and batch in the obstacle env)."""
    for i in ids:
        dst[i] = src[i]


@njit(**JIT_OPTIONS)
def fork_classes(live_slot, bits, actions_out, rep):
    """Prefix sharing's step (``matpg.evaluate.prefix``): which jobs of one simulation act alike.

    Args:
        live_slot: ``(m,)`` int64 slot of each playing job, jobs of a slot contiguous.
        bits: ``(m, n_actions)`` int64, the jobs' actions viewed as their bits (equal bits,
            equal controls: -0.0 and 0.0 differ, as a nan payload would).
        actions_out: ``(n_sims, n_actions)`` int64 view of the slots' float64 action
            buffer, written: each slot's action, its first job's.
        rep: ``(m,)`` int64, written: for each job, the first job of its slot (in this
            order) with the same bits.

    Returns:
        The number of jobs that act unlike their slot's first job (0: nothing forks).
    """
    m, k = bits.shape
    forked = 0
    start = 0
    while start < m:
        s = live_slot[start]
        stop = start + 1
        while stop < m and live_slot[stop] == s:
            stop += 1
        for c in range(k):
            actions_out[s, c] = bits[start, c]
        rep[start] = start
        for i in range(start + 1, stop):
            rep[i] = -1
            for r in range(start, i):
                if rep[r] == r:
                    same = True
                    for c in range(k):
                        if bits[i, c] != bits[r, c]:
                            same = False
                            break
                    if same:
                        rep[i] = r
                        break
            if rep[i] == -1:
                rep[i] = i
            if rep[i] != start:
                forked += 1
        start = stop
    return forked
