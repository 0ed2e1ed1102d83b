"""Error paths of selection, studies and training that no other test reaches."""

from pathlib import Path

import numpy as np
import pytest

from matpg.config import ConfigError, dump_config, load_config
from matpg.evolve.selection import epsilon_lexicase, parents_for_offspring
from matpg.evolve.study import load_study
from matpg.evolve.train import Run, train
from matpg.run_folder import RunFolderError, read_checkpoint, write_checkpoint

ROOT = Path(__file__).resolve().parents[2]
OBSTACLE_CONFIG = ROOT / "experiments" / "obstacles" / "smoke_tourn_maple.yaml"

# --------------------------------------------------------------------------- selection.py


@pytest.mark.parametrize("n", [-1, -5])
def test_parents_for_offspring_refuses_a_negative_count(rng, n):
    with pytest.raises(ValueError, match=f"n_offspring must be >= 0, found {n}"):
        parents_for_offspring(np.array([0]), np.array([1]), n, rng)


def test_parents_for_offspring_of_zero_offspring_is_empty(rng):
    assert parents_for_offspring(np.array([0]), np.array([1]), 0, rng).shape == (0,)
    assert parents_for_offspring(np.array([], int), np.array([], int), 0, rng).shape == (0,)
    assert set(parents_for_offspring(np.array([0]), np.array([1]), 5, rng)) <= {0, 1}


def test_lexicase_needs_a_task_column_to_select_anything(rng):
    with pytest.raises(ValueError, match="scores must have at least one task column"):
        epsilon_lexicase(np.zeros((3, 0)), 1, rng=rng)
    assert epsilon_lexicase(np.zeros((3, 0)), 0, rng=rng).shape == (0,)
    assert epsilon_lexicase(np.array([[1.0], [3.0], [2.0]]), 1, rng=rng).tolist() == [1]


@pytest.mark.parametrize("epsilon", [-0.1, 1.1, float("nan")])
def test_lexicase_refuses_an_epsilon_outside_0_1(rng, epsilon):
    scores = np.array([[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match=r"epsilon must be in \[0, 1\], found"):
        epsilon_lexicase(scores, 1, rng=rng, mode="multiplicative", epsilon=epsilon)


@pytest.mark.parametrize("epsilon", [0.0, 1.0])
def test_lexicase_accepts_epsilon_0_and_1(rng, epsilon):
    scores = np.array([[1.0, 2.0], [2.0, 1.0], [0.0, 0.0]])
    chosen = epsilon_lexicase(scores, 2, rng=rng, mode="multiplicative", epsilon=epsilon)
    assert len(set(chosen.tolist())) == 2 and set(chosen.tolist()) <= {0, 1, 2}
    if epsilon == 1.0:  # a zero band: exact ties only, and root 2 is never best
        assert sorted(chosen.tolist()) == [0, 1]


# ------------------------------------------------------------------------------ study.py


def _study(tmp_path, text: str) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(text)
    return path


def test_a_study_with_an_unknown_key_is_refused(tiny, tmp_path):
    path = _study(tmp_path, f"configs: [{tiny}]\nseeds: [0]\nseed: [1]\n")
    with pytest.raises(ConfigError, match=r"study.yaml: seed: unknown key \(expected one of "
                                          "configs, name, obstacles, out, seeds, set\\)"):
        load_study(path)


@pytest.mark.parametrize("body,key", [
    ("seeds: [0]\n", "configs"),
    ("configs: []\nseeds: [0]\n", "configs"),
    ("configs: CONFIG\nseeds: [0]\n", "configs"),
    ("configs: [CONFIG]\n", "seeds"),
    ("configs: [CONFIG]\nseeds: []\n", "seeds"),
    ("configs: [CONFIG]\nseeds: 0\n", "seeds"),
])
def test_a_study_needs_non_empty_lists_of_configs_and_seeds(tiny, tmp_path, body, key):
    path = _study(tmp_path, body.replace("CONFIG", str(tiny)))
    with pytest.raises(ConfigError, match=f"study.yaml: {key}: expected a non-empty list"):
        load_study(path)


def test_a_study_of_one_config_and_one_seed_is_one_run(tiny, tmp_path):
    name, runs, out = load_study(_study(tmp_path, f"configs: [{tiny}]\nseeds: [4]\n"))
    assert name == "study" and [r.out.name for r in runs] == ["tiny_s4"]


@pytest.mark.parametrize("obstacles", ["[]", "0", "{a: [0]}", "null", "[0, 1]", "[[0], 1]"])
def test_a_study_needs_a_non_empty_list_of_obstacle_lists(tmp_path, obstacles):
    path = _study(tmp_path, f"configs: [{OBSTACLE_CONFIG}]\nseeds: [0]\n"
                            f"obstacles: {obstacles}\n")
    with pytest.raises(ConfigError, match="study.yaml: obstacles: expected a list of "
                                          "obstacle lists"):
        load_study(path)


def test_a_study_of_one_obstacle_list_is_accepted(tmp_path):
    path = _study(tmp_path, f"configs: [{OBSTACLE_CONFIG}]\nseeds: [0]\nobstacles: [[4]]\n")
    _, runs, _ = load_study(path)
    assert [r.config.env.obstacles for r in runs] == [(4,)]


# ------------------------------------------------------------------------------ train.py


@pytest.mark.parametrize("overrides,words", [
    ({"env.kwargs.no_such_weight": 1}, "env: cannot make 'HalfCheetah-v5' with "
                                       "{'ctrl_cost_weight': 0.5, 'no_such_weight': 1}"),
    ({"env.id": "NoSuchEnv-v0"}, "env: cannot make 'NoSuchEnv-v0' with"),
])
def test_a_run_of_an_env_that_cannot_be_made_is_a_config_error(tiny, tmp_path, overrides,
                                                                 words):
    with pytest.raises(ConfigError, match=words) as e:
        Run(load_config(tiny, overrides), tmp_path / "run")
    assert "\n" not in str(e.value)
    assert not (tmp_path / "run").exists()
    assert Run(load_config(tiny), tmp_path / "run").n_obs == 17


def test_a_checkpoint_that_is_no_population_is_damaged_and_a_sound_one_resumes(tiny, tmp_path):
    """The checksum matches (the arrays were written so), but an array is missing."""
    cfg = load_config(tiny)
    run = tmp_path / "run"
    train(cfg, run, progress=False, stop_after=1)
    ckpt = run / "checkpoint.npz"
    good = ckpt.read_bytes()
    arrays = read_checkpoint(ckpt)
    for drop in ("score_sum", "edge_target"):
        write_checkpoint(ckpt, {k: v for k, v in arrays.items() if k != drop})
        with pytest.raises(RunFolderError, match=rf"checkpoint.npz: damaged checkpoint "
                                                 rf"\(KeyError: '{drop}'\); move it away"):
            train(cfg, run, progress=False)
    ckpt.write_bytes(good)
    assert train(cfg, run, progress=False) == run
    assert (run / "champion.npz").is_file()


def test_an_empty_checkpoint_beside_its_config_is_damaged(tiny, tmp_path):
    cfg = load_config(tiny)
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text(dump_config(cfg))
    write_checkpoint(run / "checkpoint.npz", {})
    with pytest.raises(RunFolderError, match=r"damaged checkpoint \(KeyError"):
        train(cfg, run, progress=False)
