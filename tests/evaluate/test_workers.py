"""Evaluation workers: a killed or hung worker's episodes are replayed elsewhere; same
results."""

import os
import signal
from dataclasses import dataclass, field

import numpy as np
import pytest

from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.envs.batch import EnvSpec
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.processes import HANG_ENV, Chunks, Evaluator, Watchdog, WorkerError
from tests.helpers import wait_until

SPEC = EnvSpec("HalfCheetah-v5", {}, max_steps=40)


@pytest.fixture(scope="module")
def agents():
    pop = Population(ProgramParams(n_obs=17, init_max_lines=30),
                     GraphParams(n_actions=6, n_roots=10, team_ratio=0.3))
    pop.initialise(np.random.default_rng(5))
    return pop.policy(), pop.roots().astype(np.int32)


def _jobs(roots, n=40):
    r = np.resize(roots, n).astype(np.int32)
    capture = np.where(np.arange(n) % 4 == 0, 7, -1).astype(np.int32)
    return Jobs(r, np.arange(n, dtype=np.int64) * 7 + 1, np.zeros(n, np.int32), capture)


@dataclass(frozen=True)
class KillingJobs(Jobs):
    """Jobs that SIGKILL workers when the ``at``-th chunk is handed out (mid-run: the
    first chunks are out and at least one result came back)."""

    evaluator: object = None
    at: int = 3
    kill_all: bool = False
    calls: list = field(default_factory=list)

    def take(self, index) -> Jobs:
        self.calls.append(index)
        if len(self.calls) == self.at:
            pids = self.evaluator.worker_pids
            for pid in pids if self.kill_all else pids[-1:]:
                os.kill(pid, signal.SIGKILL)
        return super().take(index)


def _killing(jobs, evaluator, **kw):
    return KillingJobs(jobs.roots, jobs.seeds, jobs.tasks, jobs.capture, evaluator=evaluator,
                       **kw)


def _equal(a, b):
    assert np.array_equal(a.returns, b.returns)
    assert np.array_equal(a.lengths, b.lengths)
    assert np.array_equal(a.captured, b.captured, equal_nan=True)
    assert np.array_equal(a.info, b.info)


def test_chunks_cover_every_job_once():
    for n, w, s in [(3000, 2, 64), (100, 2, 64), (7, 3, 8), (1, 4, 16)]:
        c = Chunks(n, w, s)
        ranges = []
        while c:
            ranges.append(c.take())
        assert ranges[0][0] == 0 and ranges[-1][1] == n
        assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:], strict=False))
        assert all(b > a for a, b in ranges)
    c = Chunks(10, 2, 4)
    first = c.take()
    c.put_back(first)
    assert c.take() == first


def test_killed_worker_gives_identical_results_and_is_replaced(agents):
    policy, roots = agents
    jobs = _jobs(roots)
    with Evaluator(SPEC, None, workers=1, sims_per_worker=4) as one:
        ref = one.run(policy, jobs)
    with Evaluator(SPEC, None, workers=2, sims_per_worker=4) as two:
        killing = _killing(jobs, two)
        _equal(ref, two.run(policy, killing))
        assert len(killing.calls) > 3  # the run went on after the kill
        assert len(two.worker_pids) == 1
        _equal(ref, two.run(policy, jobs))  # the dead worker was replaced
        assert len(two.worker_pids) == 2


def test_every_worker_killed_raises_worker_error_and_errors_are_forwarded(agents):
    policy, roots = agents
    jobs = _jobs(roots)
    with Evaluator(SPEC, None, workers=2, sims_per_worker=4) as two:
        ref = two.run(policy, jobs)
        with pytest.raises(WorkerError, match="every evaluation worker died"):
            two.run(policy, _killing(jobs, two, kill_all=True))
        _equal(ref, two.run(policy, jobs))  # fresh workers for the next generation
        bad = Jobs(jobs.roots.copy(), jobs.seeds, jobs.tasks, jobs.capture)
        bad.roots[-1] = 10**6
        with pytest.raises(RuntimeError, match="vertex ids"):
            two.run(policy, bad)
        _equal(ref, two.run(policy, jobs))  # late results of the failed run are dropped


def test_watchdog_allowance_grows_with_steps_and_timeouts_and_gives_up():
    dog = Watchdog(max_steps=1000, floor=10.0, factor=10.0, max_attempts=3)
    assert dog.rate == Watchdog.assumed_rate
    dog.record(steps=40_000, seconds=2.0)  # 20,000 steps/s
    assert dog.allowance(1) == 10.0  # 0.05 s expected: the floor
    assert dog.allowance(100) == 50.0  # 5 s expected, times 10
    assert dog.allowance(100, timeouts=2) == 200.0  # doubled per earlier timeout
    dog.give_up((0, 100), 2, "workers")  # two timeouts: tried again
    with pytest.raises(WorkerError, match="episodes 0..99 timed out 3 times"):
        dog.give_up((0, 100), 3, "workers")


def test_hung_worker_is_replaced_and_results_are_identical(agents, tmp_path, monkeypatch):
    policy, roots = agents
    jobs = _jobs(roots)
    with Evaluator(SPEC, None, workers=1, sims_per_worker=4) as one:
        ref = one.run(policy, jobs)
    token = tmp_path / "hang"
    monkeypatch.setenv(HANG_ENV, str(token))  # inherited by the workers
    with Evaluator(SPEC, None, workers=2, sims_per_worker=4) as two:
        _equal(ref, two.run(policy, jobs))  # no token yet: measures the rate
        before = set(two.worker_pids)
        two.watchdog.floor, two.watchdog.factor = 3.0, 1.0  # a short test
        token.touch()  # the next worker given jobs removes it and sleeps forever
        _equal(ref, two.run(policy, jobs))
        assert not token.exists()
        assert two.last_run["timeouts"] >= 1 and two.last_run["requeued"] >= 1
        after = set(two.worker_pids)
        assert len(after) == 2 and len(after & before) == 1  # the hung one was replaced
        _equal(ref, two.run(policy, jobs))


def test_ray_executor_gives_identical_results_when_actors_die_or_hang(agents, tmp_path,
                                                                       monkeypatch):
    ray = pytest.importorskip("ray")
    from matpg.evaluate.pool import RayEvaluator

    policy, roots = agents
    jobs = _jobs(roots)
    with Evaluator(SPEC, None, workers=1, sims_per_worker=4) as one:
        ref = one.run(policy, jobs)
    token = tmp_path / "hang"
    monkeypatch.setenv(HANG_ENV, str(token))  # inherited by a local Ray started here
    started = not ray.is_initialized()
    try:
        with RayEvaluator(SPEC, None, workers=2, sims_per_worker=4) as rev:
            _equal(ref, rev.run(policy, jobs))
            killing = _killing(jobs, rev)
            _equal(ref, rev.run(policy, killing))
            assert len(killing.calls) > 3
            if started:  # the hook reaches actors only of a Ray started with it
                rev.watchdog.floor, rev.watchdog.factor = 3.0, 1.0
                token.touch()
                _equal(ref, rev.run(policy, jobs))
                assert not token.exists()
                _equal(ref, rev.run(policy, jobs))
                # the killed actor is replaced at once, up soon
                wait_until(lambda: len(rev.worker_pids) >= 2, timeout=120)
                assert len(rev.worker_pids) == 2
    finally:
        if started:
            ray.shutdown()
