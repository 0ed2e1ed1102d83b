"""A shared pool of evaluation actors that plays the generations of several runs at once.

One scheduler thread owns the actors. A run, in any thread, :meth:`SharedPool.submit`\\ s
a batch of jobs (a generation's episodes, or its validation) with its environment and
policy, and waits for the results. The scheduler hands chunks of every pending request to
whichever actor is free, oldest request first, so that while one run selects, mutates and
writes its files, or waits for its last chunk, the actors play the other runs' episodes
instead of idling behind its barrier. A job's result never depends on which actor played
it, nor with which other jobs (``matpg.evaluate.rollout``), so every run's results are those of a
local run, bit for bit.

Actors are Ray actors (:class:`RayActors`: one CPU each, wherever Ray places them on the
cluster) or threads of this process (:class:`LocalActors`: the same scheduling without
Ray, for tests). An actor that dies (a lost node) has its chunk played by another and is
replaced at once; so is one whose chunk outlasts its :class:`~matpg.evaluate.processes.Watchdog`
allowance (it is killed first). A replacement that does not come up within
``watchdog.startup`` seconds (the cluster lost that capacity) is dropped with a warning;
once every actor is lost, every waiting run gets a :class:`~matpg.evaluate.processes.WorkerError`.
An actor keeps a batched environment for each (environment, simulations, physics backend)
it was asked for, and the last policies it fetched, a few of each.

:class:`RayEvaluator` is the evaluator of one run (``matpg.evolve.train``) on such a pool: its
own, or one shared by the runs of a study (``matpg.evolve.study``); :func:`make_evaluator` picks
it or the local ``matpg.evaluate.processes.Evaluator``.
"""

from __future__ import annotations

import pickle
import sys
import threading
import time
from dataclasses import dataclass, field

from matpg.core.policy import Policy
from matpg.envs.batch import EnvSpec
from matpg.evaluate.actors import ActorLost, RayActors
from matpg.evaluate.jobs import Jobs, Results
from matpg.evaluate.prefix import group_ends
from matpg.evaluate.processes import (
    Chunks,
    Evaluator,
    Watchdog,
    WorkerError,
)


# ------------------------------------------------------------------------------ the pool
@dataclass(eq=False)
class Request:
    """Jobs of one run submitted to the pool; :meth:`result` waits for their results."""

    env_key: bytes
    env_args: tuple
    options: list | None
    policy_key: int
    policy_box: list
    jobs: Jobs
    max_steps: int
    sims: int
    min_chunk: int | None
    out: Results
    submitted: float = field(default_factory=time.perf_counter)
    seconds: float = 0.0
    done_jobs: int = 0
    chunks: Chunks | None = None
    timeouts: dict = field(default_factory=dict)  # chunk -> times it timed out
    error: BaseException | None = None
    cancelled: bool = False
    stats: dict = field(default_factory=lambda: {"chunks": 0, "requeued": 0, "deaths": 0,
                                                 "timeouts": 0, "physics_seconds": 0.0})
    event: threading.Event = field(default_factory=threading.Event)

    @property
    def open(self) -> bool:
        """Still to be played (not done, failed or cancelled)."""
        return not self.event.is_set() and not self.cancelled

    def result(self) -> Results:
        """Wait for every job; return the results in job order.

        Raises:
            WorkerError: every actor was lost, a chunk timed out too often, or the pool
                was closed.
            RuntimeError: an actor's code raised (its traceback).
        """
        self.event.wait()
        if self.error is not None:
            raise self.error
        return self.out

    def _finish(self, error: BaseException | None = None) -> None:
        if self.event.is_set():
            return
        self.error = error
        self.seconds = time.perf_counter() - self.submitted
        self.event.set()


@dataclass
class _Slot:
    """An actor that is up: its handle, process, node, and whether it played a chunk."""

    handle: object
    pid: int
    node: str
    warm: bool = False


@dataclass
class _Task:
    """A chunk in flight on an actor."""

    actor: int
    request: Request
    chunk: tuple[int, int]
    sent: float
    deadline: float


