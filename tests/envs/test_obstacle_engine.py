"""The batched obstacle engine reproduces the Gymnasium environment bit for bit."""

import gymnasium as gym
import numpy as np
import pytest

import obstacles  # noqa: F401  (registers the environment)
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.envs.batch import EnvSpec, GymLockstepEnv
from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from obstacles.catalogue import CATALOGUE

SPEC = EnvSpec(ENV_ID, {"obstacles": [0, 1, 4]}, max_steps=300)
OPTIONS = [{"obstacles": [0]}, {"obstacles": [1, 4]}, None]


class Gait:
    """A fixed linear feedback gait (found by random search) that runs about 20 m in 1000
    steps on flat ground, so episodes reach new sections and hit obstacles.

    Rows are computed independently of each other (no BLAS), so a batch of n observations
    gives bit for bit the actions of n single calls.
    """

    n_obs, n_actions = 19, 6

    def __init__(self):
        rng = np.random.default_rng(0)
        w = rng.normal(0, 1, (256, 17, 6)) * rng.choice([0.5, 2, 5], (256, 1, 1))
        self.w = w[114]

    def act(self, roots, obs):
        acc = np.zeros((obs.shape[0], 6))
        for k in range(17):
            acc += obs[:, k:k + 1] * self.w[k]
        return np.tanh(acc)


@pytest.fixture(scope="module")
def agents():
    pop = Population(ProgramParams(n_obs=19, init_max_lines=30),
                     GraphParams(n_actions=6, n_roots=8, team_ratio=0.25))
    pop.initialise(np.random.default_rng(11))
    return pop.policy(), pop.roots().astype(np.int32)


def _jobs(roots, reps=3):
    r = np.repeat(roots, reps).astype(np.int32)
    return Jobs(r, np.arange(len(r), dtype=np.int64) * 13 + 1,
                (np.arange(len(r)) % 3).astype(np.int32), np.full(len(r), -1, np.int32))


def _gym_episode(policy, root, seed, options, max_steps, **kwargs):
    env = gym.make(ENV_ID, obstacles=[0, 1, 4], max_episode_steps=max_steps, **kwargs)
    obs, info = env.reset(seed=int(seed), options=options)
    total, steps, trace = 0.0, 0, [obs]
    while True:
        a = policy.act(np.array([root], np.int32), obs[None, :])[0]
        obs, r, term, trunc, info = env.step(a)
        total += r
        steps += 1
        trace.append(obs)
        if term or trunc:
            return total, steps, info["sections_passed"], np.array(trace)


@pytest.mark.parametrize("which", ["programs", "gait"])
def test_engine_equals_gymnasium_environment(agents, which):
    policy, roots = agents
    spec = SPEC
    if which == "gait":
        policy, spec = Gait(), EnvSpec(ENV_ID, SPEC.kwargs, max_steps=1000)
    jobs = _jobs(roots[:3], 2)
    res = rollout(ObstacleBatchEnv(spec, 4), policy, jobs, OPTIONS)
    for j in range(len(jobs)):
        total, steps, sections, _ = _gym_episode(policy, jobs.roots[j], jobs.seeds[j],
                                                 OPTIONS[jobs.tasks[j]], spec.max_steps)
        assert steps == res.lengths[j]
        assert total == res.returns[j]
        assert sections == res.info[j]
    if which == "gait":
        assert res.lengths.min() < 1000  # some episodes end early (the Maze pit)


def test_engine_equals_gymnasium_environment_observing_structure():
    """``observation="structure"``: agents whose programs read all 22 observations (the
    obstacle's features included) play the same episodes on the engine as on the env."""
    pop = Population(ProgramParams(n_obs=22, init_max_lines=30),
                     GraphParams(n_actions=6, n_roots=8, team_ratio=0.25))
    pop.initialise(np.random.default_rng(12))
    policy, roots = pop.policy(), pop.roots().astype(np.int32)
    spec = EnvSpec(ENV_ID, {**SPEC.kwargs, "observation": "structure"}, max_steps=300)
    jobs = _jobs(roots[:3], 2)
    env = ObstacleBatchEnv(spec, 4)
    assert env.n_obs == 22
    res = rollout(env, policy, jobs, OPTIONS)
    for j in range(len(jobs)):
        total, steps, sections, trace = _gym_episode(
            policy, jobs.roots[j], jobs.seeds[j], OPTIONS[jobs.tasks[j]], spec.max_steps,
            observation="structure")
        assert trace.shape[1] == 22
        assert steps == res.lengths[j]
        assert total == res.returns[j]
        assert sections == res.info[j]


