"""Tests of the obstacle Half Cheetah benchmark (package ``obstacles``)."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import check_env

import obstacles
from obstacles import HalfCheetahObstaclesEnv, task
from obstacles.catalogue import CATALOGUE, NAMES, Obstacle, Part
from obstacles.layout import Layout
from obstacles.model import asset_path, build_xml
from tests.helpers import REFERENCE, needs_reference

REFERENCE_XML = REFERENCE / "half_cheetah_obstacles.xml"
needs_reference = needs_reference("half_cheetah_obstacles.xml")

# Where to put the cheetah (torso x = 0) relative to each obstacle so that it touches it.
TOUCHING_CENTRE = {0: 1.0, 1: 1.5, 2: 0.0, 3: 0.8, 4: 2.0}


def _reference_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(REFERENCE_XML))


def _teleport(env: HalfCheetahObstaclesEnv, x: float, z: float = 0.0, pitch: float = 0.0):
    """Put the torso at (x, z offset, pitch) at rest, then take one zero-torque step."""
    qpos = env.init_qpos.copy()
    qpos[0], qpos[1], qpos[2] = x, z, pitch
    env.set_state(qpos, np.zeros(env.model.nv))
    return env.step(np.zeros(6))


def _run_until_terminated(env: HalfCheetahObstaclesEnv, n: int) -> int | None:
    for t in range(n):
        if env.step(np.zeros(6))[2]:
            return t
    return None


# --- Gymnasium contract ---------------------------------------------------------------------


def test_check_env_and_spaces():
    env = gym.make(obstacles.ENV_ID)
    assert env.spec.max_episode_steps == 1000
    assert env.observation_space == gym.spaces.Box(-np.inf, np.inf, (19,), np.float64)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # infinite Box bounds are intended
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_same_seed_same_trajectory():
    runs = []
    for _ in range(2):
        env = gym.make(obstacles.ENV_ID)
        obs, info = env.reset(seed=123)
        env.action_space.seed(7)
        rows = [obs]
        for _ in range(60):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            rows.append(np.concatenate([obs, [reward, terminated, info["sections_passed"]]]))
        runs.append(np.concatenate(rows))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_rewards_and_sections_follow_the_documented_formulas():
    """An oracle outside the env (``test_same_seed_same_trajectory`` compares it with
    itself): the reward of every step from the env's own x before and after, and the
    section counter from the torso's x (section k spans [10 k, 10 (k + 1)), its obstacle
    centred in [10 k + 4, 10 k + 5])."""
    env = gym.make(obstacles.ENV_ID, forward_reward_weight=1.5, ctrl_cost_weight=0.1)
    core = env.unwrapped
    env.reset(seed=123)
    actions = np.random.default_rng(7).uniform(-0.3, 0.3, (70, 6))  # not enough to flip
    ctrl_costs = []
    for t, a in enumerate(actions):
        if t == 30:  # put the torso just before the first section's end, running forward
            qpos, qvel = core.data.qpos.copy(), core.data.qvel.copy()
            qpos[0], qvel[0] = 9.3, 6.0
            core.set_state(qpos, qvel)
        x_before = float(core.data.qpos[0])
        _, reward, terminated, _, info = env.step(a)
        x_after = float(core.data.qpos[0])
        ctrl = 0.1 * float(np.sum(a.astype(np.float64) ** 2))
        assert reward == pytest.approx(1.5 * (x_after - x_before) / core.dt - ctrl,
                                       rel=1e-12, abs=1e-12), t
        assert info["reward_ctrl"] == pytest.approx(-ctrl) and info["x_position"] == x_after
        ctrl_costs.append(ctrl)
        k = info["sections_passed"]
        assert k == int(np.floor(max(x_after, 0.0) / 10.0)), (t, x_after)
        assert 10 * k + 4.0 <= info["obstacle_centre"] <= 10 * k + 5.0, (t, k)
        assert not terminated
    assert min(ctrl_costs) > 0  # the control cost was there to be subtracted
    assert info["sections_passed"] == 1  # and the first section's end was passed


def test_pickle_round_trip():
    env = HalfCheetahObstaclesEnv(obstacles=["wall", "jump"], ordered=True, ctrl_cost_weight=0.1)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.obstacles == (0, 2) and clone._ordered and clone._ctrl_cost_weight == 0.1
    for e in (env, clone):
        e.reset(seed=5)
    actions = np.random.default_rng(0).uniform(-1, 1, (20, 6))
    for a in actions:
        np.testing.assert_array_equal(env.step(a)[0], clone.step(a)[0])


def test_info_keys_same_at_reset_and_step():
    env = HalfCheetahObstaclesEnv()
    _, reset_info = env.reset(seed=0)
    step_info = env.step(np.zeros(6))[4]
    assert set(reset_info) == set(step_info)
    assert {"obstacle", "sections_passed", "x_position"} <= set(step_info)


# --- model ----------------------------------------------------------------------------------


def _placed_geoms(model: mujoco.MjModel, geoms) -> np.ndarray:
    """Each geom's type, world position, size, world orientation, friction and solver
    parameters after ``mj_kinematics``, sorted: the surfaces the cheetah meets."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    rows = [(int(model.geom_type[g]), *data.geom_xpos[g], *model.geom_size[g],
             *data.geom_xmat[g], *model.geom_friction[g], *model.geom_solref[g],
             *model.geom_solimp[g], model.geom_margin[g], int(model.geom_condim[g]))
            for g in geoms]
    return np.array(sorted(rows))


