"""The floor plane of ``ground="plane"``: a plane only where the reference's ground within
the cheetah's reach is exactly flat, the same episodes in the env and the engine."""

import re

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import obstacles  # noqa: F401  (registers the environment)
from matpg import kernels
from matpg.envs.batch import EnvSpec
from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from obstacles import task
from obstacles.catalogue import (
    CATALOGUE,
    FLAT_GROUND,
    GROUND_Z,
    flat_intervals,
    interval_union,
    is_flat,
)
from obstacles.floor import (
    MARGIN,
    OPEN,
    PIECES,
    PLANE,
    FloorTable,
    arm,
    cheetah_reach,
    ground_check,
    on_flat,
    on_flat_one,
    part_span,
    set_floor,
)
from obstacles.layout import Layout
from obstacles.model import body_name, build_xml
from tests.envs.test_obstacle_engine import Gait

EXPECTED = {  # by hand from the ground pieces in obstacles/catalogue.py
    "wall": [(-50, 50)],  # one 100 m piece; the wall itself is not a ground piece
    "down": [(-50, 50)],
    "jump": [(-25, -1), (3, 25)],  # back ground + approach; landing + front (the gap between)
    "stairs": [(-23, -1.8), (0.3, 23)],  # up to the first hole; from the landing on
    "maze": [(-25, -2.6), (4.27, 25)],  # up to the ledge; from the exit on
    "flat": [(-50, 50)],
}


@pytest.mark.parametrize("obstacle", [*CATALOGUE, FLAT_GROUND], ids=lambda o: o.name)
def test_flat_intervals_by_hand(obstacle):
    np.testing.assert_allclose(flat_intervals(obstacle), EXPECTED[obstacle.name], atol=1e-12)


def _without_flat_pieces(xml: str, model: mujoco.MjModel) -> str:
    """The XML with the flat ground pieces' geoms deleted (the floor plane stays)."""
    layout = Layout.from_model(model)
    for g in layout.flat_geoms:
        name = model.geom(int(g)).name
        xml, n = re.subn(rf'\s*<geom name="{re.escape(name)}"[^>]*/>', "", xml)
        assert n == 1
    return xml


@pytest.mark.parametrize("index", range(len(CATALOGUE)))
def test_plane_is_the_same_surface_above_flat_intervals(index):
    """Rays in the reference model (obstacle at c) and in the same model with the plane
    instead of the flat ground pieces: straight down from 3 m and along x at several
    heights, anywhere above a flat interval, they hit at the same distance."""
    c = 4.5
    xml = build_xml([index], floor=True)
    ref = mujoco.MjModel.from_xml_string(xml)
    assert len(Layout.from_model(ref).flat_geoms) == sum(map(is_flat, CATALOGUE[index].parts))
    # mj_ray skips invisible geoms: make the plane visible for it.
    plane = mujoco.MjModel.from_xml_string(
        _without_flat_pieces(xml, ref).replace('rgba="0 0 0 0"', 'rgba="1 1 1 1"'))
    ref = mujoco.MjModel.from_xml_string(build_xml([index]))
    hits = []
    for model in (ref, plane):
        placing = Layout.from_model(model)
        task.place_obstacles(placing.model_arrays(model), placing, index, c)
        data = mujoco.MjData(model)
        data.qpos[1] = 100.0  # the cheetah out of the rays' way
        mujoco.mj_forward(model, data)
        geomid = np.zeros(1, np.int32)
        out = []
        for lo, hi in flat_intervals(CATALOGUE[index]):
            lo, hi = max(lo, -20.0), min(hi, 20.0)
            for x in np.linspace(lo + 1e-6, hi - 1e-6, 300):
                out.append(mujoco.mj_ray(model, data, np.array([c + x, 0.0, 3.0]),
                                         np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid))
            for z in (GROUND_Z + 1e-4, GROUND_Z + 0.05, GROUND_Z + 0.3, GROUND_Z + 2.0):
                for direction in (1.0, -1.0):
                    start = c + (lo + 1e-6 if direction > 0 else hi - 1e-6)
                    d = mujoco.mj_ray(model, data, np.array([start, 0.0, z]),
                                      np.array([direction, 0.0, 0.0]), None, 1, -1, geomid)
                    out.append(min(d, hi - lo) if d >= 0 else hi - lo)
        hits.append(np.array(out))
    np.testing.assert_allclose(hits[1], hits[0], rtol=0, atol=1e-9)
    assert (hits[0] > 0).all()


