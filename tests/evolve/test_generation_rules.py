"""The schedule of a run (checkpoints, validations, stops, resumes, extensions) and the jobs of
a generation, with the physics replaced by a fast stand-in evaluator."""

import numpy as np
import pandas as pd
import pytest

from matpg import rng as streams
from matpg.config import load_config
from matpg.evaluate.jobs import Results
from matpg.evolve import train as train_module
from matpg.evolve.train import TIMING_COLUMNS, Run, train
from matpg.run_folder import read_checkpoint
from tests.helpers import assert_same_arrays, assert_same_run


class StandIn:
    """An evaluator without physics: a job's return is its agent's first action on an
    observation made from its seed and task (so equal behaviours score alike, and
    selection has something to select), its length 5 steps."""

    last_run: dict = {}

    def __init__(self, n_obs=17):
        self.n_obs = n_obs
        self.calls = 0

    def run(self, policy, jobs):
        self.calls += 1
        n = len(jobs)
        k = np.arange(self.n_obs)
        obs = np.sin(np.outer(jobs.seeds % 1000, k + 1) * 0.01 + jobs.tasks[:, None])
        acts = policy.act(jobs.roots, obs) if n else np.zeros((0, 1))
        returns = np.where(np.isfinite(acts[:, 0]), acts[:, 0], 0.0) if n else np.zeros(0)
        lengths = np.full(n, 5, np.int32)
        captured = np.full((n, self.n_obs), np.nan)
        captured[jobs.capture >= 0] = obs[jobs.capture >= 0]
        return Results(returns, lengths, captured, np.zeros(n, np.int32),
                       lengths.astype(np.int64))

    def close(self):
        pass


@pytest.fixture
def stand_in(monkeypatch):
    """The evaluators the runs make, each a :class:`StandIn`."""
    made = []

    def make(*args, **kwargs):
        made.append(StandIn())
        return made[-1]

    monkeypatch.setattr(train_module, "make_evaluator", make)
    return made


def _cfg(tiny, **sets):
    return load_config(tiny, {"generations": 5, **sets})


@pytest.mark.parametrize("every", [1, 3, 5])
def test_a_checkpoint_is_written_after_every_kth_generation_and_the_last(
        tiny, tmp_path, stand_in, monkeypatch, every):
    written = []
    real = train_module.write_checkpoint
    monkeypatch.setattr(train_module, "write_checkpoint",
                        lambda path, arrays: (written.append(int(arrays["generation"])),
                                              real(path, arrays)))
    train(_cfg(tiny, checkpoint_every=every, generations=4), tmp_path / "run", progress=False)
    assert written == [g for g in range(4) if (g + 1) % every == 0 or g == 3]
    assert int(read_checkpoint(tmp_path / "run" / "checkpoint.npz")["generation"]) == 3


@pytest.mark.parametrize("every", [1, 3])
def test_validation_and_champion_at_every_vth_generation_from_0_and_at_the_last(
        tiny, tmp_path, stand_in, monkeypatch, every):
    saved = []
    real = train_module.save_champion
    monkeypatch.setattr(train_module, "save_champion",
                        lambda path, pop, root, cfg, gen, *a: (saved.append(gen),
                                                               real(path, pop, root, cfg, gen,
                                                                    *a)))
    train(_cfg(tiny, **{"validation.every": every}), tmp_path / "run", progress=False)
    want = [g for g in range(5) if g % every == 0 or g == 4]
    assert saved == want
    m = pd.read_csv(tmp_path / "run" / "metrics.csv")
    assert m["generation"].tolist() == [0, 1, 2, 3, 4]
    assert m.index[m["valid_main"].notna()].tolist() == want
    assert sorted(p.name for p in (tmp_path / "run" / "scores").iterdir()) == [
        f"gen_{g:05d}.npy" for g in range(5)]