def _centre_of(model: mujoco.MjModel, layout: Layout, index: int) -> np.ndarray:
    """Where obstacle ``index`` is placed: its body's position, or its world geoms' offset
    from their parts' positions (the same for all of them)."""
    if not layout.world:
        return np.array(model.body_pos[layout.body_ids[index]])
    mine = layout.geom_owner == index % len(layout.body_ids)
    offsets = model.geom_pos[layout.geom_ids[mine]] - layout.geom_local[mine]
    np.testing.assert_allclose(offsets, offsets[:1].repeat(len(offsets), 0), rtol=0, atol=1e-12)
    return offsets[0]


@needs_reference
@pytest.mark.parametrize("index", range(5))
@pytest.mark.parametrize("bodies", [True, False])
def test_geometry_matches_reference(index, bodies):
    """Placed at the same centre, the obstacle's surfaces are the reference's (both
    layouts: static bodies, world geoms)."""
    c = 23.75
    ref = _reference_model()
    for suffix in ("", "-ground"):
        ref.body(f"obstacle{index}{suffix}").pos[:] = (c, 0.0, 0.0)
    ref_bodies = [ref.body(f"obstacle{index}{suffix}").id for suffix in ("", "-ground")]
    ref_geoms = np.flatnonzero(np.isin(ref.geom_bodyid, ref_bodies))
    ours = mujoco.MjModel.from_xml_string(build_xml([index], bodies=bodies))
    layout = Layout.from_model(ours)
    assert layout.world is not bodies
    task.place_obstacles(layout.model_arrays(ours), layout, index, c)
    a, b = _placed_geoms(ours, layout.geoms_of(ours, index)), _placed_geoms(ref, ref_geoms)
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


@needs_reference
def test_masses_match_reference():
    ref, ours = _reference_model(), mujoco.MjModel.from_xml_path(str(asset_path()))
    for field in ("body_mass", "body_inertia", "body_ipos", "body_iquat"):
        np.testing.assert_array_equal(
            getattr(ours, field)[1:8], getattr(ref, field)[1:8], err_msg=field
        )
    # As static bodies, the five obstacles bring the total back to the reference's 14 kg; as
    # world geoms (the packaged asset) they weigh nothing, and the cheetah is unchanged.
    bodies = mujoco.MjModel.from_xml_string(build_xml(bodies=True))
    assert bodies.body_mass.sum() == pytest.approx(ref.body_mass.sum(), abs=1e-12)
    assert bodies.body_mass.sum() == pytest.approx(14.0, abs=1e-12)
    assert ours.nbody == 8
    assert ours.body_mass.sum() == pytest.approx(bodies.body_mass[1:8].sum(), abs=1e-12)


def test_asset_is_generated_and_loads_without_warnings(capfd):
    text = asset_path().read_text()
    assert text == build_xml(), "regenerate with obstacles.model.write_asset()"
    assert "settotalmass" not in text
    capfd.readouterr()
    mujoco.MjModel.from_xml_path(str(asset_path()))
    captured = capfd.readouterr()
    assert "WARNING" not in captured.out + captured.err


