"""Multi-task training on the obstacle benchmark: tasks, validation cases, studies."""

from pathlib import Path

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from matpg.cli import app
from matpg.config import load_config
from matpg.evolve.study import load_study
from matpg.evolve.train import TIMING_COLUMNS, Run, make_tasks

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "obstacles" / "smoke_lexi_matpg.yaml"


def test_lexicase_matpg_smoke_run_on_two_obstacles(tmp_path):
    out = tmp_path / "run"
    result = CliRunner().invoke(app, ["train", str(SMOKE), "--out", str(out), "--no-progress",
                                      "--set", "env.obstacles=[0, 1]"])
    assert result.exit_code == 0, result.output
    df = pd.read_csv(out / "metrics.csv")
    for col in ("train_max_wall", "train_max_down", "valid_wall", "valid_down", "valid_mixed",
                "valid_sections_mixed"):
        assert col in df, col
    assert df["valid_mixed"].notna().sum() == 2  # generations 0 and 2
    assert (df["n_team_roots"] == 5).all()  # floor(0.33333 * 18)
    assert (df["n_roots"] >= 17).all()  # 5 + floor(18 * (1 - 0.33333)) after generation 0
    scores = np.load(out / "scores" / "gen_00002.npy")
    assert scores.shape[1] == 2
    assert sorted(p.name for p in (out / "champions").iterdir()) == [
        "down.npz", "mixed.npz", "wall.npz"]
    tasks = pd.read_csv(out / "task_scores.csv")
    assert set(tasks["task"]) == {"wall", "down"}


def test_obstacle_runs_are_identical_on_two_workers(tmp_path):
    # Through the library: the CLI refuses more workers than the cores this test may use.
    from matpg.evolve.train import train

    cfg = load_config(SMOKE, {"env.obstacles": [0, 1], "generations": 2,
                              "validation.every": 1})
    for workers in (1, 2):
        train(cfg, tmp_path / str(workers), workers=workers, progress=False)
    a = pd.read_csv(tmp_path / "1" / "metrics.csv").drop(columns=list(TIMING_COLUMNS))
    b = pd.read_csv(tmp_path / "2" / "metrics.csv").drop(columns=list(TIMING_COLUMNS))
    pd.testing.assert_frame_equal(a, b)


def test_tasks_and_cases_follow_the_selection_method():
    lexi = load_config(SMOKE, {"env.obstacles": [0, 1, 4]})
    tasks, cases = make_tasks(lexi)
    assert [t.name for t in tasks] == ["wall", "down", "maze"]
    assert [c.name for c in cases] == ["wall", "down", "maze", "mixed"]
    assert tasks[2].options == {"obstacles": [4]}
    one = load_config(SMOKE, {"env.obstacles": [3]})
    tasks, cases = make_tasks(one)
    assert [t.name for t in tasks] == ["stairs"] and [c.name for c in cases] == ["stairs"]
    tourn = load_config(SMOKE, {"env.obstacles": [0, 1], "selection.method": "tournament"})
    tasks, _ = make_tasks(tourn)
    assert [t.name for t in tasks] == ["mixed"] and tasks[0].options == {"obstacles": [0, 1]}


def test_paper_grid_has_every_configuration():
    _, runs, _ = load_study(ROOT / "experiments" / "ablations" / "paper_grid.yaml")
    assert len(runs) == 4 * 4 * 10
    keys = {(r.config.graph.algorithm, r.config.selection.method, len(r.config.env.obstacles))
            for r in runs}
    assert len(keys) == 16
    matpg = [r.config for r in runs if r.config.graph.algorithm == "matpg"]
    assert {c.graph.n_roots for c in matpg} == {1500}
    assert {c.generations for c in matpg} == {2000}
    subsets = {tuple(r.config.env.obstacles) for r in runs}
    assert subsets == {(0, 1), (0, 1, 4), (0, 1, 4, 2), (0, 1, 4, 2, 3)}


def test_jobs_are_root_major_then_task_then_episode(tmp_path):
    """Each job plays its task's seeds: the order episode_cases and the per-task sums read
    (root-major, then task, then episode)."""
    run = Run(load_config(SMOKE, {"env.obstacles": [0, 1]}), tmp_path / "run")
    seeds = np.array([[11, 12, 13], [21, 22, 23]])  # task x episode
    jobs = run._jobs(np.array([5, 7]), seeds)
    np.testing.assert_array_equal(jobs.roots, [5] * 6 + [7] * 6)
    np.testing.assert_array_equal(jobs.tasks, [0, 0, 0, 1, 1, 1] * 2)
    np.testing.assert_array_equal(jobs.seeds, [11, 12, 13, 21, 22, 23] * 2)


def test_validation_reports_the_sections_of_the_best_scoring_root(tmp_path, monkeypatch):
    """Each case's row holds the mean return and the mean sections passed of one root, its
    best by mean return (the champion saved for it): here root 8 scores best on every case
    while root 3 passes more sections, so the sections are root 8's (1 and 2: 1.5)."""
    from matpg.evaluate.jobs import Results

    cfg = load_config(SMOKE, {"env.obstacles": [0, 1], "validation.episodes": 2})
    run = Run(cfg, tmp_path / "run")

    def play(evaluator, policy, jobs):
        n = len(jobs)
        best = jobs.roots == 8
        returns = np.where(best, 100.0, 10.0)
        sections = np.where(best, np.tile([1, 2], n // 2), 4).astype(np.int32)
        return Results(returns, np.ones(n, np.int32), np.full((n, 19), np.nan), sections), {}

    monkeypatch.setattr(run, "_play", play)
    row, best = run._validate(None, None, np.array([3, 8]))
    assert best == {"wall": 8, "down": 8, "mixed": 8}
    for case in ("wall", "down", "mixed"):
        assert (row[f"valid_{case}"], row[f"valid_sections_{case}"]) == (100.0, 1.5)


def test_champion_npz_is_the_best_root_on_mixed_episodes(tmp_path, monkeypatch):
    """champion.npz is the mixed case's champion (the last case), not another case's: the
    validation is made to name three different best roots."""
    from matpg.evolve.train import train
    from tests.helpers import assert_same_arrays, npz_arrays

    validate = Run._validate

    def three_bests(self, evaluator, policy, left):
        row, _ = validate(self, evaluator, policy, left)
        wall, down, mixed = sorted(int(r) for r in left)[:3]
        return row, {"wall": wall, "down": down, "mixed": mixed}

    monkeypatch.setattr(Run, "_validate", three_bests)
    out = tmp_path / "run"
    cfg = load_config(SMOKE, {"env.obstacles": [0, 1], "generations": 1,
                              "selection.survivor_fraction": 0.3})  # 3 roots left at least
    train(cfg, out, progress=False)
    assert_same_arrays(out / "champion.npz", out / "champions" / "mixed.npz")
    for other in ("wall", "down"):
        a, b = npz_arrays(out / "champion.npz"), npz_arrays(out / "champions" / f"{other}.npz")
        assert any(not np.array_equal(a[k], b[k]) for k in a), other
