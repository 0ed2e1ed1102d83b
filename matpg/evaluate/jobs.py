"""Lockstep rollouts: a batch of episodes advances together, one kernel call per step.

A *job* is one episode: (root, seed, task, capture step). The engine keeps every slot of a
batched environment busy: a finished episode's slot is refilled by the next waiting job.
Each episode's result depends only on its own job, never on which slot, worker or batch
played it, so results are identical for any number of workers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from matpg import kernels
from matpg.core.policy import Policy


@dataclass(frozen=True)
class Jobs:
    """Episodes to play, all arrays ``(n_jobs,)``.

    Attributes:
        roots: int32 vertex id of the agent.
        seeds: int64 episode seed (``env.reset(seed=...)``).
        tasks: int32 index into the task options list (e.g. obstacle lists).
        capture: int32 step at which to capture the observation for the behavioural
            archive, -1 for none.
        group: int64 prefix-sharing group (``matpg.evaluate.prefix``), or None: consecutive jobs
            of one group with the same seed and task start as one simulation, which forks
            where their actions differ. Results do not depend on it.
    """

    roots: np.ndarray
    seeds: np.ndarray
    tasks: np.ndarray
    capture: np.ndarray
    group: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.roots)

    def take(self, index) -> Jobs:
        """The jobs at ``index``."""
        return Jobs(self.roots[index], self.seeds[index], self.tasks[index],
                    self.capture[index], None if self.group is None else self.group[index])


@dataclass
class Results:
    """Outcome of each job, arrays ``(n_jobs, ...)``.

    Attributes:
        returns: float64 episode return.
        lengths: int32 steps played.
        captured: ``(n_jobs, n_obs)`` float64 observation at the capture step (nan if none).
        info: ``(n_jobs,)`` int32 task-specific count (sections passed for obstacles).
        simulated: ``(n_jobs,)`` int64 physics steps simulated for the job (its length, or
            with prefix sharing its share: each simulated step counts once, for the first
            job of those that shared it); None where not known (expanded results).
        physics_seconds: seconds the environment spent in the physics (``Batch.step``)
            for these jobs, nan where the environment does not measure it (its
            ``physics_seconds`` counter) or the results are assembled from others.
    """

    returns: np.ndarray
    lengths: np.ndarray
    captured: np.ndarray
    info: np.ndarray
    simulated: np.ndarray | None = None
    physics_seconds: float = math.nan

    @classmethod
    def empty(cls, n: int, n_obs: int) -> Results:
        """Results for n jobs, to be filled."""
        return cls(np.zeros(n), np.zeros(n, np.int32), np.full((n, n_obs), np.nan),
                   np.zeros(n, np.int32), np.zeros(n, np.int64), 0.0)

    def put(self, index, other: Results) -> None:
        """Write ``other`` (results of jobs ``index``) into self."""
        self.returns[index] = other.returns
        self.lengths[index] = other.lengths
        self.captured[index] = other.captured
        self.info[index] = other.info
        if self.simulated is not None:
            self.simulated[index] = (other.lengths if other.simulated is None
                                     else other.simulated)

    def take(self, index) -> Results:
        """The results at ``index``."""
        return Results(self.returns[index], self.lengths[index], self.captured[index],
                       self.info[index],
                       None if self.simulated is None else self.simulated[index])


def _kernel_arguments(policy: Policy, jobs: Jobs) -> tuple:
    """The policy's arrays as ``kernels.act`` takes them after the observations, once
    the jobs' roots are checked to be its vertices."""
    n_vertices = len(policy.vertex_kind)
    if len(jobs) and (jobs.roots.min() < 0 or jobs.roots.max() >= n_vertices):
        raise ValueError("jobs.roots must be vertex ids of this policy")
    return (policy.code, policy.code_start, policy.code_length, policy.constants,
            policy.vertex_kind, policy.vertex_n_edges, policy.edge_program,
            policy.edge_target, policy.n_actions)