def _trajectory(model: mujoco.MjModel, place, actions: np.ndarray) -> np.ndarray:
    place(model)
    data = mujoco.MjData(model)
    rows = []
    for a in actions:
        data.ctrl[:] = a
        mujoco.mj_step(model, data, 5)
        rows.append(np.concatenate([data.qpos, data.qvel]))
    return np.array(rows)


@pytest.mark.parametrize("index", range(5))
def test_optimisation_keeps_trajectories(index):
    """Cheetah touching an active obstacle: same bits with and without the optimisation,
    and (unoptimised) the same bits as the reference XML."""
    c = TOUCHING_CENTRE[index]
    actions = np.random.default_rng(index).uniform(-1, 1, (120, 6))
    plain = mujoco.MjModel.from_xml_string(build_xml(optimise=False))
    fast = mujoco.MjModel.from_xml_string(build_xml([index]))

    def place(m):
        layout = Layout.from_model(m)
        task.place_obstacles(layout.model_arrays(m), layout, index, c)

    assert Layout.from_model(fast).world and not Layout.from_model(plain).world

    a = _trajectory(plain, place, actions)
    b = _trajectory(fast, place, actions)
    np.testing.assert_array_equal(a, b)
    if REFERENCE_XML.exists():

        def place_reference(m):
            for suffix in ("", "-ground"):
                m.body(f"obstacle{index}{suffix}").pos[:] = (c, 0.0, 0.0)

        np.testing.assert_array_equal(a, _trajectory(_reference_model(), place_reference, actions))


def _boxes_contain(outer: np.ndarray, inner: np.ndarray) -> bool:
    """Whether the (centre, half-size) boxes ``outer`` hold the boxes ``inner``."""
    return bool((outer[..., :3] - outer[..., 3:] <= inner[..., :3] - inner[..., 3:]).all()
                and (outer[..., :3] + outer[..., 3:] >= inner[..., :3] + inner[..., 3:]).all())


def test_refitted_world_tree_holds_every_geom():
    """After placing world geoms, every leaf box of the world body's tree holds its geom's
    box at the geom's new pose, and every inner box holds its children (both refits: one
    obstacle moved as a whole, five moved apart)."""
    rng = np.random.default_rng(3)
    for listed, order in (([3], [3, 3]), (None, [0, 1, 2, 3, 4, 2])):
        model = mujoco.MjModel.from_xml_string(build_xml(listed))
        layout = Layout.from_model(model)
        adr, num = model.body_bvhadr[0], model.body_bvhnum[0]
        children, nodeid = model.bvh_child[adr:adr + num], model.bvh_nodeid[adr:adr + num]
        for index in order:
            task.place_obstacles(layout.model_arrays(model), layout, index, rng.uniform(0, 200))
            data = mujoco.MjData(model)
            mujoco.mj_kinematics(model, data)
            boxes = model.bvh_aabb[adr:adr + num]
            for node, (first, second) in enumerate(children):
                if first < 0:
                    g = nodeid[node]
                    rot = data.geom_xmat[g].reshape(3, 3)
                    box = np.concatenate([data.geom_xpos[g] + rot @ model.geom_aabb[g, :3],
                                          np.abs(rot) @ model.geom_aabb[g, 3:]])
                    assert _boxes_contain(boxes[node] + [0, 0, 0, 1e-9, 1e-9, 1e-9], box), node
                else:
                    assert _boxes_contain(boxes[node], boxes[[first, second]]), node


@pytest.mark.parametrize("index", [0, 4])
def test_moving_world_geoms_needs_the_refit(index):
    """The tree is what would go wrong: world geoms moved through ``geom_pos`` alone, the
    cheetah on the obstacle's ground falls through it; refitted, its trajectory is the
    static bodies' (the layout the reference uses), bit for bit."""
    c = TOUCHING_CENTRE[index] + 40.0
    actions = np.random.default_rng(index).uniform(-1, 1, (60, 6))
    bodies = mujoco.MjModel.from_xml_string(build_xml([index], bodies=True))
    world = mujoco.MjModel.from_xml_string(build_xml([index]))
    stale = mujoco.MjModel.from_xml_string(build_xml([index]))

    def place(m):
        layout = Layout.from_model(m)
        task.place_obstacles(layout.model_arrays(m), layout, index, c)

    def place_without_refit(m):
        layout = Layout.from_model(m)
        arrays = {"geom_pos": m.geom_pos, "bvh_aabb": m.bvh_aabb.copy()}
        task.place_obstacles(arrays, layout, index, c)

    rows = {}
    for name, m in (("bodies", bodies), ("world", world), ("stale", stale)):
        (place if m is not stale else place_without_refit)(m)
        data = mujoco.MjData(m)
        data.qpos[0] = c - TOUCHING_CENTRE[index]
        out = []
        for a in actions:
            data.ctrl[:] = a
            mujoco.mj_step(m, data, 5)
            out.append(np.concatenate([data.qpos, data.qvel]))
        rows[name] = np.array(out)
    np.testing.assert_array_equal(rows["world"], rows["bodies"])
    assert rows["stale"][-1, 1] < rows["bodies"][-1, 1] - 0.5  # fell through the ground


