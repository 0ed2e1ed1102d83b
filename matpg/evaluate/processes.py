"""Evaluation: jobs (episodes) played by local worker processes or in this process (Ray:
``matpg.evaluate.pool``).

Each worker owns one batched environment (``matpg.envs.batch``) and plays chunks of jobs with
``matpg.evaluate.rollout.rollout``. The policy is pickled once per generation and sent to every
worker. Chunks go to whichever worker is free, largest first: a chunk is about a
``1 / (2 * workers)`` share of the jobs not yet handed out, in whole batches of
``sims_per_worker`` episodes, so that the last chunks are small and the workers finish
together. A worker that dies has its chunk played again by another; a dead worker is
replaced at the start of the next :meth:`Evaluator.run`. A worker that hangs is caught
by a watchdog (:class:`Watchdog`: a chunk that takes far longer than its steps at the
measured rate) and replaced, its chunk played by another.
Results never depend on who played a job, so they are identical for any worker count
and either executor (this one, or Ray's in ``matpg.evaluate.pool``), whatever died or hung.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import pickle
import threading
import time
import traceback
from collections import deque
from multiprocessing.connection import wait
from multiprocessing.reduction import ForkingPickler

import numpy as np

from matpg import interrupt
from matpg.core.policy import Policy
from matpg.envs.batch import EnvSpec, make_batch_env
from matpg.evaluate.jobs import Jobs, Results
from matpg.evaluate.prefix import group_ends
from matpg.evaluate.rollout import play


class WorkerError(RuntimeError):
    """No worker is left to play the remaining episodes."""


class _Failure:
    """An exception raised in a worker, sent back as its traceback text."""

    def __init__(self, text: str):
        self.text = text


HANG_ENV = "MATPG_TEST_HANG_ONCE"
"""Test-only hook: when this environment variable names a file, the first worker (process
or Ray actor) that removes it, on receiving jobs, sleeps forever."""


def hang_if_asked() -> None:
    """The hang of :data:`HANG_ENV` (a hung worker for the watchdog's tests)."""
    path = os.environ.get(HANG_ENV)
    if not path:
        return
    try:
        os.remove(path)
    except FileNotFoundError:
        return
    while True:
        time.sleep(3600)


class Watchdog:
    """How long a chunk may take before its worker counts as hung.

    A chunk of n jobs holds at most ``n * max_steps`` steps. At the rate measured on the
    chunks played so far (steps per second of one worker; before any, a slow
    :attr:`assumed_rate`) it takes ``steps / rate`` seconds; its allowance is ``factor``
    times that, at least ``floor`` seconds, doubled for each time the chunk already timed
    out, so that a slow but live machine always gets through. A chunk that times out
    ``max_attempts`` times is an error, not an endless loop. A new worker (or actor) gets
    ``startup`` seconds to come up and take the policy.
    """

    assumed_rate = 5_000.0

    def __init__(self, max_steps: int, floor: float = 120.0, factor: float = 10.0,
                 max_attempts: int = 3, startup: float = 120.0):
        self.max_steps = max_steps
        self.floor = floor
        self.factor = factor
        self.max_attempts = max_attempts
        self.startup = startup
        self.steps = 0
        self.seconds = 0.0

    def record(self, steps: int, seconds: float) -> None:
        """A chunk of ``steps`` steps took ``seconds`` on one worker."""
        self.steps += steps
        self.seconds += seconds

    @property
    def rate(self) -> float:
        """Measured steps per second of one worker (:attr:`assumed_rate` before any)."""
        if self.steps == 0 or self.seconds <= 0:
            return self.assumed_rate
        return self.steps / self.seconds

    def allowance(self, n_jobs: int, timeouts: int = 0, max_steps: int | None = None) -> float:
        """Seconds a chunk of ``n_jobs`` jobs that already timed out ``timeouts`` times
        may take (episodes of at most ``max_steps`` steps; None: :attr:`max_steps`)."""
        expected = n_jobs * (max_steps or self.max_steps) / self.rate
        return max(self.floor, self.factor * expected) * 2.0 ** timeouts

    def give_up(self, chunk: tuple[int, int], timeouts: int, executor: str,
                max_steps: int | None = None) -> None:
        """Raise :class:`WorkerError` once ``chunk`` timed out ``max_attempts`` times."""
        if timeouts >= self.max_attempts:
            longest = self.allowance(chunk[1] - chunk[0], timeouts - 1, max_steps)
            raise WorkerError(
                f"episodes {chunk[0]}..{chunk[1] - 1} timed out {timeouts} times on "
                f"{executor} (the last allowed {longest:.0f} s at {self.rate:.0f} steps/s); "
                "every worker given them hung")


class _Sender(threading.Thread):
    """Sends one pickled message in the background, so that a worker that does not read
    (still starting, or hung) never blocks the parent; ``error`` holds a failed send."""

    def __init__(self, conn, message: bytes):
        super().__init__(daemon=True)
        self.conn = conn
        self.message = message
        self.error: Exception | None = None
        self.started_at = time.perf_counter()
        self.start()

    def run(self) -> None:
        try:
            self.conn.send_bytes(self.message)
        except (BrokenPipeError, OSError, ValueError) as e:  # ValueError: closed meanwhile
            self.error = e


def _worker_main(conn, spec: EnvSpec, n_sims: int, backend: str, task_options) -> None:
    interrupt.ignore_in_worker()  # the parent takes Ctrl-C and stops its workers
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    env = make_batch_env(spec, n_sims, backend)
    policy = None
    while True:
        try:
            kind, *payload = conn.recv()
        except (EOFError, OSError):
            return
        if kind == "stop":
            return
        if kind == "policy":
            policy = pickle.loads(payload[0])
        elif kind == "jobs":
            tag, jobs = payload
            hang_if_asked()
            try:
                result = play(env, policy, jobs, task_options)
            except Exception:  # noqa: BLE001 - reported to the parent, which raises
                result = _Failure(traceback.format_exc())
            conn.send((tag, result))


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Chunks:
    """Job ranges still to be played: re-queued ranges first, then guided fresh chunks.

    A fresh chunk is ``ceil(remaining / (2 * n_workers))`` jobs, rounded down to whole
    batches of ``sims`` while it is at least one batch, and never below ``min_size``; with
    ``ends`` (the exclusive ends of the prefix-sharing groups, ``matpg.evaluate.prefix.group_ends``)
    it then runs on to the end of the group it stops in, so that a group is never split.
    """

    def __init__(self, n_jobs: int, n_workers: int, sims: int, min_size: int | None = None,
                 ends: np.ndarray | None = None):
        self.n = n_jobs
        self.ends = ends
        self.n_workers = max(1, n_workers)
        self.sims = max(1, sims)
        self.min_size = max(1, self.sims // 8 if min_size is None else min_size)
        self.cursor = 0
        self.requeued: deque[tuple[int, int]] = deque()

    def __bool__(self) -> bool:
        return bool(self.requeued) or self.cursor < self.n

    def take(self) -> tuple[int, int]:
        """The next ``(start, stop)`` range (call only while ``bool(self)``)."""
        if self.requeued:
            return self.requeued.popleft()
        remaining = self.n - self.cursor
        size = -(-remaining // (2 * self.n_workers))
        if size >= self.sims:
            size -= size % self.sims
        size = min(remaining, max(size, self.min_size))
        start = self.cursor
        self.cursor += size
        if self.ends is not None:
            self.cursor = int(self.ends[np.searchsorted(self.ends, self.cursor)])
        return start, self.cursor

    def put_back(self, chunk: tuple[int, int]) -> None:
        """A chunk whose worker died: played next."""
        self.requeued.appendleft(chunk)


class _Run:
    """The state of one :meth:`Evaluator.run` on worker processes: the jobs, their
    results so far (``done`` of them played), the chunks still to hand out, the pickled
    policy ``message``, the workers still ``alive``, the chunk each ``busy`` one plays (sent
    at ``sent_at``, due by ``deadline``), the times each chunk timed out, ``stats``
    (``Evaluator.last_run``'s counts), ``busy_s`` (the workers' seconds on chunks) and
    ``physics`` (the played chunks' ``physics_seconds``)."""

    def __init__(self, run_id: int, jobs: Jobs, out: Results, watchdog: Watchdog,
                 chunks: Chunks, message: bytes, alive: set[int]):
        self.run_id = run_id
        self.jobs = jobs
        self.out = out
        self.watchdog = watchdog
        self.chunks = chunks
        self.message = message
        self.alive = alive
        self.stats = {"chunks": 0, "requeued": 0, "deaths": 0, "timeouts": 0}
        self.busy: dict[int, tuple[int, int]] = {}
        self.sent_at: dict[int, float] = {}
        self.deadline: dict[int, float] = {}
        self.timeouts: dict[tuple[int, int], int] = {}  # chunk -> times it timed out
        self.busy_s = 0.0
        self.physics = 0.0
        self.done = 0


class Evaluator:
    """Plays jobs for a policy, locally or on worker processes.

    Args:
        spec: the environment.
        task_options: per task index, the ``options`` for ``env.reset`` (None: no options).
        workers: 1 plays in this process; n > 1 starts n worker processes; 0 = all cores.
        sims_per_worker: simulations each worker steps in lockstep.
        backend: physics backend (see ``matpg.envs.batch.make_batch_env``).
        min_chunk: smallest chunk of jobs sent to a worker (None: ``sims_per_worker // 8``).
        watchdog: when a worker counts as hung (None: :class:`Watchdog` defaults).
    """

    def __init__(self, spec: EnvSpec, task_options=None, workers: int = 1,
                 sims_per_worker: int = 64, backend: str = "auto",
                 min_chunk: int | None = None, watchdog: Watchdog | None = None):
        self.spec = spec
        self.task_options = task_options
        self.n_workers = workers or default_workers()
        self.sims = sims_per_worker
        self.backend = backend
        self.min_chunk = min_chunk
        self.watchdog = watchdog or Watchdog(spec.max_steps)
        self._env = None
        self._ctx = mp.get_context("spawn")
        self._procs: list = []
        self._conns: list = []
        self._runs = 0
        self._dead: set[int] = set()  # workers seen dying (perhaps not reaped yet)
        self._senders: dict[int, _Sender] = {}  # policy sends still going on, per worker
        self.last_run: dict = {}
        if self.n_workers > 1:
            for _ in range(self.n_workers):
                self._procs.append(None)
                self._conns.append(None)
                self._start_worker(len(self._procs) - 1)
        else:
            self._env = make_batch_env(spec, sims_per_worker, backend)

    def _start_worker(self, i: int) -> None:
        old = self._procs[i]
        if old is not None:  # a dead or hung worker: kill and reap it
            if old.is_alive():
                old.kill()
            old.join(5)
        self._dead.discard(i)
        parent, child = self._ctx.Pipe()
        p = self._ctx.Process(target=_worker_main, daemon=True,
                              args=(child, self.spec, self.sims, self.backend,
                                    self.task_options))
        p.start()
        child.close()
        if self._conns[i] is not None:
            self._conns[i].close()
        self._procs[i], self._conns[i] = p, parent

    @property
    def worker_pids(self) -> list[int]:
        """Process ids of the live workers (empty when playing in-process)."""
        return [p.pid for i, p in enumerate(self._procs)
                if i not in self._dead and p is not None and p.is_alive()]

    def run(self, policy: Policy, jobs: Jobs) -> Results:
        """Play every job; return results in job order.

        Dead workers are replaced first; a worker that dies during the run has its chunk
        played by another. A worker whose chunk outlasts its allowance (see
        :class:`Watchdog`), or that does not take the policy within ``startup`` seconds,
        is killed and replaced at once, and its chunk goes back to the queue. Afterwards
        ``last_run`` holds ``seconds`` (wall time), ``chunks`` (handed out, re-queued ones
        included), ``requeued``, ``deaths``, ``timeouts``, ``utilization`` (the share of
        ``workers x seconds`` the workers spent on chunks, measured from this process:
        below 1 by the tail, where some wait for the last) and ``physics_seconds`` (the
        seconds the workers' environments spent in the physics, summed over the chunks
        played: ``Results.physics_seconds``; nan where the environment keeps no count).

        Raises:
            WorkerError: if every worker died before the jobs were played, or a chunk
                timed out ``watchdog.max_attempts`` times.
            RuntimeError: if playing raised an exception in a worker (its traceback).
        """
        if self._env is not None:
            t_start = time.perf_counter()
            res = play(self._env, policy, jobs, self.task_options)
            self.last_run = {"seconds": time.perf_counter() - t_start,
                             "physics_seconds": res.physics_seconds}
            return res
        n = len(jobs)
        out = Results.empty(n, policy.n_obs)
        if n == 0:
            self.last_run = {"seconds": 0.0, "physics_seconds": 0.0}
            return out
        self._runs += 1
        t_start = time.perf_counter()
        run = self._start_run(policy, jobs, out)
        while run.done < n:
            interrupt.check()  # a Ctrl-C is taken here, between chunks
            now = time.perf_counter()
            self._hand_out(run, now)
            if not run.alive:
                raise WorkerError(
                    f"every evaluation worker died ({len(self._procs)} started); "
                    f"{n - run.done} of {n} episodes were left unplayed")
            # At most 0.25 s, so that a Ctrl-C (a flag while training) is taken soon.
            wait_s = min([run.deadline[i] - now for i in run.busy]
                         + [0.05 if self._senders else 0.25])
            ready = set(wait([self._conns[i] for i in run.alive]
                             + [self._procs[i].sentinel for i in run.alive],
                             timeout=max(wait_s, 0.0)))
            self._collect(run, ready)
            self._check_deadlines(run)
        seconds = time.perf_counter() - t_start
        self.last_run = {"seconds": seconds, **run.stats,
                         "utilization": run.busy_s / (len(self._procs) * max(seconds, 1e-12)),
                         "physics_seconds": run.physics}
        return out

    def _start_run(self, policy: Policy, jobs: Jobs, out: Results) -> _Run:
        """Replace the dead (and still-sending) workers, cut the jobs into chunks and
        start sending every worker the policy, pickled once."""
        senders = self._senders
        for i, p in enumerate(self._procs):
            # A send left from an interrupted run must not interleave with a new one.
            stuck = i in senders and senders[i].is_alive()
            if stuck or i in self._dead or not p.is_alive():
                self._start_worker(i)
        chunks = Chunks(len(jobs), self.n_workers, self.sims, self.min_chunk, group_ends(jobs))
        # Pickled once; every worker is sent the same bytes, in the background.
        message = bytes(ForkingPickler.dumps(
            ("policy", pickle.dumps(policy, protocol=pickle.HIGHEST_PROTOCOL))))
        run = _Run(self._runs, jobs, out, self.watchdog, chunks, message,
                   set(range(len(self._procs))))
        senders.clear()
        senders.update({i: _Sender(self._conns[i], message) for i in run.alive})
        return run

    def _hand_out(self, run: _Run, now: float) -> None:
        """Give every live worker that took its policy and has no chunk the next one; a
        worker whose policy send failed or takes longer than ``startup`` is lost."""
        senders = self._senders
        for i in sorted(run.alive):
            sender = senders.get(i)
            if sender is not None:
                if sender.is_alive():
                    if now - sender.started_at > run.watchdog.startup:
                        self._lose(run, i, hung=True)  # does not take its policy
                    continue
                del senders[i]
                if sender.error is not None:
                    self._lose(run, i, hung=False)
                    continue
            if i not in run.busy and run.chunks:
                self._dispatch(run, i)

    def _dispatch(self, run: _Run, i: int) -> None:
        """Send worker i the next chunk, with its deadline."""
        chunk = run.chunks.take()
        run.stats["chunks"] += 1
        run.busy[i] = chunk
        try:
            self._conns[i].send(("jobs", (run.run_id, *chunk), run.jobs.take(slice(*chunk))))
        except (BrokenPipeError, OSError):
            self._lose(run, i, hung=False)
            return
        run.sent_at[i] = time.perf_counter()
        run.deadline[i] = run.sent_at[i] + run.watchdog.allowance(chunk[1] - chunk[0],
                                                                  run.timeouts.get(chunk, 0))

    def _collect(self, run: _Run, ready: set) -> None:
        """Take the results of the workers in ``ready`` (a worker that is ready with none
        died); results of an interrupted earlier run are dropped."""
        for i in sorted(run.alive):
            conn = self._conns[i]
            if conn not in ready and self._procs[i].sentinel not in ready:
                continue
            try:
                if not conn.poll():
                    raise EOFError
                tag, res = conn.recv()
            except (EOFError, OSError):
                self._lose(run, i, hung=False)  # the worker died
                continue
            if tag != (run.run_id, *run.busy.get(i, (-1, -1))):
                continue  # a result of an interrupted earlier run
            elapsed = time.perf_counter() - run.sent_at[i]
            run.busy_s += elapsed
            start, stop = run.busy.pop(i)
            if isinstance(res, _Failure):
                raise RuntimeError(f"an evaluation worker failed on episodes "
                                   f"{start}..{stop - 1}:\n{res.text}")
            run.watchdog.record(int(res.lengths.sum()), elapsed)
            run.out.put(slice(start, stop), res)
            run.physics += res.physics_seconds
            run.done += stop - start

    def _check_deadlines(self, run: _Run) -> None:
        """A worker whose chunk outlasts its deadline is lost as hung (the watchdog gives
        up on a chunk that timed out too often)."""
        now = time.perf_counter()
        for i in sorted(run.busy):
            if now > run.deadline[i]:
                chunk = run.busy[i]
                run.timeouts[chunk] = run.timeouts.get(chunk, 0) + 1
                run.watchdog.give_up(chunk, run.timeouts[chunk], "evaluation workers")
                self._lose(run, i, hung=True)

    def _lose(self, run: _Run, i: int, hung: bool) -> None:
        """Worker i died or hangs: its chunk goes back to the queue. A hung worker is
        replaced at once, a dead one at the next run."""
        stats = run.stats
        stats["timeouts" if hung else "deaths"] += 1
        self._senders.pop(i, None)
        if i in run.busy:
            run.chunks.put_back(run.busy.pop(i))
            stats["requeued"] += 1
        if hung:
            if stats["timeouts"] > run.watchdog.max_attempts * len(self._procs):
                raise WorkerError(f"evaluation workers keep hanging ({stats['timeouts']} "
                                  f"timeouts in one run of {len(run.jobs)} episodes)")
            self._start_worker(i)
            self._senders[i] = _Sender(self._conns[i], run.message)
        else:
            run.alive.discard(i)
            self._dead.add(i)

    def close(self) -> None:
        """Stop the workers (a hung one, or one still being sent its policy, is killed)."""
        for i, conn in enumerate(self._conns):
            if i in self._senders and self._senders[i].is_alive():
                continue
            try:
                conn.send(("stop",))
            except (BrokenPipeError, OSError):
                pass
        deadline = time.time() + 5
        for p in self._procs:
            p.join(max(0.0, deadline - time.time()))
            if p.is_alive():
                p.kill()
                p.join(5)
        for conn in self._conns:
            conn.close()
        self._procs, self._conns = [], []

    def __enter__(self) -> Evaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = ["HANG_ENV", "Evaluator", "Watchdog", "WorkerError", "default_workers"]
