"""Body-size variants: what each changes in the model, check_env, and the batched engines."""

import subprocess
import sys
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import obstacles  # noqa: F401  (registers the environment)
from matpg.envs.batch import EnvSpec, MujocoBatchEnv
from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from obstacles.body import (
    PARTS,
    SIZE_FACTORS,
    body_scales,
    gym_kwargs,
    half_cheetah_xml,
    half_cheetah_xml_file,
    scale_xml,
    variant_labels,
)
from obstacles.model import build_xml

MODELS = {"gym": half_cheetah_xml, "obstacles": lambda: build_xml([0, 1])}


def _compile(xml: str) -> mujoco.MjModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return mujoco.MjModel.from_xml_string(xml)


def _arrays(model: mujoco.MjModel) -> dict:
    return {k: getattr(model, k) for k in dir(model)
            if not k.startswith("_") and isinstance(getattr(model, k), np.ndarray)}


def _body_of_geom(model, g):
    return model.body(model.geom_bodyid[g]).name


def test_labels_and_parsing():
    assert variant_labels() == ["classic", "torso,big", "torso,small", "thigh,big",
                                "thigh,small", "shin,big", "shin,small", "foot,big",
                                "foot,small"]
    assert body_scales(None) == body_scales("classic") == {}
    assert body_scales("foot,big") == {"foot": SIZE_FACTORS["big"]}
    assert body_scales("shin, small") == {"shin": SIZE_FACTORS["small"]}
    assert body_scales("foot,1.3") == {"foot": 1.3}
    assert body_scales("foot,big", {"big": 1.5}) == {"foot": 1.5}
    assert body_scales({"torso": 1.1, "shin": 0.9}) == {"torso": 1.1, "shin": 0.9}
    for bad, match in [("tail,big", "unknown part"), ("foot,huge", "unknown size"),
                       ("foot", "expected 'classic'"), ({"foot": -1}, "positive"),
                       ({"foot": "x"}, "number"), ("foot,nan", "positive")]:
        with pytest.raises(ValueError, match=match):
            body_scales(bad)


@pytest.mark.parametrize("which", list(MODELS))
def test_factor_one_is_the_classic_model_bit_for_bit(which):
    xml = MODELS[which]()
    assert scale_xml(xml, "classic") == xml
    classic = _arrays(_compile(xml))
    same = _arrays(_compile(scale_xml(xml, dict.fromkeys(PARTS, 1.0))))
    for key, value in classic.items():
        assert np.array_equal(value, same[key], equal_nan=True), key


@pytest.mark.parametrize("which", list(MODELS))
@pytest.mark.parametrize("label", variant_labels()[1:])
def test_variant_changes_exactly_its_masses_and_sizes(which, label):
    """Oracle: the compiled classic model, its numbers multiplied by s, s**3, s**5."""
    xml = MODELS[which]()
    part = label.split(",")[0]
    s = SIZE_FACTORS[label.split(",")[1]]
    a, b = _compile(xml), _compile(scale_xml(xml, label))
    scaled = set(PARTS[part])
    for i in range(a.nbody):
        name = a.body(i).name
        if name in scaled:
            assert b.body_mass[i] == a.body_mass[i] * s**3
            assert np.array_equal(b.body_inertia[i], a.body_inertia[i] * s**5)
            np.testing.assert_allclose(b.body_ipos[i], a.body_ipos[i] * s, rtol=0, atol=1e-15)
        else:
            assert b.body_mass[i] == a.body_mass[i], name
            assert np.array_equal(b.body_inertia[i], a.body_inertia[i]), name
            assert np.array_equal(b.body_ipos[i], a.body_ipos[i]), name
        parent = a.body(a.body_parentid[i]).name
        expected = a.body_pos[i] * (s if parent in scaled else 1.0)
        np.testing.assert_allclose(b.body_pos[i], expected, rtol=1e-15, atol=0)
    for g in range(a.ngeom):
        s_g = s if _body_of_geom(a, g) in scaled else 1.0
        np.testing.assert_allclose(b.geom_size[g], a.geom_size[g] * s_g, rtol=1e-14, atol=0)
        np.testing.assert_allclose(b.geom_pos[g], a.geom_pos[g] * s_g, rtol=1e-14, atol=1e-16)
        if s_g == 1.0:
            assert np.array_equal(b.geom_size[g], a.geom_size[g])
        assert np.array_equal(b.geom_quat[g], a.geom_quat[g])
    # Joints, actuators and contacts are untouched.
    for key in ("jnt_range", "jnt_stiffness", "dof_damping", "dof_armature", "actuator_gear",
                "geom_friction", "geom_solref", "geom_solimp", "qpos0", "opt"):
        if key == "opt":
            assert a.opt.timestep == b.opt.timestep
            continue
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    assert b.body_mass.sum() != a.body_mass.sum()


