"""Evaluation: jobs (episodes) played by local worker processes, or in this process.

Each worker owns one batched environment (``matpg.tasks``) and plays chunks of jobs with
``matpg.engine.rollout``. The policy is sent to every worker once per generation; chunks
go to whichever worker is free. A worker that dies has its chunk played again by another;
results never depend on who played a job, so they are identical for any worker count.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from multiprocessing.connection import wait

import numpy as np

from .engine import Jobs, Results, rollout
from .policy import Policy
from .tasks import EnvSpec, make_batch_env


class WorkerError(RuntimeError):
    """No worker is left to play the remaining episodes."""


def _worker_main(conn, spec: EnvSpec, n_sims: int, backend: str, task_options) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    env = make_batch_env(spec, n_sims, backend)
    policy = None
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        kind = msg[0]
        if kind == "stop":
            return
        if kind == "policy":
            policy = msg[1]
            continue
        if kind == "jobs":
            _, chunk_id, jobs = msg
            results = rollout(env, policy, jobs, task_options)
            conn.send((chunk_id, results, os.getpid()))


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Evaluator:
    """Plays jobs for a policy, locally or on worker processes.

    Args:
        spec: the environment.
        task_options: per task index, the ``options`` for ``env.reset`` (None: no options).
        workers: 1 plays in this process; n > 1 starts n worker processes; 0 = all cores.
        sims_per_worker: simulations each worker steps in lockstep.
        backend: physics backend (see ``matpg.tasks.make_batch_env``).
    """

    def __init__(self, spec: EnvSpec, task_options=None, workers: int = 1,
                 sims_per_worker: int = 64, backend: str = "auto"):
        self.spec = spec
        self.task_options = task_options
        self.n_workers = workers or default_workers()
        self.sims = sims_per_worker
        self.backend = backend
        self._env = None
        self._procs: list = []
        self._conns: list = []
        if self.n_workers > 1:
            ctx = mp.get_context("spawn")
            for _ in range(self.n_workers):
                parent, child = ctx.Pipe()
                p = ctx.Process(target=_worker_main,
                                args=(child, spec, sims_per_worker, backend, task_options),
                                daemon=True)
                p.start()
                child.close()
                self._procs.append(p)
                self._conns.append(parent)
        else:
            self._env = make_batch_env(spec, sims_per_worker, backend)
        self.n_obs = None

    @property
    def worker_pids(self) -> list[int]:
        """Process ids of the live workers (empty when playing in-process)."""
        return [p.pid for p in self._procs if p.is_alive()]

    def run(self, policy: Policy, jobs: Jobs) -> Results:
        """Play every job; return results in job order.

        Raises:
            WorkerError: if every worker died before the jobs were played.
        """
        if self._env is not None:
            return rollout(self._env, policy, jobs, self.task_options)
        n = len(jobs)
        out = Results.empty(n, policy.n_obs)
        if n == 0:
            return out
        n_chunks = max(1, min(n, 4 * self.n_workers))
        bounds = np.linspace(0, n, n_chunks + 1).astype(np.int64)
        pending = list(range(n_chunks))
        alive = {i for i, p in enumerate(self._procs) if p.is_alive()}
        busy: dict[int, int] = {}
        for i in list(alive):
            try:
                self._conns[i].send(("policy", policy))
            except (BrokenPipeError, OSError):
                alive.discard(i)

        def dispatch(i: int) -> None:
            c = pending.pop(0)
            try:
                self._conns[i].send(("jobs", c, jobs.take(slice(bounds[c], bounds[c + 1]))))
                busy[i] = c
            except (BrokenPipeError, OSError):
                pending.insert(0, c)
                alive.discard(i)

        for i in sorted(alive):
            if pending:
                dispatch(i)
        done = 0
        while done < n_chunks:
            if not alive:
                raise WorkerError("every evaluation worker died; no worker is left to play "
                                  f"{n_chunks - done} chunk(s) of episodes")
            ready = wait([self._conns[i] for i in alive]
                         + [self._procs[i].sentinel for i in alive], timeout=60)
            for i in list(alive):
                conn = self._conns[i]
                if conn in ready or self._procs[i].sentinel in ready:
                    try:
                        if not conn.poll():
                            raise EOFError
                        c, res, _ = conn.recv()
                    except (EOFError, OSError):
                        # The worker died: its chunk goes back to the queue.
                        alive.discard(i)
                        if i in busy:
                            pending.insert(0, busy.pop(i))
                        continue
                    out.put(slice(bounds[c], bounds[c + 1]), res)
                    busy.pop(i, None)
                    done += 1
                    if pending:
                        dispatch(i)
            for i in sorted(alive):
                if i not in busy and pending:
                    dispatch(i)
        return out

    def close(self) -> None:
        """Stop the workers."""
        for conn in self._conns:
            try:
                conn.send(("stop",))
            except (BrokenPipeError, OSError):
                pass
        deadline = time.time() + 5
        for p in self._procs:
            p.join(max(0.0, deadline - time.time()))
            if p.is_alive():
                p.terminate()
        self._procs, self._conns = [], []

    def __enter__(self) -> Evaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
