"""Lexicase without task labels (``selection.cases: episodes``): the roots train on the
mixed task and each episode of the generation, which every root plays, is a case."""

from pathlib import Path

import numpy as np
import pytest

from matpg import rng as streams
from matpg.config import ConfigError, load_config
from matpg.core.population import Population, build_params
from matpg.envs.batch import env_spec, make_batch_env
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from matpg.evolve import train as train_module
from matpg.evolve.train import Run, episode_cases, make_tasks, select

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "obstacles" / "smoke_lexi_matpg.yaml"


def _config(**sets):
    return load_config(SMOKE, {"env.obstacles": [0, 1], "graph.n_roots": 12,
                               "env.max_steps": 30, "evaluation.episodes": 2, **sets})


def test_episode_cases_train_on_the_mixed_task_and_need_lexicase():
    cfg = _config(**{"selection.cases": "episodes"})
    tasks, cases = make_tasks(cfg)
    assert [t.name for t in tasks] == ["mixed"]
    assert [c.name for c in cases] == ["wall", "down", "mixed"]  # validation unchanged
    assert [t.name for t in make_tasks(_config())[0]] == ["wall", "down"]
    with pytest.raises(ConfigError, match="selection.cases"):
        _config(**{"selection.method": "tournament", "selection.cases": "episodes"})


def test_one_episode_per_task_gives_exactly_the_task_cases_selection():
    """With one episode per task (each episode one obstacle), the episode cases are the
    task cases, and lexicase keeps the same roots from the same draws."""
    cfg = _config(**{"evaluation.episodes": 1})
    pp, gp = build_params(cfg, 19, 6)
    pop = Population(pp, gp, n_tasks=2)
    pop.initialise(np.random.default_rng(3))
    roots = pop.roots()
    returns = np.random.default_rng(4).normal(100, 30, size=(len(roots), 2, 1))
    task_scores = returns.mean(axis=2)
    cases = episode_cases(returns.ravel(), len(roots))
    assert np.array_equal(cases, task_scores)
    a = select(cfg, pop, roots, task_scores, np.random.default_rng(5))
    b = select(cfg, pop, roots, cases, np.random.default_rng(5))
    assert np.array_equal(a.survivors, b.survivors) and np.array_equal(a.removed, b.removed)
    assert a.survivors.size > 0


def test_the_cases_are_the_returns_in_job_order_and_no_label():
    """``episode_cases`` takes the returns alone (root-major, as the jobs are laid out): no
    task label can enter; the training tasks hold one mixed task whose sections the roots
    are never told the names of."""
    n_roots, n_ep = 5, 4
    returns = np.arange(n_roots * n_ep, dtype=np.float64)
    cases = episode_cases(returns, n_roots)
    assert cases.shape == (n_roots, n_ep) and cases.dtype == np.float64
    assert cases[2].tolist() == [8.0, 9.0, 10.0, 11.0]
    tasks, _ = make_tasks(_config(**{"selection.cases": "episodes"}))
    assert len(tasks) == 1 and tasks[0].options == {"obstacles": [0, 1]}


def test_a_generation_selects_on_every_roots_return_on_the_same_episodes(tmp_path,
                                                                          monkeypatch):
    """One generation: the case matrix handed to selection holds, for every root, its
    return on each of the generation's mixed episodes, replayed here one root at a time."""
    cfg = _config(**{"selection.cases": "episodes", "generations": 1})
    seen = {}
    real = train_module.select

    def spy(cfg_, pop, roots, scores, rng):
        seen["roots"], seen["cases"] = roots.copy(), scores.copy()
        seen["policy"] = pop.policy()
        return real(cfg_, pop, roots, scores, rng)

    monkeypatch.setattr(train_module, "select", spy)
    run = Run(cfg, tmp_path / "run", workers=1)
    run.run(progress=False)
    roots, cases = seen["roots"], seen["cases"]
    assert cases.shape == (len(roots), 2)
    seeds = streams.episode_seeds(cfg.seed, "evaluation", 0, 1, 2)[0]
    env = make_batch_env(env_spec(cfg), 2)
    for i in (0, len(roots) // 2, len(roots) - 1):
        jobs = Jobs(np.full(2, roots[i], np.int32), seeds.astype(np.int64),
                    np.zeros(2, np.int32), np.full(2, -1, np.int32))
        alone = rollout(env, seen["policy"], jobs, [{"obstacles": [0, 1]}])
        assert cases[i].tolist() == alone.returns.tolist()
