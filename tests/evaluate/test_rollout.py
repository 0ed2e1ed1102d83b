"""The lockstep engine: batched physics gives Gymnasium's trajectories; workers agree."""

import time

import gymnasium as gym
import numpy as np
import pytest

from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.envs.batch import EnvSpec, GymLockstepEnv, MujocoBatchEnv, make_batch_env
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.processes import Evaluator
from matpg.evaluate.rollout import play, rollout

SPEC = EnvSpec("HalfCheetah-v5", {"ctrl_cost_weight": 0.5}, max_steps=120)


@pytest.fixture(scope="module")
def agents():
    pop = Population(ProgramParams(n_obs=17, init_max_lines=30),
                     GraphParams(n_actions=6, n_roots=12, team_ratio=0.34))
    pop.initialise(np.random.default_rng(3))
    return pop.policy(), pop.roots().astype(np.int32)


def _jobs(roots, n_per_root=2):
    r = np.repeat(roots, n_per_root)
    seeds = np.arange(len(r), dtype=np.int64) * 11 + 5
    capture = np.where(np.arange(len(r)) % 3 == 0, 17, -1).astype(np.int32)
    return Jobs(r, seeds, np.zeros(len(r), np.int32), capture)


def _assert_equals_gymnasium(make_env, policy, jobs, res):
    """Each job played in a plain Gymnasium loop gives the engine's return, length and
    captured observation, bit for bit."""
    for j in range(len(jobs)):
        env = make_env()
        obs, _ = env.reset(seed=int(jobs.seeds[j]))
        total, steps = 0.0, 0
        while True:
            if steps == jobs.capture[j]:
                assert np.array_equal(res.captured[j], obs)
            a = policy.act(np.array([jobs.roots[j]]), obs[None, :])[0]
            obs, r, term, trunc, _ = env.step(a)
            total += r
            steps += 1
            if term or trunc:
                break
        assert steps == res.lengths[j]
        assert total == res.returns[j]


def test_batch_engine_equals_gymnasium_env(agents):
    policy, roots = agents
    jobs = _jobs(roots[:4], 1)
    res = rollout(MujocoBatchEnv(SPEC, 3), policy, jobs)
    _assert_equals_gymnasium(lambda: gym.make("HalfCheetah-v5", ctrl_cost_weight=0.5,
                                              max_episode_steps=120), policy, jobs, res)


def test_batch_engine_equals_the_application_half_cheetah(agents):
    """The application's Half Cheetah batched: its mt19937_64 reset noise (qvel U(0, 0.1),
    not HalfCheetah-v5's N(0, 0.1)), observation and reward, bit for bit, on both step
    paths (all slots, and a subset once episodes end at different times)."""
    from matpg.envs.batch import APP_HALF_CHEETAH

    policy, roots = agents
    spec = EnvSpec(APP_HALF_CHEETAH, {}, max_steps=60)
    jobs = _jobs(roots[:5], 1)
    res = rollout(MujocoBatchEnv(spec, 2), policy, jobs)
    _assert_equals_gymnasium(lambda: gym.make(APP_HALF_CHEETAH, max_episode_steps=60),
                             policy, jobs, res)
    env = MujocoBatchEnv(spec, 1)
    env.reset(0, 123)
    assert np.all(env.qvel[0] >= 0.0) and np.all(env.qvel[0] < 0.1)
    assert make_batch_env(spec, 2).__class__ is MujocoBatchEnv


def test_batch_engine_equals_the_application_half_cheetah_with_mujoco210_capsules(agents):
    """With MuJoCo 2.1.0's capsule inertias the batch plays the Gymnasium env's episodes bit
    for bit, and they are not the exact-inertia episodes."""
    from matpg.envs.batch import APP_HALF_CHEETAH

    policy, roots = agents
    kwargs = {"capsule_inertia": "mujoco210"}
    spec = EnvSpec(APP_HALF_CHEETAH, kwargs, max_steps=60)
    jobs = _jobs(roots[:3], 1)
    res = rollout(MujocoBatchEnv(spec, 2), policy, jobs)
    _assert_equals_gymnasium(lambda: gym.make(APP_HALF_CHEETAH, max_episode_steps=60,
                                              **kwargs), policy, jobs, res)
    exact = rollout(MujocoBatchEnv(EnvSpec(APP_HALF_CHEETAH, {}, max_steps=60), 2), policy,
                    jobs)
    assert not np.array_equal(exact.returns, res.returns)


