"""Each column of metrics.csv against what it counts: the saved scores, the checkpoint of the
generation before, the episode budget, and the mutation counters' own arithmetic."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from matpg.config import load_config
from matpg.core.population import Population, build_params
from matpg.envs.batch import env_sizes, env_spec
from matpg.evolve.train import train
from matpg.kernels.constants import TEAM_VERTEX
from matpg.run_folder import read_checkpoint

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "obstacles" / "smoke_lexi_matpg.yaml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A two-task lexicase MATPG run trained one generation, its checkpoint kept, then
    extended to three: ``(folder, config, the population after generation 0)``. Each root is
    evaluated once (``max_evaluations: 1``), so survivors are not played again."""
    out = tmp_path_factory.mktemp("metrics") / "run"
    sets = {"env.obstacles": [0, 1], "validation.every": 1, "evaluation.max_evaluations": 1}
    train(load_config(SMOKE, {**sets, "generations": 1}), out, progress=False)
    cfg = load_config(SMOKE, {**sets, "generations": 3})
    pp, gp = build_params(cfg, *env_sizes(env_spec(cfg)))
    after_0 = Population.from_arrays(read_checkpoint(out / "checkpoint.npz"), pp, gp)
    train(cfg, out, progress=False)
    return out, cfg, after_0


def test_training_scores_are_those_of_the_saved_score_files(run):
    out, cfg, _ = run
    df = pd.read_csv(out / "metrics.csv")
    assert list(df["generation"]) == [0, 1, 2]
    for row in df.itertuples():
        scores = np.load(out / "scores" / f"gen_{row.generation:05d}.npy")
        aggregate = scores.mean(axis=1)
        assert row.n_roots == len(scores)
        assert (row.train_min, row.train_mean, row.train_max) == (
            aggregate.min(), aggregate.mean(), aggregate.max())
        assert (row.train_max_wall, row.train_max_down) == (scores[:, 0].max(),
                                                            scores[:, 1].max())
        assert row.train_max_wall != row.train_max_down  # the two columns are not one


def test_a_generations_size_columns_are_the_population_it_starts_from(run):
    """Generation 1 evaluates the population that generation 0's checkpoint holds."""
    out, _, after_0 = run
    row = pd.read_csv(out / "metrics.csv").iloc[1]
    roots = after_0.roots()
    assert row["n_roots"] == len(roots)
    assert row["n_team_roots"] == int((after_0.root_kinds(roots) == TEAM_VERTEX).sum()) > 0
    assert row["n_vertices"] == after_0.graph.n_vertices
    assert row["n_programs"] == after_0.programs.n_programs
    assert row["n_evaluated"] == int((after_0.score_count[roots] == 0).sum()) < len(roots)


def test_episode_counts_follow_the_budget(run):
    out, cfg, _ = run
    for row in pd.read_csv(out / "metrics.csv").itertuples():
        assert 0 < row.n_evaluated <= row.n_roots
        # lexicase: every evaluated root plays each task's episodes
        assert row.n_episodes == row.n_evaluated * 2 * cfg.evaluation.episodes
        assert row.n_episodes <= row.env_steps <= row.n_episodes * cfg.env.max_steps
        assert 0 < row.n_played <= row.n_episodes
        assert 0 < row.sim_steps <= row.env_steps


def test_mutation_counters_add_up(run):
    """Each mutated program takes rounds until one is unique (its rejected rounds + 1), or
    ``archive_max_retries`` rejected rounds when the cap ends it."""
    out, _, after_0 = run
    cap = after_0.gp.archive_max_retries
    for row in pd.read_csv(out / "metrics.csv").itertuples():
        assert row.mutated_programs > 0
        assert 0 <= row.archive_cap_hits <= row.mutated_programs
        assert row.mutation_rounds == (row.mutated_programs - row.archive_cap_hits
                                       + row.archive_rejections)
        assert row.archive_rejections >= row.archive_cap_hits * cap