class SharedPool:
    """Evaluation actors shared by the runs of this process (see the module docstring).

    Args:
        actors: :class:`RayActors` or :class:`LocalActors`.
        workers: actors to keep (0: one per CPU of ``actors.cpus()``).
        watchdog: when an actor counts as hung or failed to start (None: defaults).

    Attributes:
        counts: actors ``started``, ``lost`` (died or killed), ``dropped`` (did not come
            up), chunks handed out, ``requeued`` and timed out.
        steps: steps simulated; ``busy_s``: actor-seconds spent on chunks (seen from
            here, transfers included); ``capacity_s``: actor-seconds of actors that were up.
        peak_requests: most requests pending at once.
    """

    poll_s = 0.02
    """How often the scheduler looks for new requests while some actor is idle."""

    def __init__(self, actors, workers: int = 0, watchdog: Watchdog | None = None):
        self.actors = actors
        self.n_workers = workers or actors.cpus()
        self.watchdog = watchdog or Watchdog(max_steps=1000)
        self.counts = {"started": 0, "lost": 0, "dropped": 0, "chunks": 0, "requeued": 0,
                       "timeouts": 0}
        self.steps = 0
        self.busy_s = 0.0
        self.capacity_s = 0.0
        self.peak_requests = 0
        self._lock = threading.Lock()
        self._incoming: list[Request] = []
        self._wake = threading.Event()
        self._closed = False
        self._serial = 0
        # Owned by the scheduler thread from here on.
        self._up: dict[int, _Slot] = {}
        self._idle: list[int] = []
        self._starting: dict = {}  # ready future -> (actor number, handle, start time)
        self._inflight: dict = {}  # result future -> _Task
        self._active: list[Request] = []
        self._next_actor = 0
        self._clock = time.perf_counter()
        for _ in range(self.n_workers):
            self._start_actor()
        self._thread = threading.Thread(target=self._loop, daemon=True, name="matpg-pool")
        self._thread.start()

    # ---------------------------------------------------------------- the runs' side
    def submit(self, spec: EnvSpec, sims: int, backend: str, options, policy: Policy,
               jobs: Jobs, min_chunk: int | None = None) -> Request:
        """Queue ``jobs`` for ``policy`` on ``make_batch_env(spec, sims, backend)`` with
        reset ``options`` per task index; return the :class:`Request` to wait on.

        Raises:
            WorkerError: the pool is closed.
        """
        env_args = (spec, sims, backend)
        with self._lock:
            if self._closed:
                raise WorkerError("the evaluation pool is closed")
            self._serial += 1
            serial = self._serial
        req = Request(pickle.dumps(env_args), env_args, options, serial,
                      self.actors.put(policy) if len(jobs) else [], jobs, spec.max_steps, sims,
                      min_chunk, Results.empty(len(jobs), policy.n_obs))
        if len(jobs) == 0:
            req._finish()
            return req
        with self._lock:
            self._incoming.append(req)
        self._wake.set()
        return req

    def cancel(self, req: Request) -> None:
        """Drop what is left of ``req`` (its waiter went away); nothing if it is done."""
        req.cancelled = True
        self._wake.set()

    @property
    def worker_pids(self) -> list[int]:
        """Process ids of the actors that are up."""
        return [s.pid for s in list(self._up.values())]

    def in_flight(self) -> list[_Slot]:
        """The actors playing a chunk now."""
        up = dict(self._up)
        return [up[t.actor] for t in list(self._inflight.values()) if t.actor in up]

    @property
    def utilization(self) -> float:
        """Share of the up actors' time spent on chunks so far."""
        return self.busy_s / self.capacity_s if self.capacity_s > 0 else 0.0

    def close(self) -> None:
        """Stop the scheduler and kill the actors; waiting runs get a WorkerError."""
        with self._lock:
            self._closed = True
        self._wake.set()
        self._thread.join(60)

    def __enter__(self) -> SharedPool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---------------------------------------------------------------- the scheduler
    def _loop(self) -> None:
        try:
            while self._step():
                pass
        except BaseException as e:  # a bug here must not leave the runs waiting forever
            self._fail_all(WorkerError(f"the evaluation pool stopped ({type(e).__name__}: "
                                       f"{e})"))
            raise
        finally:
            for slot in self._up.values():
                self.actors.kill(slot.handle)
            for _, handle, _ in self._starting.values():
                self.actors.kill(handle)
            self._up.clear()
            self._starting.clear()
            self._fail_all(WorkerError("the evaluation pool was closed"))

    def _step(self) -> bool:
        """One round: take new requests, hand out chunks, wait for a result, handle what
        came back and what is late; False once the pool is closed."""
        with self._lock:
            incoming, self._incoming = self._incoming, []
            if self._closed:
                self._active += incoming
                return False
        for req in incoming:
            # Chunks sized for this request's share of the actors, at least one batch
            # each when the share is small (results do not depend on the chunks).
            n_up = max(1, len(self._up) + len(self._starting))
            share = max(1, n_up // (1 + sum(r.open for r in self._active)))
            req.chunks = Chunks(len(req.jobs), share, req.sims, req.min_chunk,
                                 group_ends(req.jobs))
            self._active.append(req)
        self._active = [r for r in self._active if r.open]
        self.peak_requests = max(self.peak_requests, len(self._active))
        self._dispatch()

        now = time.perf_counter()
        startup = self.watchdog.startup
        limits = ([t.deadline for t in self._inflight.values()]
                  + [t0 + startup for _, _, t0 in self._starting.values()])
        timeout = min([1.0] + [d - now for d in limits])
        if self._idle:
            timeout = min(timeout, self.poll_s)  # a new request could be handed out
        futures = [*self._inflight, *self._starting]
        if futures:
            ready = self.actors.wait(futures, max(0.0, timeout))
        else:
            self._wake.wait(max(0.0, timeout))
            self._wake.clear()
            ready = []
        now = time.perf_counter()
        self.capacity_s += len(self._up) * (now - self._clock)
        self._clock = now
        for f in ready:
            if f in self._starting:
                self._came_up(f)
            elif f in self._inflight:
                self._finished(f)
        self._check_late(time.perf_counter())
        if not self._up and not self._starting:
            pending = [r for r in self._active if r.open]
            if pending:
                left = sum(len(r.jobs) - r.done_jobs for r in pending)
                self._fail_all(WorkerError(
                    f"every evaluation actor was lost ({self.counts['started']} started); "
                    f"{left} episodes of {len(pending)} request(s) were left unplayed"))
        return True

    def _dispatch(self) -> None:
        """Give every idle actor a chunk of the oldest request that has one left."""
        while self._idle:
            req = next((r for r in self._active if r.open and r.chunks), None)
            if req is None:
                return
            number = self._idle.pop(0)
            slot = self._up[number]
            chunk = req.chunks.take()
            try:
                jobs = req.jobs.take(slice(*chunk))
            except Exception as e:  # noqa: BLE001 - the run's own jobs are at fault
                self._idle.append(number)
                req._finish(RuntimeError(f"cannot take episodes {chunk[0]}..{chunk[1] - 1}: "
                                         f"{e}"))
                continue
            future = self.actors.play(slot.handle, req.env_key, req.env_args,
                                      req.policy_key, req.policy_box, jobs, req.options)
            sent = time.perf_counter()
            cold = 0.0 if slot.warm else self.watchdog.startup  # imports, compilation, env
            allowance = self.watchdog.allowance(chunk[1] - chunk[0],
                                                req.timeouts.get(chunk, 0), req.max_steps)
            self._inflight[future] = _Task(number, req, chunk, sent, sent + cold + allowance)
            req.stats["chunks"] += 1
            self.counts["chunks"] += 1

    def _finished(self, future) -> None:
        task = self._inflight.pop(future)
        req, (start, stop) = task.request, task.chunk
        try:
            res = self.actors.get(future)
        except ActorLost:
            req.stats["deaths"] += 1
            self._lose(task.actor)
            self._requeue(task)
            return
        except Exception as e:  # noqa: BLE001 - the actor's code raised: the run fails
            self._idle.append(task.actor)
            req._finish(RuntimeError(f"an evaluation actor failed on episodes "
                                     f"{start}..{stop - 1}:\n{e}"))
            return
        elapsed = time.perf_counter() - task.sent
        slot = self._up.get(task.actor)
        if slot is None:  # not expected: an actor is lost only with its own chunk
            return
        steps = int(res.lengths.sum())
        if slot.warm:  # a cold chunk's time is not the rate
            self.watchdog.record(steps, elapsed)
        slot.warm = True
        self.steps += steps
        self.busy_s += elapsed
        self._idle.append(task.actor)
        if not req.open:
            return  # failed or abandoned meanwhile
        req.out.put(slice(start, stop), res)
        req.stats["physics_seconds"] += res.physics_seconds
        req.done_jobs += stop - start
        if req.done_jobs == len(req.jobs):
            req._finish()

    def _check_late(self, now: float) -> None:
        """Kill and replace the actors whose chunk is late (its chunk goes back to its
        request), and drop the new actors that did not come up in time."""
        for future, task in list(self._inflight.items()):
            if now <= task.deadline:
                continue
            del self._inflight[future]
            req = task.request
            req.stats["timeouts"] += 1
            self.counts["timeouts"] += 1
            self._lose(task.actor)
            if not req.open:
                continue
            times = req.timeouts[task.chunk] = req.timeouts.get(task.chunk, 0) + 1
            try:
                self.watchdog.give_up(task.chunk, times, "evaluation actors", req.max_steps)
            except WorkerError as e:
                req._finish(e)
                continue
            self._requeue(task)
        for future, (_, handle, t0) in list(self._starting.items()):
            if now - t0 > self.watchdog.startup:
                del self._starting[future]
                self.actors.kill(handle)
                self._dropped(f"did not start within {self.watchdog.startup:.0f} s")

    def _came_up(self, future) -> None:
        number, handle, _ = self._starting.pop(future)
        try:
            pid, node = self.actors.get(future)
        except Exception as e:  # noqa: BLE001 - lost, or its construction failed
            self.actors.kill(handle)
            self._dropped(f"failed to start ({str(e).splitlines()[0] if str(e) else e!r})")
            return
        self._up[number] = _Slot(handle, pid, node)
        self._idle.append(number)

    def _dropped(self, why: str) -> None:
        self.counts["dropped"] += 1
        print(f"warning: an evaluation actor {why}; going on with {len(self._up)} (and "
              f"{len(self._starting)} starting)", file=sys.stderr)

    def _start_actor(self) -> None:
        handle = self.actors.start()
        self._starting[self.actors.ready(handle)] = (self._next_actor, handle,
                                                     time.perf_counter())
        self._next_actor += 1
        self.counts["started"] += 1

    def _lose(self, number: int) -> None:
        """Actor ``number`` died or hangs: kill it and start a replacement."""
        slot = self._up.pop(number, None)
        if slot is None:
            return
        if number in self._idle:
            self._idle.remove(number)
        self.actors.kill(slot.handle)
        self.counts["lost"] += 1
        if not self._closed:
            self._start_actor()

    def _requeue(self, task: _Task) -> None:
        if task.request.open:
            task.request.chunks.put_back(task.chunk)
            task.request.stats["requeued"] += 1
            self.counts["requeued"] += 1

    def _fail_all(self, error: WorkerError) -> None:
        with self._lock:
            incoming, self._incoming = self._incoming, []
        for req in self._active + incoming:
            req._finish(error)
        self._active = []


# ------------------------------------------------------------------------------ one run
class RayEvaluator:
    """The evaluator of one run on a :class:`SharedPool` of Ray actors (same interface as
    ``matpg.evaluate.processes.Evaluator``).

    Without ``pool``, starts a pool of its own (``workers`` actors, 0: one per CPU of the
    cluster; on the running Ray instance, or see :class:`RayActors` for ``address``) and
    closes it with :meth:`close`; with ``pool``, plays on it and leaves it open.

    Args:
        spec, task_options, sims_per_worker, backend, min_chunk: as ``Evaluator``.
        workers: actors of its own pool (0: one per CPU of the cluster).
        address: Ray cluster of its own pool (see :class:`RayActors`).
        watchdog: of its own pool (None: ``Watchdog(spec.max_steps)``).
        pool: a shared pool to play on.
    """

    def __init__(self, spec: EnvSpec, task_options=None, workers: int = 0,
                 sims_per_worker: int = 64, backend: str = "auto",
                 min_chunk: int | None = None, address: str | None = None,
                 watchdog: Watchdog | None = None, pool: SharedPool | None = None):
        self.spec = spec
        self.task_options = task_options
        self.sims = sims_per_worker
        self.backend = backend
        self.min_chunk = min_chunk
        self._own = pool is None
        self.pool = pool if pool is not None else SharedPool(
            RayActors(address, workers), workers, watchdog or Watchdog(spec.max_steps))
        self.n_workers = self.pool.n_workers
        self.last_run: dict = {}

    @property
    def watchdog(self) -> Watchdog:
        """The pool's watchdog."""
        return self.pool.watchdog

    @property
    def worker_pids(self) -> list[int]:
        """Process ids of the pool's actors that are up."""
        return self.pool.worker_pids

    def run(self, policy: Policy, jobs: Jobs) -> Results:
        """Play every job on the pool; return results in job order. Afterwards
        ``last_run`` holds ``seconds`` (from submission, waiting included), ``chunks``,
        ``requeued``, ``deaths``, ``timeouts`` and ``physics_seconds`` (as
        ``Evaluator.last_run``'s).

        Raises:
            WorkerError: every actor was lost, or a chunk timed out
                ``watchdog.max_attempts`` times.
            RuntimeError: an actor's code raised (its traceback).
        """
        req = self.pool.submit(self.spec, self.sims, self.backend, self.task_options,
                               policy, jobs, self.min_chunk)
        try:
            out = req.result()
        finally:
            self.pool.cancel(req)  # nothing when done; frees the actors if interrupted
            self.last_run = {"seconds": req.seconds, **req.stats}
        return out

    def close(self) -> None:
        """Close the pool if it is this evaluator's own."""
        if self._own:
            self.pool.close()

    def __enter__(self) -> RayEvaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_evaluator(spec: EnvSpec, task_options=None, workers: int = 1,
                   sims_per_worker: int = 64, backend: str = "auto",
                   executor: str = "processes", pool: SharedPool | None = None,
                   address: str | None = None):
    """An ``matpg.evaluate.processes.Evaluator`` (``executor="processes"``) or a
    :class:`RayEvaluator` ("ray": on ``pool``, or on actors of its own on the Ray cluster
    at ``address``)."""
    if executor == "processes":
        return Evaluator(spec, task_options, workers, sims_per_worker, backend)
    if executor == "ray":
        return RayEvaluator(spec, task_options, workers, sims_per_worker, backend,
                            address=address, pool=pool)
    raise ValueError(f"executor must be processes or ray, found {executor!r}")


def check_local_workers(workers: int, key: str = "--workers") -> None:
    """Refuse more local worker processes than this machine's cores (0: one per core), for
    ``executor="processes"``; a Ray cluster counts its own CPUs.

    Raises:
        matpg.config.ConfigError: ``workers`` above the cores, naming ``key``.
    """
    from matpg.config import ConfigError
    from matpg.evaluate.processes import default_workers

    cores = default_workers()
    if workers > cores:
        raise ConfigError(f"{key}: {workers} worker processes on {cores} core(s); give at "
                          f"most {cores} (0: one per core), or --executor ray")


__all__ = [
    "RayEvaluator",
    "Request",
    "SharedPool",
    "check_local_workers",
    "make_evaluator",
]