def test_sixth_obstacle_is_data():
    ditch = Obstacle(
        "ditch",
        (
            Part("ground_back", "box", (10.0, 0.5, 0.1), (-11.5, 0.0, -0.4), ground=True),
            Part("ground_front", "box", (10.0, 0.5, 0.1), (11.5, 0.0, -0.4), ground=True),
        ),
    )
    catalogue = CATALOGUE + (ditch,)
    env = HalfCheetahObstaclesEnv(obstacles=["ditch"], catalogue=catalogue)
    obs, info = env.reset(seed=0)
    assert obs[17] == 5 and info["obstacle"] == 5
    _teleport(env, env.obstacle_centre)  # in the 3 m ditch: falls
    assert _run_until_terminated(env, 40) is not None


# --- behaviour ------------------------------------------------------------------------------


def test_sections_advance_at_the_right_x():
    env = HalfCheetahObstaclesEnv()
    obs, info = env.reset(seed=3)
    assert info["sections_passed"] == 0 and 4.0 <= info["obstacle_centre"] <= 5.0
    k = 0
    for target in [9.9, 10.2, 19.5, 20.0, 45.3, 47.0, 99.0, 131.0, 180.5]:
        obs, _, _, _, info = _teleport(env, target)
        x = info["x_position"]
        k_expected = int(np.floor(x / 10.0))
        assert info["sections_passed"] == k_expected, (target, x)
        k = k_expected
        c = info["obstacle_centre"]
        assert 10 * k + 4.0 <= c <= 10 * k + 5.0
        assert obs[17] == info["obstacle"] in range(5)
        assert obs[18] == pytest.approx(c - x, abs=1e-12)
        # The active obstacle is at the centre, the others parked.
        np.testing.assert_allclose(_centre_of(env.model, env.layout, info["obstacle"]),
                                   [c, 0, 0], rtol=0, atol=1e-12)
        for other in set(range(5)) - {info["obstacle"]}:
            assert _centre_of(env.model, env.layout, other)[0] <= -1000.0


def test_centres_and_uniform_draws():
    rng = seeding.np_random(0)[0]
    draws = [task.draw_section(rng, k, (0, 1, 2, 3, 4)) for k in range(2000)]
    centres = np.array([c for _, c in draws])
    k = np.arange(2000)
    assert np.all((centres >= 10 * k + 4) & (centres <= 10 * k + 5))
    counts = np.bincount([i for i, _ in draws], minlength=5)
    assert counts.min() > 340  # uniform: 400 each


def test_jump_gap_ends_the_episode():
    env = HalfCheetahObstaclesEnv(obstacles=["jump"])
    env.reset(seed=0)
    c = env.obstacle_centre
    _teleport(env, c - 3.0)  # on the approach: stands
    assert _run_until_terminated(env, 40) is None
    _teleport(env, c + 2.25)  # above the gap (c + 1.48 .. c + 3)
    assert _run_until_terminated(env, 40) is not None
    assert env.data.qpos[1] < -task.MAX_DROP


def test_stairs_hole_ends_the_episode():
    env = HalfCheetahObstaclesEnv(obstacles=["stairs"])
    env.reset(seed=0)
    c = env.obstacle_centre
    _teleport(env, c + 2.8)  # on the landing: stands
    assert _run_until_terminated(env, 40) is None
    # The cheetah is longer than the 0.5 m hole (c - 0.2 .. c + 0.3): drop it in nose down,
    # already half inside.
    _teleport(env, c + 0.05, z=-1.7, pitch=np.pi / 2)
    assert _run_until_terminated(env, 40) is not None
    assert env.data.qpos[1] < -task.MAX_DROP


