"""The application's tasks (matpg.envs.gegelati_app): its C++ random numbers reproduced
exactly, its resets, rewards and terminations, and Gymnasium's contract."""

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from matpg.envs.gegelati_app import (
    MT19937,
    MT19937_64,
    TASKS,
    VALIDATION_SEED,
    NormalDistribution,
    app_seed,
    fnv1a,
    generate_canonical,
    get_double,
    get_int32,
    hash_uint64,
    task_of_env,
)

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "gegelati" / "rng_reference.txt"


def _reference() -> dict[str, list[str]]:
    """tests/data/gegelati/rng_reference.txt: the output of rng_reference.cpp (g++,
    libstdc++ and Gegelati 1.4's deterministicRandom.h), one line per check."""
    out = {}
    for line in REFERENCE.read_text().splitlines():
        key, *values = line.split()
        out[key if key not in out else f"{key}2"] = values
    return out


def test_mt19937_64_known_outputs():
    e = MT19937_64()
    assert e.next() == 14514284786278117030  # first output of the default seed 5489
    for _ in range(9998):
        e.next()
    assert e.next() == 9981545732273789042  # the 10000th (C++ standard, [rand.predef])
    assert int(_reference()["mt64_10000"][0]) == 9981545732273789042


def test_mt19937_known_output():
    e = MT19937()
    for _ in range(9999):
        e.next()
    assert e.next() == 4123659995  # the 10000th ([rand.predef])


def test_reset_noise_draws_match_the_cpp_reference():
    """getDouble on the validation seeds: the half cheetah's 9 qpos then 9 qvel draws of
    episodes 0 and 19, bit for bit with the C++ program's."""
    ref = _reference()
    for key, seed in (("hc", VALIDATION_SEED), ("hc2", VALIDATION_SEED + 19)):
        values = ref[key]
        assert int(values[0]) == seed
        e = MT19937_64(seed)
        got = [get_double(e, -0.1, 0.1) for _ in range(9)] + \
            [get_double(e, 0.0, 0.1) for _ in range(9)]
        assert got == [float(v) for v in values[1:]]


def test_pendulum_noise_matches_the_cpp_reference():
    """getDouble, getInt32, then std::normal_distribution on a std::mt19937."""
    values = _reference()["idp"]
    e = MT19937_64(VALIDATION_SEED)
    qpos = [get_double(e, -5e-3, 5e-3) for _ in range(3)]
    seed = get_int32(e, 0, 10000000)
    normal = NormalDistribution(0.0, 5e-3)
    generator = MT19937(seed)
    qvel = [normal(generator) for _ in range(3)]
    assert qpos == [float(v) for v in values[:3]]
    assert seed == int(values[3])
    assert qvel == [float(v) for v in values[4:]]


def test_get_int32_matches_the_cpp_reference():
    e = MT19937_64(1)
    assert [get_int32(e, -3, 1000) for _ in range(5)] == \
        [int(v) for v in _reference()["int"]]


class _Fixed:
    """An engine that returns given outputs."""

    def __init__(self, values, bits=64):
        self.values, self.max = list(values), (1 << bits) - 1

    def next(self):
        return self.values.pop(0)


def test_generate_canonical_edges():
    assert generate_canonical(_Fixed([0])) == 0.0
    # 2**64 - 1 rounds to 2**64 in double: the result 1.0 becomes the largest double below 1
    assert generate_canonical(_Fixed([2**64 - 1])) == math.nextafter(1.0, 0.0)
    assert generate_canonical(_Fixed([2**63])) == 0.5
    # a 32-bit engine: two draws, the first the low part
    assert generate_canonical(_Fixed([0, 2**31], bits=32)) == 0.5
    assert generate_canonical(_Fixed([1, 0], bits=32)) == 2.0**-64


def test_fnv1a_and_seeds():
    assert fnv1a(b"") == 14695981039346656037
    assert fnv1a(b"a") == 0xAF63DC4C8601EC8C  # FNV-1a 64 test vector
    assert hash_uint64(0) == fnv1a(bytes(8))
    assert app_seed("validation", 123, 7) == VALIDATION_SEED + 7
    assert app_seed("testing", 5) == hash_uint64(5) ^ fnv1a((2).to_bytes(4, "little"))
    with pytest.raises(ValueError, match="mode"):
        app_seed("exam")


def test_half_cheetah_reset_and_reward():
    env = gym.make(TASKS["half_cheetah"].env_id)
    obs, _ = env.reset(seed=VALIDATION_SEED)
    sim = env.unwrapped
    e = MT19937_64(VALIDATION_SEED)
    qpos = [q + get_double(e, -0.1, 0.1) for q in sim.init_qpos]
    qvel = [v + get_double(e, 0.0, 0.1) for v in sim.init_qvel]
    assert obs.tolist() == qpos[1:] + qvel
    action = np.linspace(-1, 1, 6)
    x = float(sim.data.qpos[0])
    obs, reward, terminated, truncated, info = env.step(action)
    cost = 0.0
    for a in action.tolist():
        cost += a * a
    assert reward == (float(sim.data.qpos[0]) - x) / (0.01 * 5) - 0.5 * cost
    assert info["score"] == reward and not terminated and not truncated
    assert obs.tolist() == sim.data.qpos[1:].tolist() + sim.data.qvel.tolist()


# The observations are unbounded (as Gymnasium's MuJoCo tasks); the checker says so.
@pytest.mark.filterwarnings("ignore:.*A Box observation space:UserWarning")
def test_same_seed_same_episode_and_check_env():
    from gymnasium.utils.env_checker import check_env

    for task in TASKS.values():
        env = gym.make(task.env_id)
        check_env(env.unwrapped, skip_render_check=True)
        a, _ = env.reset(seed=VALIDATION_SEED + 3)
        b, _ = env.reset(seed=VALIDATION_SEED + 3)
        c, _ = env.reset(seed=VALIDATION_SEED + 4)
        assert a.shape == (task.n_obs,) and a.tolist() == b.tolist() and a.tolist() != c.tolist()
        assert env.action_space.shape == (task.n_actions,)


def test_utility_has_the_healthy_bonus_score_not():
    env = gym.make(TASKS["hopper"].env_id)
    env.reset(seed=VALIDATION_SEED)
    _, utility, terminated, _, info = env.step(np.zeros(3))
    assert utility == info["score"] + 1.0 and not terminated
    for _ in range(300):  # zero controls: the hopper falls
        _, _, terminated, _, _ = env.step(np.zeros(3))
        if terminated:
            break
    assert terminated


def test_ant_observation_variants():
    env = gym.make(TASKS["ant"].env_id, exclude_current_positions_from_observation=False)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (29,) and obs[:2].tolist() == env.unwrapped.data.qpos[:2].tolist()


def test_ids_resolve():
    t = TASKS["walker2d"]
    assert task_of_env(t.env_id) is t and task_of_env(t.short_id) is t
    assert task_of_env("HalfCheetah-v5") is None
    assert gym.spec(t.short_id).max_episode_steps == 1000


def test_drawn_with_mujoco_by_render():
    """matpg render draws the tasks with MuJoCo (their module-prefixed ids resolve)."""
    from matpg.interpret.video import drawn_by_mujoco

    assert all(drawn_by_mujoco(t.env_id) for t in TASKS.values())