def test_engine_observes_structure_step_by_step_as_the_environment():
    """Every step's 22 observations of the engine equal the env's bit for bit, through
    section changes (the torso pushed a section ahead three times) that bring other
    obstacles and so other features."""
    spec = EnvSpec(ENV_ID, {"obstacles": [0, 1, 4], "observation": "structure"},
                   max_steps=1000)
    batch = ObstacleBatchEnv(spec, 3)
    envs = [gym.make(ENV_ID, obstacles=[0, 1, 4], observation="structure").unwrapped
            for _ in range(3)]
    for i, env in enumerate(envs):
        batch.reset(i, 40 + i)
        obs, _ = env.reset(seed=40 + i)
        assert np.array_equal(batch.observations()[i], obs)
    gait, seen = Gait(), set()
    for t in range(120):
        if t in (10, 50, 90):
            for i, env in enumerate(envs):
                qpos = batch.qpos[i].copy()
                qpos[0] += 10.0
                batch.set_state(i, qpos)
                env.data.qpos[0] += 10.0
        actions = gait.act(None, batch.observations())
        rewards, done = batch.step(actions)
        for i, env in enumerate(envs):
            obs, reward, terminated, _, info = env.step(actions[i])
            assert np.array_equal(batch.observations()[i], obs)
            assert rewards[i] == reward and done[i] == terminated
            seen.add(tuple(obs[18:]))
    assert len(seen) >= 2  # the features changed with the obstacle


def test_engine_equals_gym_lockstep_for_any_batch_size(agents):
    policy, spec = Gait(), EnvSpec(ENV_ID, SPEC.kwargs, max_steps=1000)
    jobs = _jobs(np.arange(6, dtype=np.int32), 2)
    a = rollout(ObstacleBatchEnv(spec, 5), policy, jobs, OPTIONS)
    b = rollout(ObstacleBatchEnv(spec, 12), policy, jobs, OPTIONS)
    c = rollout(GymLockstepEnv(spec, 3), policy, jobs, OPTIONS)
    for other in (b, c):
        assert np.array_equal(a.returns, other.returns)
        assert np.array_equal(a.lengths, other.lengths)
        assert np.array_equal(a.info, other.info)