@pytest.mark.parametrize("label", ["foot,big", "torso,small"])
def test_check_env_on_variants(label):
    env = gym.make(ENV_ID, obstacles=[0, 1], body=label)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env.unwrapped, skip_render_check=True)
    plain = gym.make("HalfCheetah-v5", **gym_kwargs("HalfCheetah-v5", {"body": label}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(plain.unwrapped, skip_render_check=True)
    mass = plain.unwrapped.model.body("bfoot" if label.startswith("foot") else "torso").mass
    classic = gym.make("HalfCheetah-v5").unwrapped.model
    assert mass != classic.body("bfoot" if label.startswith("foot") else "torso").mass


def test_gym_kwargs_and_model_file():
    assert gym_kwargs("HalfCheetah-v5", {"body": "classic", "ctrl_cost_weight": 0.5}) == {
        "ctrl_cost_weight": 0.5}
    kw = gym_kwargs("HalfCheetah-v5", {"body": "shin,big"})
    assert kw["xml_file"] == str(half_cheetah_xml_file("shin,big"))
    assert gym_kwargs(ENV_ID, {"body": "shin,big"}) == {"body": "shin,big"}
    with pytest.raises(ValueError, match="xml_file"):
        gym_kwargs("HalfCheetah-v5", {"body": "shin,big", "xml_file": "x.xml"})
    with pytest.raises(ValueError, match="unknown part"):
        gym.make(ENV_ID, body="tail,big")


_QUIET_CHECK = """
import sys, threading, mujoco, gymnasium as gym
from matpg.envs.batch import EnvSpec, make_gym
from obstacles.body import quiet_settotalmass
gym.make("HalfCheetah-v5")
sys.stderr.write("--mark--\\n")
got = []
mujoco.set_mju_user_warning(got.append)
threads = [threading.Thread(target=lambda: [make_gym(EnvSpec("HalfCheetah-v5", kw))
                                            for kw in ({}, {"body": "thigh,1.3"}, {})])
           for _ in range(4)]
for t in threads:
    t.start()
for t in threads:
    t.join()
handler = mujoco.get_mju_user_warning()
quiet_settotalmass()
assert mujoco.get_mju_user_warning() == handler, "installed twice"
handler("another warning")
print(got)
"""


def test_gymnasium_half_cheetah_compiles_without_the_settotalmass_warning():
    """MuJoCo 4 prints a deprecation warning about half_cheetah.xml's settotalmass on
    stderr (from C) at every compilation, so once per worker: matpg's make_gym (here from
    4 threads at once, as the study pool does) and the variants' compilation leave it out,
    once installed for the process; other warnings reach the callback that was set.
    Plain gym.make prints it (the check can fail). In a process of its own: the filter
    stays installed."""
    done = subprocess.run([sys.executable, "-c", _QUIET_CHECK], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    before, after = done.stderr.split("--mark--")
    assert "settotalmass" in before
    assert "settotalmass" not in after
    assert done.stdout.strip() == "['another warning']"


class Gait:
    """A fixed linear gait on the first 17 observations (rows independent: no BLAS)."""

    def __init__(self, n_obs):
        self.n_obs, self.n_actions = n_obs, 6
        rng = np.random.default_rng(0)
        w = rng.normal(0, 1, (256, 17, 6)) * rng.choice([0.5, 2, 5], (256, 1, 1))
        self.w = w[114]

    def act(self, roots, obs):
        acc = np.zeros((obs.shape[0], 6))
        for k in range(17):
            acc += obs[:, k:k + 1] * self.w[k]
        return np.tanh(acc)


def _gym_returns(env_id, kwargs, policy, seeds, options, max_steps):
    out = []
    for seed in seeds:
        env = gym.make(env_id, max_episode_steps=max_steps, **kwargs)
        obs, _ = env.reset(seed=int(seed), options=options)
        total, steps = 0.0, 0
        while True:
            obs, r, term, trunc, _ = env.step(policy.act(None, obs[None, :])[0])
            total += r
            steps += 1
            if term or trunc:
                break
        out.append((total, steps))
    return out


@pytest.mark.parametrize("env_id", [ENV_ID, "HalfCheetah-v5"])
def test_batched_engine_equals_gymnasium_env_on_a_variant(env_id):
    body, seeds, max_steps = "thigh,big", [3, 8, 21], 300
    if env_id == ENV_ID:
        kwargs, options, policy = {"obstacles": [0, 1]}, {"obstacles": [0]}, Gait(19)
        make = ObstacleBatchEnv
    else:
        kwargs, options, policy = {}, None, Gait(17)
        make = MujocoBatchEnv
    spec = EnvSpec(env_id, {**kwargs, "body": body}, max_steps)
    jobs = Jobs(np.zeros(3, np.int32), np.array(seeds, np.int64), np.zeros(3, np.int32),
                np.full(3, -1, np.int32))
    res = rollout(make(spec, 2), policy, jobs, [options])
    expected = _gym_returns(env_id, gym_kwargs(env_id, spec.kwargs), policy, seeds, options,
                            max_steps)
    assert [(float(r), int(n)) for r, n in zip(res.returns, res.lengths, strict=True)] == expected
    classic = rollout(make(EnvSpec(env_id, kwargs, max_steps), 2), policy, jobs, [options])
    assert not np.array_equal(classic.returns, res.returns)  # the variant moves differently