def _observations(observations: np.ndarray, n_obs: int) -> np.ndarray:
    """``observations`` as contiguous float64, checked to have ``n_obs`` columns."""
    observations = np.ascontiguousarray(observations, dtype=np.float64)
    if observations.shape[1] != n_obs:
        raise ValueError(f"observations must be (n, {n_obs}), found {observations.shape}")
    return observations


def actor(policy: Policy, jobs: Jobs):
    """``act(roots, observations)`` on the policy's arrays, validated once per rollout.

    Calls ``kernels.act`` directly: the checks of ``Policy.act`` (shapes, root range)
    are done here once, not at every step. Any other object with an ``act(roots,
    observations)`` method (a hand-written controller, a baseline) is called as it is.
    """
    if not isinstance(policy, Policy):
        return policy.act
    arrays = _kernel_arguments(policy, jobs)
    n_obs = policy.n_obs

    def act(roots: np.ndarray, observations: np.ndarray) -> np.ndarray:
        return kernels.act(roots, _observations(observations, n_obs), *arrays)

    return act


def row_actor(policy: Policy, jobs: Jobs):
    """``act(roots, rows, observations)``: agent i acts on ``observations[rows[i]]``
    (``kernels.act_rows``, which reads the rows in place), validated once per rollout as
    :func:`actor`; other policies get ``observations[rows]``."""
    if not isinstance(policy, Policy):
        return lambda roots, rows, observations: policy.act(roots, observations[rows])
    arrays = _kernel_arguments(policy, jobs)
    n_obs = policy.n_obs

    def act(roots: np.ndarray, rows: np.ndarray, observations: np.ndarray) -> np.ndarray:
        return kernels.act_rows(roots, rows, _observations(observations, n_obs), *arrays)

    return act


NEVER = np.iinfo(np.int64).max


def physics_seconds(env) -> float:
    """The environment's ``physics_seconds`` counter (seconds its ``step`` spent in the
    physics so far), nan where it keeps none."""
    return float(getattr(env, "physics_seconds", math.nan))


@dataclass
class Lockstep:
    """What a lockstep rollout sets up before its first step (:func:`lockstep`).

    Attributes:
        out: the results, to be filled.
        act: the agents' actor; None when there are no jobs (nothing else is set then).
        job_roots: int32 ``jobs.roots``.
        has_info: whether the environment has ``episode_info``.
        physics_before: the environment's :func:`physics_seconds` at the start.
    """

    out: Results
    act: Callable | None = None
    job_roots: np.ndarray | None = None
    has_info: bool = False
    physics_before: float = math.nan

    def finish(self, env) -> Results:
        """The results, with the physics seconds ``env`` spent since the set-up."""
        self.out.physics_seconds = physics_seconds(env) - self.physics_before
        return self.out


def lockstep(env, policy, jobs: Jobs, make_actor: Callable) -> Lockstep:
    """The set-up that ``matpg.evaluate.rollout.rollout`` and
    ``matpg.evaluate.prefix.shared_rollout`` share: empty results and, with jobs, the
    physics counter, the actor ``make_actor(policy, jobs)`` (:func:`actor` or
    :func:`row_actor`, which check the roots), ``episode_info`` and the roots.

    Raises:
        ValueError: if a root is not a vertex of ``policy`` (with jobs only).
    """
    out = Results.empty(len(jobs), env.n_obs)
    if len(jobs) == 0:
        return Lockstep(out)
    physics_before = physics_seconds(env)
    act = make_actor(policy, jobs)
    return Lockstep(out, act, np.ascontiguousarray(jobs.roots, dtype=np.int32),
                    hasattr(env, "episode_info"), physics_before)


__all__ = [
    "Jobs",
    "Lockstep",
    "NEVER",
    "Results",
    "actor",
    "lockstep",
    "physics_seconds",
    "row_actor",
]
