"""Error paths of the rollouts and re-tests that no other test reaches: type and message."""

import numpy as np
import pytest

from matpg.config import config_from_dict
from matpg.core.champion import save_champion
from matpg.core.population import Population, build_params
from matpg.envs.batch import EnvSpec, MujocoBatchEnv
from matpg.evaluate.jobs import Jobs, actor, row_actor
from matpg.evaluate.retest import PLAIN, retest
from matpg.evaluate.rollout import rollout


def _policy(n_obs: int, n_actions: int = 6):
    cfg = config_from_dict({"graph": {"n_roots": 4}, "program": {"init_max_lines": 5}})
    pop = Population(*build_params(cfg, n_obs, n_actions))
    pop.initialise(np.random.default_rng(0))
    return pop.policy()


def _jobs(n: int) -> Jobs:
    return Jobs(np.zeros(n, np.int32), np.arange(n, dtype=np.int64), np.zeros(n, np.int32),
                np.full(n, -1, np.int32))


# ---------------------------------------------------------------------------- jobs.py


def test_the_actors_refuse_observations_of_another_width():
    policy = _policy(5)
    act, act_rows = actor(policy, _jobs(2)), row_actor(policy, _jobs(2))
    roots = np.zeros(2, np.int32)
    for width in (4, 6):
        obs = np.zeros((2, width))
        message = rf"observations must be \(n, 5\), found \(2, {width}\)"
        with pytest.raises(ValueError, match=message):
            act(roots, obs)
        with pytest.raises(ValueError, match=message):
            act_rows(roots, np.arange(2, dtype=np.int32), obs)
    assert act(roots, np.zeros((2, 5))).shape == (2, 6)
    assert act_rows(roots, np.arange(2, dtype=np.int32), np.zeros((2, 5))).shape == (2, 6)


def test_a_rollout_of_agents_of_another_observation_size_is_refused():
    """Agents of a 5-observation task on the Half Cheetah (17 observations)."""
    env = MujocoBatchEnv(EnvSpec("HalfCheetah-v5", {}, max_steps=5), 2)
    with pytest.raises(ValueError, match=r"observations must be \(n, 5\), found \(2, 17\)"):
        rollout(env, _policy(5), _jobs(2))
    assert rollout(env, _policy(17), _jobs(2)).lengths.tolist() == [5, 5]


# -------------------------------------------------------------------------- retest.py


def _champion(path, env_id: str, n_obs: int, n_actions: int):
    cfg = config_from_dict({"env": {"id": env_id, "max_steps": 5}, "graph": {"n_roots": 4},
                            "program": {"init_max_lines": 5}})
    pop = Population(*build_params(cfg, n_obs, n_actions))
    pop.initialise(np.random.default_rng(1))
    save_champion(path, pop, int(pop.roots()[-1]), cfg, generation=0, n_obs=n_obs,
                  n_actions=n_actions)
    return path


def test_a_champion_of_another_env_cannot_be_tested_on_obstacles(tmp_path):
    hopper = _champion(tmp_path / "hopper.npz", "Hopper-v5", 11, 3)
    for tests in ([(0,)], [PLAIN, (0, 1)]):
        with pytest.raises(ValueError, match="a champion of Hopper-v5 cannot be tested on "
                                             "obstacles"):
            retest([hopper], tests, episodes=1)
    # Its own environment is fine; a Half Cheetah champion plays the obstacles.
    assert retest([hopper], [PLAIN], episodes=1)["steps"].tolist() == [5]
    cheetah = _champion(tmp_path / "cheetah.npz", "HalfCheetah-v5", 17, 6)
    table = retest([cheetah], [(0,)], episodes=1)
    assert table["obstacleTest"].tolist() == [0] and table["steps"].tolist() == [5]