@pytest.mark.parametrize("pitch", [2.6, -2.6, 3.1])
def test_flipping_over_ends_the_episode(pitch):
    env = HalfCheetahObstaclesEnv(obstacles=["wall"])
    env.reset(seed=0)
    assert _teleport(env, -2.0, pitch=pitch)[2]
    assert not _teleport(env, -2.0, pitch=0.3)[2]


def test_ordered_sequence():
    env = HalfCheetahObstaclesEnv(obstacles=["stairs", "wall", "maze"], ordered=True)
    _, info = env.reset(seed=1)
    seen = [info["obstacle"]]
    for k in range(1, 7):
        seen.append(_teleport(env, 10.0 * k + 0.5)[4]["obstacle"])
    assert seen == [3, 0, 4, 3, 0, 4, 3]


def test_no_obstacles():
    env = HalfCheetahObstaclesEnv(obstacles=[])
    obs, info = env.reset(seed=0)
    assert obs[17] == -1 and obs[18] == 0 and info["obstacle"] == -1
    assert _run_until_terminated(env, 30) is None  # flat ground under the cheetah
    for x in [10.5, 33.0]:
        obs, _, terminated, _, info = _teleport(env, x)
        assert obs[17] == -1 and obs[18] == 0 and not terminated
        assert info["sections_passed"] == int(x // 10)
        assert _run_until_terminated(env, 20) is None


def test_observation_layout():
    env = HalfCheetahObstaclesEnv()
    obs, _ = env.reset(seed=2)
    np.testing.assert_array_equal(obs[:8], env.data.qpos[1:9])
    np.testing.assert_array_equal(obs[8:17], env.data.qvel)
    assert obs[17] == env.obstacle_index
    assert obs[18] == env.obstacle_centre - env.data.qpos[0]


def test_reset_noise_ranges():
    env = HalfCheetahObstaclesEnv()
    for seed in range(20):
        env.reset(seed=seed)
        assert np.all(np.abs(env.data.qpos - env.init_qpos) <= 0.1)
        assert np.all((env.data.qvel >= 0) & (env.data.qvel <= 0.1))


# --- the array functions an engine uses -----------------------------------------------------


def test_engine_reproduces_env_bit_for_bit():
    """A hand-written engine over the task functions gives the env's observations."""
    seed, lst = 11, (0, 2, 3)
    env = HalfCheetahObstaclesEnv(obstacles=lst)
    env_obs = [env.reset(seed=seed)[0]]
    actions = np.random.default_rng(1).uniform(-1, 1, (40, 6))
    env_rows = []
    for t, a in enumerate(actions):
        if t in (10, 25):  # teleports force section changes
            q = env.data.qpos.copy()
            q[0] += 12.0
            env.set_state(q, env.data.qvel.copy())
        obs, reward, terminated, _, _ = env.step(a)
        env_rows.append(np.concatenate([obs, [reward, terminated]]))

    model = mujoco.MjModel.from_xml_string(build_xml(lst))
    layout = Layout.from_model(model)
    data = mujoco.MjData(model)
    rng = seeding.np_random(seed)[0]
    qpos, qvel, index, centre = task.reset_episode(
        rng, model.qpos0.copy(), np.zeros(model.nv), 0.1, lst
    )
    section, index, centre = np.zeros(1, int), np.array([index]), np.array([centre])
    task.place_obstacles(layout.model_arrays(model), layout, index[0], centre[0])
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)
    first = task.observe(data.qpos, data.qvel, index[0], centre[0])
    np.testing.assert_array_equal(first, env_obs[0])
    for t, a in enumerate(actions):
        if t in (10, 25):
            data.qpos[0] += 12.0
            mujoco.mj_forward(model, data)
        x_before = data.qpos[0]
        data.ctrl[:] = a
        mujoco.mj_step(model, data, 5)
        if task.advance_sections(data.qpos[:1], [rng], lst, False, section, index, centre)[0]:
            task.place_obstacles(layout.model_arrays(model), layout, index[0], centre[0])
        obs = task.observe(data.qpos, data.qvel, index[0], centre[0])
        reward = task.reward_terms(x_before, data.qpos[0], a, 0.05)[0]
        done = task.terminated(data.qpos)
        np.testing.assert_array_equal(np.concatenate([obs, [reward, done]]), env_rows[t])
    assert section[0] == 2