def test_plane_contacts_equal_the_flat_piece_contacts():
    """Random poses of the cheetah pressed 0-1 cm into the Wall's ground piece: with the
    plane instead, the same contacts (count, positions, depths; normals up to their sign,
    which follows the order of the two geoms), to round-off."""
    model = mujoco.MjModel.from_xml_string(build_xml([0], floor=True))
    layout = Layout.from_model(model)
    arm(model, layout)
    task.place_obstacles(layout.model_arrays(model), layout, 0, 20.0)  # the wall far away
    data = mujoco.MjData(model)
    torso = model.body("torso").id
    cheetah = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0
               and model.body_rootid[model.geom_bodyid[g]] == torso]
    rng = np.random.default_rng(0)
    touching = 0
    for _ in range(500):
        data.qpos[:] = 0.0
        data.qpos[0] = rng.uniform(-2, 2)
        data.qpos[2] = rng.uniform(-3.1, 3.1)
        data.qpos[3:] = rng.uniform(-1, 1, model.nq - 3)
        mujoco.mj_kinematics(model, data)
        lowest = min(data.geom_xpos[g][2] - abs(data.geom_xmat[g][8]) * model.geom_size[g][1]
                     - model.geom_size[g][0] for g in cheetah)
        data.qpos[1] = GROUND_Z - lowest - rng.uniform(0, 0.01)
        mujoco.mj_kinematics(model, data)
        found = []
        for flat in (False, True):
            set_floor(model.geom_conaffinity, layout, flat)
            mujoco.mj_collision(model, data)
            c = data.contact
            order = np.lexsort(c.pos[:data.ncon].T)
            found.append((c.pos[order].copy(), c.dist[order].copy(), c.frame[order, :3].copy()))
        (pa, da, na), (pb, db, nb) = found
        assert len(pa) == len(pb)
        touching += len(pa) > 0
        np.testing.assert_allclose(pb, pa, rtol=0, atol=1e-12)
        np.testing.assert_allclose(db, da, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.abs(nb), np.abs(na), rtol=0, atol=1e-12)
    assert touching == 500


def test_reach_bounds_every_pose():
    model = mujoco.MjModel.from_xml_string(build_xml([0]))
    reach = cheetah_reach(model)
    assert 1.2 < reach < 1.5
    data = mujoco.MjData(model)
    torso = model.body("torso").id
    cheetah = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0
               and model.body_rootid[model.geom_bodyid[g]] == torso]
    assert len(cheetah) == 8
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(2000):
        data.qpos[:] = 0.0
        data.qpos[2:] = rng.uniform(-3.2, 3.2, model.nq - 2)  # beyond the joint ranges too
        mujoco.mj_kinematics(model, data)
        for g in cheetah:
            d = np.linalg.norm(data.geom_xpos[g] - data.xpos[torso]) + model.geom_rbound[g]
            worst = max(worst, d)
    assert worst <= reach
    assert worst > 0.9 * reach  # and not loose


def _extent(model, data):
    """x extent and lowest point of the cheetah's geoms (bounding spheres)."""
    torso = model.body("torso").id
    gs = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0
          and model.body_rootid[model.geom_bodyid[g]] == torso]
    x = data.geom_xpos[gs, 0]
    r = model.geom_rbound[gs]
    return (x - r).min(), (x + r).max()


@pytest.mark.parametrize("index", range(len(CATALOGUE)))
def test_plane_steps_never_leave_the_flat_ground(index):
    """Every step taken on the plane ends with the whole cheetah still above a flat
    interval (so the boxes it replaced could not have been touched) and the torso above
    the ground; the plane is used on most steps away from the obstacle."""
    intervals = flat_intervals(CATALOGUE[index])
    gait, flat_steps = Gait(), 0
    for seed in range(6):
        env = gym.make(ENV_ID, obstacles=[index], ground="plane", max_episode_steps=300).unwrapped
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for t in range(300):
            was_flat = bool(env._flat[0])
            section = env.sections_passed
            action = gait.act(None, obs[None])[0] if seed % 2 else rng.uniform(-1, 1, 6)
            obs, _, term, _, _ = env.step(action)
            if was_flat and env.sections_passed == section:
                flat_steps += 1
                lo, hi = _extent(env.model, env.data)
                c = env.obstacle_centre
                assert any(a <= lo - c and hi - c <= b for a, b in intervals), (seed, t)
                assert env.data.qpos[1] + 0.7 >= GROUND_Z
            if term:
                break
    assert flat_steps > 300


