"""Studies on one shared pool of actors: several runs at once, each run folder identical to
a local run of its config, through lost and hung actors and an interrupted study (actors
as threads of this process here; ``test_study_ray.py`` has a two-node Ray cluster that
loses a node)."""

from pathlib import Path

import numpy as np
import pytest

from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.envs.batch import EnvSpec
from matpg.evaluate.actors import LocalActors
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.pool import SharedPool
from matpg.evaluate.processes import HANG_ENV, Evaluator, Watchdog, WorkerError
from matpg.evolve.study import default_runs_at_once, run_study
from matpg.evolve.train import Run
from matpg.run_folder import RunFolderError, folder_lock
from tests.helpers import assert_same_run, wait_until

ROOT = Path(__file__).resolve().parents[2]
OBSTACLES = ROOT / "experiments" / "obstacles"
# Two configurations (one mixed task; two single-obstacle tasks) x two seeds, small enough
# for seconds; 4 simulations per chunk so that a generation is many chunks.
STUDY = """
name: {name}
configs: [{obstacles}/smoke_tourn_maple.yaml, {obstacles}/smoke_lexi_matpg.yaml]
obstacles: [[0, 1]]
seeds: [0, 1]
set: {{generations: 3, env.max_steps: 20, graph.n_roots: 8, evaluation.episodes: 1,
      evaluation.sims_per_worker: 4, validation.episodes: 1}}
out: {out}
"""


def study_file(folder: Path, name: str, text: str = STUDY) -> Path:
    """A copy of ``text`` (the tiny study above by default) writing to ``folder/name``."""
    path = folder / f"{name}.yaml"
    path.write_text(text.format(name=name, obstacles=OBSTACLES, out=folder / name))
    return path


@pytest.fixture(scope="module")
def local_runs(tmp_path_factory):
    """The study played locally, one run after the other, in this process: run name ->
    folder."""
    folder = tmp_path_factory.mktemp("local")
    runs = run_study(study_file(folder, "local"), workers=1, progress=False)
    assert len(runs) == 4
    return {p.name: p for p in runs}


class KillingActors(LocalActors):
    """Local actors that are killed as they are handed their ``at``-th chunks (counted from
    1 over the whole pool): a fault on an event, so the kills happen on a fast machine as on
    a slow one."""

    def __init__(self, at: tuple[int, ...]):
        self.at = set(at)
        self.handed = 0
        self.killed: list = []

    def play(self, actor, *args):
        future = super().play(actor, *args)
        self.handed += 1
        if self.handed in self.at:
            self.kill(actor)  # the chunk under way is lost with its actor
            self.killed.append(actor)
        return future


def test_runs_play_at_once_on_the_pool_and_equal_local_runs_through_lost_actors(
        tmp_path, local_runs):
    actors = KillingActors(at=(3, 10))
    with SharedPool(actors, workers=3) as pool:
        folders = run_study(study_file(tmp_path, "pooled"), pool=pool, runs_at_once=4)
        assert len(actors.killed) == 2 and actors.killed[0] is not actors.killed[1]
        assert pool.counts["lost"] == 2 and pool.counts["requeued"] == 2
        assert pool.peak_requests >= 2  # generations of several runs were pending at once
        assert 0.0 < pool.utilization <= 1.0
        # the lost actors were replaced
        assert wait_until(lambda: len(pool.worker_pids) == 3, timeout=30)
    assert sorted(p.name for p in folders) == sorted(local_runs)
    for f in folders:
        assert_same_run(local_runs[f.name], f)


def test_an_interrupted_study_and_a_folder_in_use_stop_it_and_it_resumes_to_the_same_runs(
        tmp_path, local_runs, monkeypatch):
    study = study_file(tmp_path, "resumed")
    generation = Run._generation
    played = []

    def interrupted(self, gen, evaluator):
        row = generation(self, gen, evaluator)
        played.append(self.out.name)
        if len(played) == 4:
            raise KeyboardInterrupt  # as a Ctrl-C between two generations
        return row

    monkeypatch.setattr(Run, "_generation", interrupted)
    with SharedPool(LocalActors(), workers=2) as pool:
        with pytest.raises(KeyboardInterrupt):
            run_study(study, pool=pool, runs_at_once=2, progress=False)
    monkeypatch.setattr(Run, "_generation", generation)
    metrics = [tmp_path / "resumed" / name / "metrics.csv" for name in local_runs]
    assert any(not m.exists() or len(m.read_text().splitlines()) < 4 for m in metrics)
    # Another process uses a run folder: that run fails at once, the others stop after
    # their generation, and the study says so.
    busy = tmp_path / "resumed" / "smoke_lexi_matpg_2obs_s0"
    busy.mkdir(parents=True, exist_ok=True)
    with folder_lock(busy), SharedPool(LocalActors(), workers=2) as pool:
        with pytest.raises(RunFolderError, match="in use by another matpg process"):
            run_study(study, pool=pool, runs_at_once=4, progress=False)
    with SharedPool(LocalActors(), workers=2) as pool:
        folders = run_study(study, pool=pool, progress=False)
    for f in folders:
        assert_same_run(local_runs[f.name], f)