def test_a_run_stopped_after_any_generation_resumes_to_the_uninterrupted_run(
        tiny, tmp_path, stand_in):
    """Checkpoints every 2 generations: a stop after generation 2 resumes from an older
    checkpoint and plays the generation after it again."""
    cfg = _cfg(tiny, checkpoint_every=2)
    train(cfg, tmp_path / "full", progress=False)
    for stop in (2, 3, 4):
        part = tmp_path / f"part{stop}"
        train(cfg, part, progress=False, stop_after=stop)
        assert len(pd.read_csv(part / "metrics.csv")) == stop
        held = int(read_checkpoint(part / "checkpoint.npz")["generation"])
        assert held == (stop // 2) * 2 - 1
        train(cfg, part, progress=False, stop_after=1)  # one more, then the rest
        assert len(pd.read_csv(part / "metrics.csv")) == held + 2
        train(cfg, part, progress=False)
        assert_same_run(tmp_path / "full", part)


def test_a_run_stopped_before_its_first_checkpoint_resumes(tiny, tmp_path, stand_in):
    """The module promise (a run interrupted at any moment resumes with the same command)
    with ``checkpoint_every: 2`` and a stop after generation 0: no checkpoint was due, so
    the run starts over, to the same results (the dry run says so)."""
    cfg = _cfg(tiny, checkpoint_every=2)
    train(cfg, tmp_path / "full", progress=False)
    train(cfg, tmp_path / "part", progress=False, stop_after=1)
    assert not (tmp_path / "part" / "checkpoint.npz").exists()
    from matpg.evolve.study import StudyRun, run_state

    said = run_state(StudyRun(cfg, tmp_path / "part"))
    assert said == "new: stopped before its first checkpoint (generations 0..0 are played again)"
    train(cfg, tmp_path / "part", progress=False)
    assert_same_run(tmp_path / "full", tmp_path / "part")


def test_extending_a_finished_run_equals_the_longer_run_but_its_old_last_validation(
        tiny, tmp_path, stand_in):
    sets = {"validation.every": 3, "checkpoint_every": 2}
    train(load_config(tiny, {**sets, "generations": 5}), tmp_path / "long", progress=False)
    ext = tmp_path / "ext"
    train(load_config(tiny, {**sets, "generations": 3}), ext, progress=False)
    assert int(read_checkpoint(ext / "checkpoint.npz")["generation"]) == 2  # the last one
    train(load_config(tiny, {**sets, "generations": 5}), ext, progress=False)
    a, b = pd.read_csv(tmp_path / "long" / "metrics.csv"), pd.read_csv(ext / "metrics.csv")
    assert pd.isna(a.loc[2, "valid_main"]) and not pd.isna(b.loc[2, "valid_main"])
    b.loc[2, ["valid_main", "valid_sections_main"]] = np.nan
    drop = list(TIMING_COLUMNS)
    pd.testing.assert_frame_equal(a.drop(columns=drop), b.drop(columns=drop))
    for name in ("checkpoint.npz", "champion.npz"):
        assert_same_arrays(tmp_path / "long" / name, ext / name)
    assert (ext / "config.yaml").read_text() == (tmp_path / "long" / "config.yaml").read_text()


class Observer:
    def __init__(self, fail_at=None):
        self.events, self.fail_at = [], fail_at

    def start(self, run, first):
        self.events.append(("start", first))

    def generation(self, run, row):
        rows = len(pd.read_csv(run.out / "metrics.csv"))
        ckpt = int(read_checkpoint(run.out / "checkpoint.npz")["generation"])
        self.events.append(("generation", row["generation"], rows, ckpt))
        if row["generation"] == self.fail_at:
            raise RuntimeError("observer stops the run")


def test_the_observer_is_told_the_start_and_each_generation_once_its_files_are_written(
        tiny, tmp_path, stand_in):
    cfg = _cfg(tiny, generations=3)
    out = tmp_path / "run"
    first = Observer(fail_at=1)
    with pytest.raises(RuntimeError, match="observer stops"):
        Run(cfg, out).run(progress=False, observer=first)
    assert first.events == [("start", 0), ("generation", 0, 1, 0), ("generation", 1, 2, 1)]
    second = Observer()
    Run(cfg, out).run(progress=False, observer=second)  # resumes after generation 1
    assert second.events == [("start", 2), ("generation", 2, 3, 2)]
    train(cfg, tmp_path / "full", progress=False)
    assert_same_run(tmp_path / "full", out)
    n_evaluators = len(stand_in)
    third = Observer()
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    Run(cfg, out).run(progress=False, observer=third)  # finished: told, nothing started
    assert third.events == [("start", 3)]
    assert len(stand_in) == n_evaluators
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()} == before


