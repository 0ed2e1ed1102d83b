"""Evaluation workers: a killed worker's episodes are replayed elsewhere; same results."""

import os
import signal
from dataclasses import dataclass, field

import numpy as np
import pytest

from matpg.engine import Jobs
from matpg.evaluate import Evaluator, WorkerError, _Chunks
from matpg.population import GraphParams, Population
from matpg.program import ProgramParams
from matpg.tasks import EnvSpec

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
    return KillingJobs(jobs.roots, jobs.seeds, jobs.tasks, jobs.capture, evaluator, **kw)


def _equal(a, b):
    assert np.array_equal(a.returns, b.returns)
    assert np.array_equal(a.lengths, b.lengths)
    assert np.array_equal(a.captured, b.captured, equal_nan=True)
    assert np.array_equal(a.info, b.info)


def test_chunks_cover_every_job_once():
    for n, w, s in [(3000, 2, 64), (100, 2, 64), (7, 3, 8), (1, 4, 16)]:
        c = _Chunks(n, w, s)
        ranges = []
        while c:
            ranges.append(c.take())
        assert ranges[0][0] == 0 and ranges[-1][1] == n
        assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:], strict=False))
        assert all(b > a for a, b in ranges)
    c = _Chunks(10, 2, 4)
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


def test_ray_executor_gives_identical_results(agents):
    ray = pytest.importorskip("ray")
    from matpg.evaluate import RayEvaluator

    policy, roots = agents
    jobs = _jobs(roots)
    with Evaluator(SPEC, None, workers=1, sims_per_worker=4) as one:
        ref = one.run(policy, jobs)
    started = not ray.is_initialized()
    try:
        with RayEvaluator(SPEC, None, workers=2, sims_per_worker=4) as rev:
            _equal(ref, rev.run(policy, jobs))
            killing = _killing(jobs, rev)
            _equal(ref, rev.run(policy, killing))
            assert len(killing.calls) > 3
    finally:
        if started:
            ray.shutdown()