def test_default_runs_at_once():
    assert default_runs_at_once(2, 16) == 2
    assert default_runs_at_once(160, 160) == 20
    assert default_runs_at_once(160, 3) == 3
    assert default_runs_at_once(4, 1) == 1


# ------------------------------------------------------------------------------ the pool
SPEC = EnvSpec("HalfCheetah-v5", {}, max_steps=40)


@pytest.fixture(scope="module")
def agents():
    pop = Population(ProgramParams(n_obs=17, init_max_lines=30),
                     GraphParams(n_actions=6, n_roots=10, team_ratio=0.3))
    pop.initialise(np.random.default_rng(5))
    jobs = Jobs(np.resize(pop.roots(), 40).astype(np.int32),
                np.arange(40, dtype=np.int64) * 7 + 1, np.zeros(40, np.int32),
                np.where(np.arange(40) % 4 == 0, 7, -1).astype(np.int32))
    with Evaluator(SPEC, None, workers=1, sims_per_worker=4) as one:
        reference = one.run(pop.policy(), jobs)
    return pop.policy(), jobs, reference


def _equal(a, b):
    for name in ("returns", "lengths", "captured", "info"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name


def test_pool_requests_of_two_runs_at_once_give_each_its_results(agents):
    policy, jobs, reference = agents
    other = Jobs(jobs.roots[::-1].copy(), jobs.seeds + 1, jobs.tasks, jobs.capture)
    with Evaluator(SPEC, None, workers=1, sims_per_worker=4) as one:
        other_reference = one.run(policy, other)
    with SharedPool(LocalActors(), workers=2) as pool:
        a = pool.submit(SPEC, 4, "auto", None, policy, jobs)
        b = pool.submit(SPEC, 8, "auto", None, policy, other)  # another batch size
        _equal(reference, a.result())
        _equal(other_reference, b.result())
        assert pool.peak_requests == 2
        empty = pool.submit(SPEC, 4, "auto", None, policy, jobs.take(slice(0, 0)))
        assert len(empty.result().returns) == 0


def test_pool_replays_the_chunk_of_a_hung_actor(agents, tmp_path, monkeypatch):
    policy, jobs, reference = agents
    token = tmp_path / "hang"
    monkeypatch.setenv(HANG_ENV, str(token))
    dog = Watchdog(SPEC.max_steps, floor=2.0, factor=1.0, startup=20.0)
    with SharedPool(LocalActors(), workers=2, watchdog=dog) as pool:
        _equal(reference, pool.submit(SPEC, 4, "auto", None, policy, jobs).result())
        token.touch()  # the next actor given jobs removes it and sleeps forever
        req = pool.submit(SPEC, 4, "auto", None, policy, jobs)
        _equal(reference, req.result())
        assert not token.exists()
        assert req.stats["timeouts"] == 1 and req.stats["requeued"] == 1
        assert pool.counts["lost"] == 1 and pool.counts["started"] == 3


def test_pool_forwards_errors_and_fails_runs_once_every_actor_is_lost(agents):
    policy, jobs, reference = agents
    bad = Jobs(jobs.roots.copy(), jobs.seeds, jobs.tasks, jobs.capture)
    bad.roots[-1] = 10**6

    class NoReplacement(LocalActors):
        """Actors that never come back once lost (a cluster without free CPUs)."""

        started = 0

        def ready(self, actor):
            self.started += 1
            future = super().ready(actor)
            if self.started > 2:
                actor.kill()
            return future

    with SharedPool(NoReplacement(), workers=2) as pool:
        with pytest.raises(RuntimeError, match="vertex ids"):
            pool.submit(SPEC, 4, "auto", None, policy, bad).result()
        _equal(reference, pool.submit(SPEC, 4, "auto", None, policy, jobs).result())
        for slot in list(pool._up.values()):
            pool.actors.kill(slot.handle)
        with pytest.raises(WorkerError, match="every evaluation actor was lost"):
            pool.submit(SPEC, 4, "auto", None, policy, jobs).result()
        assert pool.counts["dropped"] == 2
    with pytest.raises(WorkerError, match="closed"):
        pool.submit(SPEC, 4, "auto", None, policy, jobs)