@pytest.mark.parametrize("body", [None, "thigh,1.2"])
def test_plane_engine_equals_plane_environment(body):
    """The engine (open ground on a model of its own) plays the Gymnasium env's episodes,
    for the classic body and a body variant (the open model is scaled as the others)."""
    kwargs = {"ground": "plane"} if body is None else {"ground": "plane", "body": body}
    spec = EnvSpec(ENV_ID, {"obstacles": [0, 1, 2, 3, 4], **kwargs}, max_steps=300)
    gait = Gait()
    seeds = np.arange(10, dtype=np.int64)
    options = [None, {"obstacles": [2]}, {"obstacles": [3, 4]}, {"obstacles": [1]}]
    tasks = np.arange(10, dtype=np.int32) % 4
    jobs = Jobs(np.zeros(10, np.int32), seeds, tasks, np.full(10, -1, np.int32))
    batch = ObstacleBatchEnv(spec, 4)
    homes = []  # where each simulation stepped: its section's model or the open ground's
    step = batch.step

    def counted_step(actions, active=None):
        homes.append(batch.home.copy())
        return step(actions, active)

    batch.step = counted_step
    res = rollout(batch, gait, jobs, options)
    homes = np.array(homes)
    on_open = homes == batch.open_group
    assert batch.open_group == 5 and 0.2 < on_open.mean() < 0.9
    assert ((~on_open[1:]) & on_open[:-1]).any()  # some leave the open ground mid-episode
    used = 0
    for k, seed in enumerate(seeds):
        env = gym.make(ENV_ID, max_episode_steps=300, **kwargs)
        obs, _ = env.reset(seed=int(seed), options=options[tasks[k]])
        total, steps = 0.0, 0
        while True:
            obs, r, term, trunc, _ = env.step(gait.act(None, obs[None, :])[0])
            used += bool(env.unwrapped._flat[0])
            total, steps = total + r, steps + 1
            if term or trunc:
                break
        assert res.lengths[k] == steps
        assert res.returns[k] == total
        assert res.info[k] == env.unwrapped.sections_passed
    assert used > 0


# The observation is unbounded on purpose (the obstacle distance); the checker says so.
@pytest.mark.filterwarnings(
    "ignore:.*A Box observation space (minimum|maximum) value is:UserWarning")
def test_plane_env_passes_check_env_and_switches_the_floor():
    env = gym.make(ENV_ID, obstacles=[2], ground="plane").unwrapped
    check_env(env, skip_render_check=True)
    layout, model = env.layout, env.model
    assert layout.floor_geom >= 0 and model.geom_group[layout.floor_geom] == 3
    assert model.geom_rgba[layout.floor_geom][3] == 0  # never drawn
    jump, ramp = layout.body_ids[2], model.geom("obstacle2_ramp").id
    assert len(layout.flat_geoms) == 4 and ramp not in layout.flat_geoms
    env.reset(seed=0)
    assert env._flat[0]  # the start is far from the ramp
    assert model.geom_conaffinity[layout.floor_geom] == 1
    assert (model.geom_conaffinity[layout.flat_geoms] == 0).all()
    assert model.geom_conaffinity[ramp] == 1  # the obstacle's own parts always collide
    assert model.body_pos[jump][0] == env.obstacle_centre  # in place (drawn) all along
    for _ in range(200):  # the fixed gait reaches the ramp: the floor goes off again
        env.step(Gait().act(None, env._get_obs()[None])[0])
        if not env._flat[0]:
            break
    assert not env._flat[0]
    assert model.geom_conaffinity[layout.floor_geom] == 0
    assert (model.geom_conaffinity[layout.flat_geoms] == 1).all()
    assert model.geom_conaffinity[ramp] == 1
    assert model.body_pos[jump][0] == env.obstacle_centre


def test_compiled_floor_is_inert_until_armed():
    """The model as compiled steps like the reference's (the plane collides with nothing);
    armed and switched on, with the ground off, the cheetah stands on the plane alone."""
    ref = mujoco.MjModel.from_xml_string(build_xml([1]))
    model = mujoco.MjModel.from_xml_string(build_xml([1], floor=True))
    layout = Layout.from_model(model)
    for m in (ref, model):
        placing = Layout.from_model(m)
        task.place_obstacles(placing.model_arrays(m), placing, 1, 4.5)
    finals = []
    for m in (ref, model):
        d = mujoco.MjData(m)
        mujoco.mj_step(m, d, 300)
        finals.append(d.qpos.copy())
    np.testing.assert_array_equal(finals[0], finals[1])
    arm(model, layout)
    set_floor(model.geom_conaffinity, layout, True)
    d = mujoco.MjData(model)
    mujoco.mj_step(model, d, 300)
    assert d.ncon > 0 and not np.isin(d.contact.geom[:d.ncon], layout.flat_geoms).any()
    assert abs(d.qpos[1] - finals[0][1]) < 1e-6  # the same height, on the plane
    set_floor(model.geom_conaffinity, layout, False)
    set_floor(model.geom_conaffinity, layout, True)  # idempotent switches
    assert model.geom_conaffinity[layout.floor_geom] == 1