def test_fused_full_batch_step_equals_numpy_path_and_gymnasium_reward():
    """The full-batch step's kernels give the NumPy path's bits, and each reward is
    Gymnasium's formula on that simulation's own state (np.sum over its 6 actions)."""
    rng = np.random.default_rng(7)
    fused, plain = MujocoBatchEnv(SPEC, 5), MujocoBatchEnv(SPEC, 5)
    assert fused._fused
    plain._fused = False
    for s in range(5):
        fused.reset(s, 100 + s)
        plain.reset(s, 100 + s)
    for _ in range(40):
        # Large, mixed-sign actions: the control cost's rounding depends on the order.
        actions = rng.uniform(-3, 3, size=(5, 6)) * rng.choice([1e-3, 1.0, 1e3], size=(5, 6))
        x_before = fused.qpos[:, 0].copy()
        r_fused, _ = fused.step(actions)
        r_fused = r_fused.copy()
        r_plain, _ = plain.step(actions)
        assert np.array_equal(r_fused, r_plain)
        assert np.array_equal(fused.observations(), plain.observations())
        assert np.array_equal(fused.qvel, plain.qvel)
        for i in range(5):
            velocity = (fused.qpos[i, 0] - x_before[i]) / fused.dt
            gym_reward = 1.0 * velocity - 0.5 * np.sum(np.square(actions[i]))
            assert r_fused[i] == gym_reward
        assert np.array_equal(fused.observations()[:, :8], fused.qpos[:, 1:])
        assert np.array_equal(fused.observations()[:, 8:], fused.qvel)


def test_batch_and_gym_lockstep_agree_for_any_batch_size(agents):
    policy, roots = agents
    jobs = _jobs(roots)
    a = rollout(MujocoBatchEnv(SPEC, 5), policy, jobs)
    b = rollout(MujocoBatchEnv(SPEC, 24), policy, jobs)
    c = rollout(GymLockstepEnv(SPEC, 7), policy, jobs)
    d = rollout(MujocoBatchEnv(SPEC, 40), policy, jobs)  # more slots than jobs
    for other in (b, c, d):
        assert np.array_equal(a.returns, other.returns)
        assert np.array_equal(a.captured, other.captured, equal_nan=True)


def test_workers_give_identical_results(agents):
    policy, roots = agents
    jobs = _jobs(roots)
    with Evaluator(SPEC, None, workers=1, sims_per_worker=8) as one:
        r1 = one.run(policy, jobs)
    with Evaluator(SPEC, None, workers=2, sims_per_worker=5) as two:
        r2 = two.run(policy, jobs)
        r3 = two.run(policy, jobs)  # the pool is reused across generations
    assert np.array_equal(r1.returns, r2.returns)
    assert np.array_equal(r1.returns, r3.returns)
    assert np.array_equal(r1.lengths, r2.lengths)


def test_terminating_episodes_refill_slots_like_gymnasium():
    """Hopper episodes end at different steps: slots refill mid-batch, captures and
    returns still equal a plain Gymnasium loop."""
    spec = EnvSpec("Hopper-v5", {}, max_steps=60)
    pop = Population(ProgramParams(n_obs=11, init_max_lines=30),
                     GraphParams(n_actions=3, n_roots=8, team_ratio=0.25))
    pop.initialise(np.random.default_rng(9))
    policy, roots = pop.policy(), pop.roots().astype(np.int32)
    n = 12
    jobs = Jobs(np.resize(roots, n).astype(np.int32), np.arange(n, dtype=np.int64) + 100,
                np.zeros(n, np.int32), np.where(np.arange(n) % 2 == 0, 9, -1).astype(np.int32))
    res = rollout(GymLockstepEnv(spec, 5), policy, jobs)
    _assert_equals_gymnasium(lambda: gym.make("Hopper-v5", max_episode_steps=60), policy, jobs,
                             res)
    assert res.lengths.min() < 60  # some episodes terminated early