def test_teleported_cheetah_starts_sections_like_the_environment():
    """Moving the torso past section ends gives the env's draws, observations and bodies."""
    spec = EnvSpec(ENV_ID, {"obstacles": [0, 1, 4]}, max_steps=50)
    batch = ObstacleBatchEnv(spec, 2)
    env = gym.make(ENV_ID, obstacles=[0, 1, 4]).unwrapped
    action = np.full(6, 0.3)
    for seed, jump in ((5, 10.2), (6, 31.0)):
        batch.reset(1, seed, {"obstacles": [1, 4]})
        env.reset(seed=seed, options={"obstacles": [1, 4]})
        qpos = batch.qpos[1].copy()
        qpos[0] += jump
        batch.set_state(1, qpos)
        env.data.qpos[0] += jump
        rewards, _ = batch.step(np.tile(action, (2, 1)), np.array([False, True]))
        obs, reward, *_ , info = env.step(action)
        assert np.array_equal(batch.observations()[1], obs)
        assert rewards[1] == reward
        assert batch.section[1] == info["sections_passed"] == int(jump // 10)
        k = batch.section[1]
        assert 10 * k + 4 <= batch.centre[1] <= 10 * k + 5
        group = batch.groups[batch.home[1]]
        assert group.obstacles == (info["obstacle"],)
        # The obstacle's world geoms sit where the env put them (each model has its own ids).
        assert group.layout.world and env.layout.world
        names = [f"obstacle{info['obstacle']}_{part.name}"
                 for part in CATALOGUE[info["obstacle"]].parts]
        ours = group.placed["geom_pos"][1, [group.model.geom(n).id for n in names]]
        theirs = env.model.geom_pos[[env.model.geom(n).id for n in names]]
        assert np.array_equal(ours, theirs)


def test_reset_option_rejects_obstacles_outside_the_model():
    env = ObstacleBatchEnv(EnvSpec(ENV_ID, {"obstacles": [0, 1]}, 10), 2)
    with pytest.raises(ValueError):
        env.reset(0, 1, {"obstacles": [3]})


@pytest.mark.parametrize("observation", ["index", "structure", "both"])
def test_after_step_kernel_equals_the_task_functions(observation):
    """``kernels.obstacle_after_step`` gives bit for bit what ``obstacles.task`` computes
    (the env's observation in each layout, reward and termination, and the section check),
    on random states with flips, falls, nan, inactive slots, no-obstacle sections and
    section ends."""
    from matpg import kernels
    from obstacles import NO_OBSTACLE, task
    from obstacles.structure import feature_table

    table = feature_table(CATALOGUE)
    columns = 0 if observation == "index" else table.shape[1]
    features = np.array(table[:, :columns])

    rng = np.random.default_rng(3)
    n, nq, nv = 400, 9, 9
    qpos = rng.normal(0, 2, (n, nq))
    qpos[:, 0] = rng.uniform(0, 60, n)
    qpos[::7, 2] = rng.choice([-2.5, 2.5, 3.0, -3.0], len(qpos[::7]))
    qpos[::11, 1] = rng.choice([-5.0, -5.1, -4.9], len(qpos[::11]))
    qpos[::37, rng.integers(0, 3)] = np.nan
    qvel = rng.normal(0, 5, (n, nv))
    x_before = qpos[:, 0] - rng.uniform(-0.2, 0.5, n)
    actions = np.tanh(rng.normal(0, 2, (n, 6)))
    active = rng.random(n) < 0.8
    section = (qpos[:, 0] // 10).astype(np.int64) - rng.integers(0, 2, n)
    section[np.isnan(qpos[:, 0])] = 0
    index = rng.integers(-1, 5, n).astype(np.int64)
    centre = rng.uniform(0, 60, n)
    for weights in ((1.0, 0.0), (1.0, 0.5), (0.7, 0.1)):
        obs = np.zeros((n, task.observation_size(observation)))
        rewards, done, changed = np.empty(n), np.empty(n, bool), np.empty(n, bool)
        n_changed = kernels.obstacle_after_step(
            qpos, qvel, x_before, actions, active, section, index, centre,
            task.SECTION_LENGTH, 0.05, *weights, task.MAX_PITCH, task.MAX_DROP, NO_OBSTACLE,
            observation != "structure", features, obs, rewards, done, changed)
        reward, _, _ = task.reward_terms(x_before, qpos[:, 0], actions, 0.05, *weights)
        expect_changed = active & (qpos[:, 0] >= task.SECTION_LENGTH * (section + 1))
        np.testing.assert_array_equal(obs, task.observe(qpos, qvel, index, centre,
                                                        observation=observation,
                                                        structure=table))
        np.testing.assert_array_equal(rewards, np.where(active, reward, 0.0))
        np.testing.assert_array_equal(done, task.terminated(qpos) & active)
        np.testing.assert_array_equal(changed, expect_changed)
        assert n_changed == expect_changed.sum() > 0
        assert done.any() and not done.all() and (~active).any()


@pytest.mark.parametrize("ground", ["reference", "plane"])
def test_simulations_moving_between_obstacle_models_keep_the_environments_trajectory(ground):
    """One model per obstacle: a simulation whose new section has another obstacle moves to
    that obstacle's batch (its state row carried over) and goes on exactly as in the
    Gymnasium env's single model; pushed a section ahead three times, for 150 steps. With
    ``ground="plane"`` it also moves onto the open ground's model and back (pushed from
    there too)."""
    spec = EnvSpec(ENV_ID, {"obstacles": [0, 1, 4], "ground": ground}, max_steps=1000)
    batch = ObstacleBatchEnv(spec, 4)
    opens = [()] if ground == "plane" else []
    assert [g.obstacles for g in batch.groups] == [(0,), (1,), (4,)] + opens
    envs = [gym.make(ENV_ID, obstacles=[0, 1, 4], ground=ground).unwrapped for _ in range(4)]
    for i, env in enumerate(envs):
        batch.reset(i, 20 + i)
        env.reset(seed=20 + i)
    gait, moves, pushed_from_open = Gait(), 0, 0
    for t in range(150):
        if t in (10, 60, 110):
            pushed_from_open += int((batch.home == batch.open_group).sum())
            for i, env in enumerate(envs):
                qpos = batch.qpos[i].copy()
                qpos[0] += 10.0
                batch.set_state(i, qpos)
                env.data.qpos[0] += 10.0
        homes = batch.home.copy()
        actions = gait.act(None, batch.observations())
        rewards, done = batch.step(actions)
        moves += int((batch.home != homes).sum())
        for i, env in enumerate(envs):
            obs, reward, terminated, _, info = env.step(actions[i])
            assert np.array_equal(batch.observations()[i], obs)
            assert rewards[i] == reward and done[i] == terminated
            assert batch.section[i] == info["sections_passed"]
    assert moves >= 3
    if ground == "plane":
        assert pushed_from_open > 0
    with pytest.raises(ValueError):
        batch.qpos[0, 0] = 1.0  # the state is written through set_state


def test_one_model_per_obstacle_equals_one_model_for_all(agents):
    """``split=False`` (every obstacle in one model, as the env) gives the same episodes."""
    policy, roots = agents
    spec = EnvSpec(ENV_ID, {"obstacles": [0, 1, 4], "ground": "plane"}, max_steps=300)
    jobs = _jobs(roots[:4], 2)
    a = rollout(ObstacleBatchEnv(spec, 5), policy, jobs, OPTIONS)
    b = rollout(ObstacleBatchEnv(spec, 5, split=False), policy, jobs, OPTIONS)
    assert np.array_equal(a.returns, b.returns) and np.array_equal(a.lengths, b.lengths)
    assert np.array_equal(a.info, b.info)


def test_step_ids_steps_as_batch_step():
    """``step_ids`` (the batch's executor called without ``Batch.step``'s NumPy check of the
    ids) steps the given simulations as ``Batch.step`` does, bit for bit, and leaves the
    others; a batch without the executor attribute goes through ``Batch.step``; a failed
    simulation is reported through the batch's own check."""
    import mujoco
    import mujoco.batch

    from matpg.envs.obstacle_batch import step_ids

    env = ObstacleBatchEnv(SPEC, 8)
    model = env.groups[0].model
    rng = np.random.default_rng(3)
    ctrl = rng.uniform(-1, 1, (8, model.nu))
    qvel = rng.normal(0, 1, (8, model.nv))
    ids = np.array([1, 4, 5], np.int32)

    def stepped(step):
        batch = mujoco.batch.Batch(model, 8, nthread=1)
        batch.bind("qvel")[:] = qvel
        batch.bind("ctrl")[:] = ctrl
        before = batch.bind("qpos").copy()
        step(batch)
        return before, batch.bind("qpos").copy(), batch.bind("qvel").copy()

    want = stepped(lambda b: b.step(ids, nstep=5))
    got = stepped(lambda b: step_ids(b, ids, 5))
    for w, g in zip(want, got, strict=True):
        assert np.array_equal(w, g)
    others = np.setdiff1d(np.arange(8), ids)
    assert np.array_equal(got[1][others], got[0][others])
    assert not np.array_equal(got[1][ids], got[0][ids])

    class Public:  # a batch with Batch.step only
        def __init__(self, batch):
            self.inner = batch

        def step(self, ids, nstep):
            self.inner.step(ids, nstep=nstep)

    fallback = stepped(lambda b: step_ids(Public(b), ids, 5))
    for w, g in zip(want, fallback, strict=True):
        assert np.array_equal(w, g)

    class Failing:
        class _b:
            @staticmethod
            def step(ids, nstep, stage):
                return 1

        checked = []

        def _check(self, ids, nfail):
            self.checked.append((tuple(ids), nfail))
            raise mujoco.batch.SimulationError.__new__(mujoco.batch.SimulationError)

    with pytest.raises(mujoco.batch.SimulationError):
        step_ids(Failing(), ids, 5)
    assert Failing.checked == [((1, 4, 5), 1)]


@pytest.mark.parametrize("ground", ["reference", "plane"])
def test_engine_equals_gymnasium_environment_on_mujoco210_bodies(ground):
    """``capsule_inertia="mujoco210"`` (the EuroGP runs' MuJoCo 2.1.0 bodies): the engine
    (one model per obstacle, and the open ground's with the plane) plays the env's episodes
    bit for bit, and they are not the exact-inertia ones."""
    kwargs = {"obstacles": [0, 1, 4], "ground": ground, "capsule_inertia": "mujoco210"}
    spec = EnvSpec(ENV_ID, kwargs, max_steps=200)
    batch = ObstacleBatchEnv(spec, 2)
    exact = ObstacleBatchEnv(EnvSpec(ENV_ID, {**kwargs, "capsule_inertia": "exact"}, 200), 2)
    for g in batch.groups:
        assert g.model.body("torso").mass[0] != exact.groups[0].model.body("torso").mass[0]
    envs = [gym.make(ENV_ID, **kwargs).unwrapped for _ in range(2)]
    for i, env in enumerate(envs):
        batch.reset(i, 40 + i)
        exact.reset(i, 40 + i)
        env.reset(seed=40 + i)
    gait, differs = Gait(), False
    for _ in range(200):
        actions = gait.act(None, batch.observations())
        batch.step(actions)
        exact.step(actions)
        differs |= not np.array_equal(batch.observations(), exact.observations())
        for i, env in enumerate(envs):
            obs, *_ = env.step(actions[i])
            assert np.array_equal(batch.observations()[i], obs)
    assert differs