def test_on_flat_rules():
    model = mujoco.MjModel.from_xml_string(build_xml([2], floor=True))
    table = FloorTable.build(model, CATALOGUE, 0.05)
    reach = table.reach
    qpos, qvel = np.zeros((5, model.nq)), np.zeros((5, model.nv))
    c = np.full(5, 4.5)
    end = 4.5 - 1.0  # the Jump's approach ends 1 m before its centre
    qpos[:, 0] = [0.0, end - reach - 0.25 - 0.01, end - reach - 0.2, 0.0, np.nan]
    qpos[3, 1] = GROUND_Z - 0.7 - 0.01  # torso below the ground surface
    jump = np.full(5, 2)
    flat = on_flat(qpos, qvel, jump, c, table)
    assert flat.tolist() == [True, True, False, False, False]
    qvel[1, 0] = 1.0  # the margin grows with the speed: 0.1 m more at 1 m/s
    assert not on_flat(qpos[1:2], qvel[1:2], jump[:1], c[:1], table)[0]
    qvel[1, 0] = -1.0  # whichever the direction
    assert not on_flat(qpos[1:2], qvel[1:2], jump[:1], c[:1], table)[0]
    # Index -1 (no obstacle) uses the flat ground's row; the Wall is all ground piece.
    assert on_flat(qpos[2:3], qvel[2:3], np.full(1, -1), c[:1], table)[0]
    assert on_flat(qpos[2:3], qvel[2:3], np.zeros(1, np.int64), c[:1], table)[0]


def test_on_flat_one_and_the_kernel_equal_on_flat():
    """The scalar versions (the Gymnasium env's, and ground_check's) and the engine's kernel
    give on_flat's answer on random states, interval ends included; the kernel's open
    ground is ground_check's."""
    model = mujoco.MjModel.from_xml_string(build_xml(None, floor=True))
    table = FloorTable.build(model, CATALOGUE, 0.05)
    rng = np.random.default_rng(1)
    n = 5000
    qpos, qvel = np.zeros((n, model.nq)), np.zeros((n, model.nv))
    index = rng.integers(-1, 5, n)
    centre = rng.uniform(4, 45, n)
    qpos[:, 0] = centre + rng.uniform(-30, 30, n)
    qpos[:, 1] = rng.uniform(-1.2, 0.3, n)
    qvel[:, 0] = rng.normal(0, 8, n)
    # Some states exactly at an interval's end, some just within reach of a part.
    r = table.reach + 0.25 + table.window * np.abs(qvel[:, 0])
    ends = table.intervals[index, 0, 1]
    at_end = rng.random(n) < 0.1
    qpos[at_end, 0] = (ends + centre - r)[at_end]
    starts = table.parts[index, 0, 0]
    at_part = (rng.random(n) < 0.1) & np.isfinite(starts) & ~at_end
    qpos[at_part, 0] = (starts + centre - r + 1e-6)[at_part]  # just within reach of it
    qpos[:10, 0] = np.nan
    batched = on_flat(qpos, qvel, index, centre, table)
    flat, open_, switched = np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, bool)
    active = rng.random(n) < 0.9
    n_switched = kernels.floor_switches(qpos, qvel, index, centre, active, table.intervals,
                                        table.parts, table.reach + MARGIN, table.window,
                                        table.torso_z0, GROUND_Z, flat, open_, switched)
    assert flat.tolist() == (batched & active).tolist()
    assert switched.tolist() == (batched & active).tolist() and n_switched == switched.sum()
    one = [on_flat_one(float(qpos[i, 0]), float(qpos[i, 1]), float(qvel[i, 0]), int(index[i]),
                       float(centre[i]), table) for i in range(n)]
    assert batched.tolist() == one
    ground = np.array([ground_check(table, int(index[i]), float(centre[i]))(
        float(qpos[i, 0]), float(qpos[i, 1]), float(qvel[i, 0])) for i in range(n)])
    assert ((ground != PIECES) == batched).all()
    assert open_.tolist() == ((ground == OPEN) & active).tolist()
    assert 0.2 < batched.mean() < 0.9
    assert 0.05 < (ground == PLANE).mean() and 0.1 < (ground == OPEN).mean()
    assert (ground[at_part] != OPEN).all()  # touching a part's extent is not open