def test_batched_functions_match_single():
    model = mujoco.MjModel.from_xml_string(build_xml())
    layout = Layout.from_model(model)
    rng = np.random.default_rng(0)
    n = 4
    qpos, qvel = rng.normal(size=(n, 9)), rng.normal(size=(n, 9))
    index, centre = np.array([0, 4, -1, 2]), np.array([4.5, 14.2, 25.0, 3.3])
    obs = task.observe(qpos, qvel, index, centre)
    for i in range(n):
        np.testing.assert_array_equal(obs[i], task.observe(qpos[i], qvel[i], index[i], centre[i]))
    assert obs[2, 18] == 0.0
    qpos[1, 2], qpos[3, 1] = 2.7, -5.5
    np.testing.assert_array_equal(task.terminated(qpos), [task.terminated(q) for q in qpos])
    assert task.terminated(qpos)[[1, 3]].all()
    for bodies in (True, False):
        model = mujoco.MjModel.from_xml_string(build_xml(bodies=bodies))
        layout = Layout.from_model(model)
        batched = {name: np.repeat(a[None], n, axis=0)
                   for name, a in layout.model_arrays(model).items()}
        index[2] = 1  # the full model has no flat ground
        some = np.array([True, True, False, True])
        task.place_obstacles(batched, layout, index, centre, ids=some)
        for i in (0, 1, 3):
            single = {name: a.copy() for name, a in layout.model_arrays(model).items()}
            task.place_obstacles(single, layout, index[i], centre[i])
            for name in layout.fields:
                np.testing.assert_array_equal(batched[name][i], single[name])
        for name, a in layout.model_arrays(model).items():
            np.testing.assert_array_equal(batched[name][2], a)
    # Sections: per-simulation generators, only crossing simulations draw.
    section, idx, cen = np.zeros(3, int), np.zeros(3, int), np.zeros(3)
    rngs = [seeding.np_random(s)[0] for s in range(3)]
    x = np.array([9.0, 10.0, 35.0])
    changed = task.advance_sections(x, rngs, (0, 1), False, section, idx, cen)
    np.testing.assert_array_equal(changed, [False, True, True])
    np.testing.assert_array_equal(section, [0, 1, 3])
    assert 34.0 <= cen[2] <= 35.0


def test_names():
    assert NAMES == ("wall", "down", "jump", "stairs", "maze")
    assert obstacles.index_of("Maze") == 4
    with pytest.raises(ValueError):
        HalfCheetahObstaclesEnv(obstacles=["ditch"])


# --- rendering ------------------------------------------------------------------------------


def test_render_obstacles(tmp_path):
    code = (
        "import sys; from obstacles.render import render_obstacles; "
        "print('\\n'.join(map(str, render_obstacles(sys.argv[1], 160, 90))))"
    )
    errors = []
    for backend in ("egl", "osmesa"):
        result = subprocess.run(
            [sys.executable, "-c", code, str(tmp_path)],
            env={**os.environ, "MUJOCO_GL": backend},
            capture_output=True,
            text=True,
            timeout=120,
        )
        if result.returncode == 0:
            break
        errors.append(f"{backend}: {result.stderr.strip().splitlines()[-1:]}")
    else:
        pytest.skip(f"no headless GL backend works: {errors}")
    paths = [Path(p) for p in result.stdout.split()]
    assert [p.name for p in paths] == [f"{i}_{n}.png" for i, n in enumerate(NAMES)]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 1000


def test_xml_file_argument():
    env = HalfCheetahObstaclesEnv(obstacles=["down"], xml_file=str(asset_path()))
    obs, _ = env.reset(seed=0)
    assert obs[17] == 1 and env.model.nbody == 8  # world, cheetah; obstacles are world geoms
    with pytest.raises(ValueError, match="flat_ground"):
        HalfCheetahObstaclesEnv(obstacles=[], xml_file=str(asset_path()))


def test_an_index_names_an_obstacle_of_the_registry_only():
    assert obstacles.index_of(0) == 0 and obstacles.index_of(4) == 4
    for bad in (5, -1):  # the built-in registry holds indices 0..4
        with pytest.raises(ValueError, match=r"Obstacle index must be in \[0, 5\), found"):
            obstacles.index_of(bad)
