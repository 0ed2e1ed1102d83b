"""Error paths of the batched engines that no other test reaches: type and message."""

import re

import pytest

from matpg.envs.batch import EnvSpec, GymLockstepEnv, MujocoBatchEnv, make_batch_env
from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv

HOPPER = EnvSpec("Hopper-v5", {}, max_steps=10)


def test_the_mujoco_batch_refuses_an_env_it_does_not_implement():
    with pytest.raises(ValueError, match="no batched implementation of Hopper-v5"):
        MujocoBatchEnv(HOPPER, 1)
    env = MujocoBatchEnv(EnvSpec("HalfCheetah-v5", {}, max_steps=10), 1)
    assert env.observations().shape == (1, 17)


@pytest.mark.parametrize("backend", ["batch", "single-model"])
def test_a_batched_backend_for_an_env_without_one_is_refused(backend):
    with pytest.raises(ValueError, match="no batched implementation of Hopper-v5"):
        make_batch_env(HOPPER, 1, backend)


@pytest.mark.parametrize("backend", ["auto", "gym"])
def test_auto_and_gym_play_an_env_without_a_batch_in_lockstep(backend):
    assert isinstance(make_batch_env(HOPPER, 1, backend), GymLockstepEnv)
    assert isinstance(make_batch_env(EnvSpec("HalfCheetah-v5"), 1, "batch"), MujocoBatchEnv)


@pytest.mark.parametrize("kwargs,unknown", [
    ({"xml_file": "model.xml"}, "['xml_file']"),
    ({"render_mode": "rgb_array", "obstacle_file": "o.yaml"}, "['obstacle_file', 'render_mode']"),
])
def test_the_obstacle_batch_refuses_keyword_arguments_it_does_not_take(kwargs, unknown):
    with pytest.raises(ValueError, match=re.escape(f"{ENV_ID}: unsupported keyword arguments "
                                                   f"{unknown}")):
        ObstacleBatchEnv(EnvSpec(ENV_ID, {"obstacles": [0], **kwargs}, max_steps=10), 1)


def test_the_obstacle_batch_takes_its_own_keyword_arguments():
    kwargs = {"obstacles": [0], "ordered": True, "frame_skip": 5, "ctrl_cost_weight": 0.0,
              "forward_reward_weight": 1.0, "reset_noise_scale": 0.1, "ground": "reference",
              "observation": "index", "capsule_inertia": "exact", "body": None}
    env = ObstacleBatchEnv(EnvSpec(ENV_ID, kwargs, max_steps=10), 1)
    assert env.obstacles == (0,) and env.ordered