def test_stop_after_counts_generations_from_where_the_run_starts(tiny, tmp_path, stand_in):
    cfg = _cfg(tiny)
    out = tmp_path / "run"
    for stop, rows in [(2, 2), (2, 4), (9, 5), (1, 5)]:
        train(cfg, out, progress=False, stop_after=stop)
        assert len(pd.read_csv(out / "metrics.csv")) == rows


# ------------------------------------------------------------------------------ the jobs
def test_jobs_capture_at_archive_size_distinct_jobs_drawn_from_the_archive_stream(tiny,
                                                                               tmp_path):
    """``archive_size`` distinct jobs (sorted) capture, at steps drawn after them in
    [0, max_steps), from the generator given; fewer jobs than that: every job."""
    cfg = load_config(tiny, {"graph.archive_size": 7, "env.max_steps": 30})
    run = Run(cfg, tmp_path / "run")
    seeds = np.array([[11, 12, 13], [21, 22, 23]])
    roots = np.array([4, 9, 2])
    jobs = run._jobs(roots, seeds, streams.generator(3, "archive", 5))
    assert jobs.roots.tolist() == [4] * 6 + [9] * 6 + [2] * 6
    assert jobs.seeds.tolist() == [11, 12, 13, 21, 22, 23] * 3
    assert jobs.tasks.tolist() == [0, 0, 0, 1, 1, 1] * 3
    rng = streams.generator(3, "archive", 5)
    chosen = np.sort(rng.choice(18, size=7, replace=False))
    steps = rng.integers(0, 30, size=7)
    want = np.full(18, -1)
    want[chosen] = steps
    assert jobs.capture.tolist() == want.tolist()
    assert jobs.capture.dtype == np.int32 and jobs.seeds.dtype == np.int64
    few = run._jobs(np.array([4]), seeds[:1, :2], streams.generator(3, "archive", 5))
    assert (few.capture >= 0).all() and (few.capture < 30).all()
    assert (run._jobs(roots, seeds).capture == -1).all()  # no generator: no capture


def test_validation_plays_each_case_on_its_own_seeds_for_every_candidate(tmp_path,
                                                                        monkeypatch):
    """Case c's jobs: every candidate (root-major) on the case's validation seeds
    (generation 0's, row c), task index after the training tasks."""
    from pathlib import Path

    smoke = Path(__file__).resolve().parents[2] / "experiments/obstacles/smoke_lexi_matpg.yaml"
    cfg = load_config(smoke, {"env.obstacles": [0, 1], "validation.episodes": 2})
    run = Run(cfg, tmp_path / "run")
    seen = []

    def play(evaluator, policy, jobs):
        seen.append(jobs)
        n = len(jobs)
        return Results(jobs.roots * 1.0 + jobs.tasks, np.ones(n, np.int32),
                       np.full((n, 19), np.nan), np.zeros(n, np.int32)), {}

    monkeypatch.setattr(run, "_play", play)
    candidates = np.array([3, 8, 5])
    row, best = run._validate(None, None, candidates)
    (jobs,) = seen
    seeds = streams.episode_seeds(cfg.seed, "validation", 0, 3, 2)
    assert jobs.roots.tolist() == [3, 3, 8, 8, 5, 5] * 3
    assert jobs.seeds.tolist() == [s for c in range(3) for _ in candidates
                                   for s in seeds[c]]
    assert jobs.tasks.tolist() == [2] * 6 + [3] * 6 + [4] * 6  # after wall, down
    assert (jobs.capture == -1).all()
    assert best == {"wall": 8, "down": 8, "mixed": 8}
    assert row["valid_wall"] == 10.0 and row["valid_mixed"] == 12.0