def test_part_spans_hold_every_point_of_each_part():
    """part_span is the exact x extent: the compiled geoms' corners (boxes) and rims
    (cylinders) lie within it and reach both ends."""
    for k, obstacle in enumerate(CATALOGUE):
        model = mujoco.MjModel.from_xml_string(build_xml([k], floor=True))
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        origin = data.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body_name(k))][0]
        for part in obstacle.parts:
            g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{body_name(k)}_{part.name}")
            rot, size = data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
            if part.shape == "box":
                points = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T * size
            else:
                t = np.linspace(0, 2 * np.pi, 40001)
                rim = np.stack([size[0] * np.cos(t), size[0] * np.sin(t), np.zeros_like(t)], 1)
                points = np.concatenate([rim + [0, 0, size[1]], rim - [0, 0, size[1]]])
            x = points @ rot[0] + data.geom_xpos[g][0] - origin
            lo, hi = part_span(part)
            assert lo - 1e-12 <= x.min() <= lo + 1e-6 and hi - 1e-6 <= x.max() <= hi + 1e-12


def test_ground_check_by_hand():
    """Wall (a 0.5 m wall at the centre, 100 m of flat ground): open far from the wall,
    plane within reach of it, pieces below the ground."""
    model = mujoco.MjModel.from_xml_string(build_xml([0], floor=True))
    table = FloorTable.build(model, CATALOGUE, 0.05)
    check = ground_check(table, 0, 10.0)
    r = table.reach + MARGIN  # at rest
    assert table.part_spans[0] == ((-0.25, 0.25),)
    assert check(10.0 - 0.25 - r - 0.01, 0.0, 0.0) == OPEN
    assert check(10.0 - 0.25 - r + 0.01, 0.0, 0.0) == PLANE
    assert check(10.0 - 0.25 - r - 0.01, 0.0, 1.0) == PLANE  # the speed widens the reach
    assert check(10.0 + 0.25 + r + 0.01, 0.0, 0.0) == OPEN
    assert check(0.0, -2.0, 0.0) == PIECES
    assert table.part_spans[-1] == ()  # the flat ground of obstacle-free runs: all open
    assert ground_check(table, -1, 5.0)(5.0, 0.0, 0.0) == OPEN


def test_part_union_by_hand():
    """Overlapping and touching parts merge, disjoint ones stay apart; the Maze's seven
    parts are one interval from its first part's start to its last part's end."""
    assert interval_union([(2.0, 3.0), (0.0, 1.0), (0.5, 1.5), (3.0, 4.0), (5.0, 6.0)]) == (
        (0.0, 1.5), (2.0, 4.0), (5.0, 6.0))
    assert interval_union([(0.0, 5.0), (1.0, 2.0)]) == ((0.0, 5.0),)
    assert interval_union([]) == ()
    model = mujoco.MjModel.from_xml_string(build_xml([0], floor=True))
    table = FloorTable.build(model, CATALOGUE, 0.05)
    maze = [o.name for o in CATALOGUE].index("maze")
    spans = table.part_spans[maze]
    assert len(spans) == 7
    assert table.part_union[maze] == ((min(a for a, _ in spans), max(b for _, b in spans)),)
    assert table.part_union[0] == table.part_spans[0] == ((-0.25, 0.25),)


def test_set_floor_needs_a_floor():
    model = mujoco.MjModel.from_xml_string(build_xml([0]))
    layout = Layout.from_model(model)
    assert layout.floor_id == -1 and layout.floor_geom == -1
    with pytest.raises(ValueError, match="floor plane"):
        set_floor(model.geom_conaffinity, layout, True)
    with pytest.raises(ValueError, match="floor plane"):
        arm(model, layout)
    with pytest.raises(ValueError, match="xml_file"):
        gym.make(ENV_ID, ground="plane", xml_file=str(obstacles.asset_path()))


@pytest.mark.slow
def test_plane_returns_are_indistinguishable():
    """100 episodes of the fixed gait per obstacle with the reference ground and with the
    plane: Welch and KS tests keep the null (alpha = 0.05) on every obstacle."""
    from matpg.bench.ground_check import compare_grounds, play_grounds

    spec = EnvSpec(ENV_ID, {}, max_steps=1000)
    rows = play_grounds(Gait(), 0, spec, episodes=100, other="plane")
    table = compare_grounds(rows).set_index("obstacle")
    assert table["identical"].max() < 1.0  # they do differ
    assert table["indistinguishable"].all(), table[["welch_p", "ks_p"]]