def test_mujoco_timers_off_changes_nothing_but_the_timers():
    """``disable_mujoco_timers`` (what ``make_batch_env`` does): the same trajectory bit for
    bit, and the timers (which the mujoco package otherwise fills) stay at zero."""
    import mujoco

    from matpg.envs.batch import disable_mujoco_timers
    from obstacles.model import asset_path

    model = mujoco.MjModel.from_xml_path(str(asset_path()))
    actions = np.random.default_rng(0).uniform(-1, 1, (50, model.nu))

    def play():
        data = mujoco.MjData(model)
        for a in actions:
            data.ctrl[:] = a
            mujoco.mj_step(model, data, 5)
        return np.concatenate([data.qpos, data.qvel]), data.timer[mujoco.mjtTimer.mjTIMER_STEP]

    mujoco.set_mjcb_time(None)  # the package's default timer
    on, timer_on = play()
    assert timer_on.number == 250 and timer_on.duration > 0
    assert disable_mujoco_timers()
    off, timer_off = play()
    assert timer_off.number == 250 and timer_off.duration == 0.0
    np.testing.assert_array_equal(on, off)


class _SlowBatch:
    """A ``mujoco.batch.Batch`` whose every step also sleeps ``pause`` seconds."""

    def __init__(self, batch, pause):
        self._batch, self.pause, self.calls = batch, pause, 0

    def __getattr__(self, name):
        if name == "_b":  # no executor: obstacle_batch.step_ids calls step() instead
            raise AttributeError(name)
        return getattr(self._batch, name)

    def step(self, *args, **kwargs):
        self._batch.step(*args, **kwargs)
        self.calls += 1
        time.sleep(self.pause)


class _SlowAgents:
    """Constant actions; every call sleeps ``pause`` seconds."""

    n_actions, n_obs = 6, 17

    def __init__(self, pause):
        self.pause, self.calls = pause, 0

    def act(self, roots, observations):
        self.calls += 1
        time.sleep(self.pause)
        return np.full((len(roots), 6), 0.3)


@pytest.mark.parametrize("kind", ["HalfCheetah-v5", "obstacles"])
@pytest.mark.parametrize("groups", [False, True], ids=["rollout", "prefix-sharing"])
def test_physics_seconds_count_the_physics_and_not_the_agents(kind, groups):
    """``Results.physics_seconds`` is the time inside ``Batch.step``: at least the sleeps
    added there, and at most the rollout's time less the agents' sleeps; with and without
    prefix sharing, on both batched environments (the obstacle env on every model)."""
    from matpg.envs.obstacle_batch import ENV_ID

    spec = (EnvSpec("HalfCheetah-v5", {}, max_steps=30) if kind == "HalfCheetah-v5" else
            EnvSpec(ENV_ID, {"obstacles": [0, 1], "ground": "plane"}, max_steps=30))
    env = make_batch_env(spec, 4)
    batches = [env] if kind == "HalfCheetah-v5" else env.groups
    for owner in batches:
        owner.batch = _SlowBatch(owner.batch, 0.002)
    agents = _SlowAgents(0.003)
    n = 6
    jobs = Jobs(np.zeros(n, np.int32), np.arange(n, dtype=np.int64), np.zeros(n, np.int32),
                np.full(n, -1, np.int32), np.zeros(n, np.int64) if groups else None)
    start = time.perf_counter()
    res = play(env, agents, jobs)
    total = time.perf_counter() - start
    calls = sum(owner.batch.calls for owner in batches)
    assert calls >= 2 * 30
    assert calls * 0.002 <= res.physics_seconds <= total - agents.calls * 0.003
    assert env.physics_seconds == res.physics_seconds  # the counter started at 0


def test_physics_seconds_are_nan_without_a_counter_and_summed_over_workers(agents):
    policy, roots = agents
    jobs = Jobs(np.resize(roots, 12).astype(np.int32), np.arange(12, dtype=np.int64),
                np.zeros(12, np.int32), np.full(12, -1, np.int32))
    assert np.isnan(rollout(GymLockstepEnv(SPEC, 3), policy, jobs).physics_seconds)
    with Evaluator(SPEC, None, workers=2, sims_per_worker=3) as two:
        two.run(policy, jobs)
        run = two.last_run
    assert run["chunks"] >= 2
    assert 0 < run["physics_seconds"] <= 2 * run["seconds"]
