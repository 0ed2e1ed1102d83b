"""Observing the obstacle's structure (issue 36, part 2): the features measured from the
geoms (checked against MuJoCo's compiled model and by hand from builtin.yaml), and the
environment's ``observation`` option (``index``, ``structure``, ``both``)."""

import math
import pickle
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import obstacles
from obstacles import task
from obstacles.catalogue import (
    CATALOGUE,
    GROUND_Z,
    Obstacle,
    Part,
    catalogue_with,
    half_extents,
    read_obstacle_file,
)
from obstacles.structure import FEATURES, feature_table, features, geom_boxes, standing
from tests.helpers import ROOT

HURDLE = ROOT / "experiments" / "obstacles" / "hurdle.yaml"
# Every shape, turned about skew axes: the extents of round shapes are not those of their
# local boxes.
SHAPES = [{"name": "shapes", "floor": {"length": 50}, "geoms": [
    {"name": "box", "type": "box", "size": [0.3, 0.5, 0.1], "pos": [0.0, 0.0, -0.2],
     "axisangle": [0.2, 1.0, 0.1, 0.4]},
    {"name": "cyl", "type": "cylinder", "size": [0.1, 0.4], "pos": [1.0, 0.0, 0.0],
     "axisangle": [1.0, 0.3, 0.0, 1.2]},
    {"name": "cap", "type": "capsule", "size": [0.1, 0.3], "pos": [2.0, 0.0, 0.1],
     "axisangle": [0.0, 1.0, 0.0, -0.7]},
    {"name": "ell", "type": "ellipsoid", "size": [0.2, 0.3, 0.1], "pos": [3.0, 0.0, 0.2],
     "axisangle": [1.0, 1.0, 0.0, 0.5]},
    {"name": "ball", "type": "sphere", "size": [0.15], "pos": [4.0, 0.0, 0.5]}]}]


# --------------------------------------------------- the extents against MuJoCo's model
def _sphere_points(n: int = 20000) -> np.ndarray:
    """``(n, 3)`` points spread over the unit sphere (Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5 ** 0.5) * k
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _surface(shape: str, size: np.ndarray) -> np.ndarray:
    """Points of a geom's surface in its own frame (a box's corners: its extremes)."""
    if shape == "box":
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        return signs * size[:3]
    if shape == "cylinder":
        t = np.linspace(0, 2 * np.pi, 7200, endpoint=False)
        rim = np.stack([size[0] * np.cos(t), size[0] * np.sin(t), np.full_like(t, size[1])], 1)
        return np.concatenate([rim, rim * [1, 1, -1]])
    u = _sphere_points()
    if shape == "capsule":
        caps = size[0] * u
        return np.concatenate([caps + [0, 0, size[1]], caps - [0, 0, size[1]]])
    if shape == "ellipsoid":
        return u * size[:3]
    return size[0] * u  # sphere


@pytest.mark.parametrize("index", range(6), ids=lambda k: f"obstacle{k}")
def test_extents_are_those_of_mujocos_compiled_geoms(index):
    """Each part's bounding box (``half_extents`` around ``pos``, the features' input)
    holds the surface MuJoCo compiles for it and reaches it: the placed obstacle's
    ``geom_xpos`` and ``geom_xmat`` after ``mj_forward``, its surface points turned by them
    (a box's corners exactly, round shapes sampled), and MuJoCo's own local box
    (``geom_aabb``) turned to the world bounds it from outside."""
    registry = catalogue_with(SHAPES)
    env = gym.make(obstacles.ENV_ID, obstacles=[index], catalogue=registry).unwrapped
    env.reset(seed=1)
    mujoco.mj_forward(env.model, env.data)
    c = env.obstacle_centre
    for part in registry[index].parts:
        g = env.model.geom(f"obstacle{index}_{part.name}").id
        pos, rot = env.data.geom_xpos[g], env.data.geom_xmat[g].reshape(3, 3)
        np.testing.assert_allclose(pos - [c, 0, 0], part.pos, rtol=0, atol=1e-12)
        half = np.array(half_extents(part))
        points = _surface(part.shape, env.model.geom_size[g]) @ rot.T
        reach = np.maximum(points.max(axis=0), -points.min(axis=0))
        assert np.all(reach <= half + 1e-12), (part.name, reach, half)
        assert np.all(reach >= half - (1e-12 if part.shape == "box" else 1e-3)), part.name
        aabb = env.model.geom_aabb[g]
        np.testing.assert_allclose(aabb[:3], 0.0, atol=1e-12)
        assert np.all(np.abs(rot) @ aabb[3:] >= half - 1e-9), part.name
    env.close()


# ------------------------------------------------------------------ the features by hand
def test_features_of_the_built_in_obstacles_are_those_of_their_geometry():
    """builtin.yaml's numbers, worked by hand (x relative to the centre, ground surface
    z = -0.3)."""
    assert FEATURES == ("obstacle_height", "obstacle_clearance", "obstacle_depth", "floor_gap")
    got = {o.name: features(o) for o in CATALOGUE}
    # Wall: a box of half height 0.5 at z = -0.3: its top 0.2, 0.5 m above the ground.
    np.testing.assert_allclose(got["wall"], (0.5, 0.0, 0.0, 0.0), atol=1e-12)
    # Down: a cylinder of radius 0.5 at z = 0.6, turned 1.5708 rad about x (its axis along
    # y): its bottom 0.1, 0.4 m above the ground; it floats, so it is no height. 1.5708 is
    # not pi/2: the axis leans by 3.7e-6 rad, lowering the bottom by microns.
    a = 1.5708
    bottom = 0.6 - (0.6 * abs(math.cos(a)) + 0.5 * math.sin(a))
    np.testing.assert_allclose(got["down"], (0.0, bottom - GROUND_Z, 0.0, 0.0), atol=1e-12)
    assert got["down"][1] == pytest.approx(0.4, abs=1e-5)
    # Jump: a ramp of half sizes 1.5 x 0.1 at z = -0.15 pitched 10 degrees (0.174533 rad):
    # its lip 1.5 sin + 0.1 cos above its centre; the gap from the ramp's end
    # (1.5 cos + 0.1 sin) to the landing's start (5.5 - 2.5 = 3).
    t = 0.174533
    lip = -0.15 + 1.5 * math.sin(t) + 0.1 * math.cos(t)
    end = 1.5 * math.cos(t) + 0.1 * math.sin(t)
    np.testing.assert_allclose(got["jump"], (lip - GROUND_Z, 0.0, 0.0, 3.0 - end), atol=1e-12)
    assert got["jump"][0] == pytest.approx(0.509, abs=1e-3)
    assert got["jump"][3] == pytest.approx(1.505, abs=1e-3)
    # Stairs: the high step's top -0.18 + 0.12 = -0.06, 0.24 m up; holes [-1.8, -1.4],
    # [-1.0, -0.6] and [-0.2, 0.3] between the approach, the steps and the landing.
    np.testing.assert_allclose(got["stairs"], (0.24, 0.0, 0.0, 0.4 + 0.4 + 0.5), atol=1e-12)
    # Maze: the wall's top -0.3 + 1.1 = 0.8, 1.1 m up; the pit floor's top -2.59 + 0.1 =
    # -2.49, 2.19 m down; pit floor, ledges, slope and exit leave no x without floor.
    np.testing.assert_allclose(got["maze"], (1.1, 0.0, 2.19, 0.0), atol=1e-12)


def test_a_users_obstacle_gets_its_features_from_its_file():
    """The hurdle of docs/obstacles.md: the bar (top at 0.0) rests on the board, so it
    stands: 0.3 m high, no clearance; its floor's 0.5 m ditch is the gap."""
    registry = catalogue_with(read_obstacle_file(HURDLE))
    height, clearance, depth, gap = features(registry[5])
    assert height == pytest.approx(0.3, abs=1e-5) and clearance == 0.0
    assert depth == 0.0 and gap == pytest.approx(0.5, abs=1e-12)
    table = feature_table(registry)
    assert table.shape == (7, 4) and not table.flags.writeable
    np.testing.assert_array_equal(table[5], features(registry[5]))
    np.testing.assert_array_equal(table[-1], 0.0)  # index -1: no obstacle


def _obstacle(*parts: Part) -> Obstacle:
    ground = Part("ground", "box", (50.0, 0.5, 0.1), (0.0, 0.0, -0.4), ground=True)
    return Obstacle("thing", (*parts, ground))


def test_floating_and_standing_geoms():
    """A bar 0.3 m above a box stands on nothing: the clearance is measured from the box's
    top; a block on the bar floats with it; a geom beside the track or out of the window
    does not count; a floating plate over a hole is no floor."""
    block = Part("block", "box", (0.5, 0.5, 0.1), (0.0, 0.0, -0.2))  # top -0.1
    bar = Part("bar", "box", (0.2, 0.5, 0.05), (0.0, 0.0, 0.25))  # bottom 0.2
    on_bar = Part("on_bar", "box", (0.1, 0.5, 0.3), (0.0, 0.0, 0.6))  # top 0.9
    beside = Part("beside", "box", (0.5, 0.2, 2.0), (0.0, 1.0, 0.0))  # y from 0.8 to 1.2
    beyond = Part("beyond", "box", (0.2, 0.5, 2.0), (6.0, 0.0, 0.0))  # x from 5.8
    boxes = geom_boxes(_obstacle(block, bar, on_bar))
    assert standing(boxes) == [True, False, False, True]
    np.testing.assert_allclose(features(_obstacle(block, bar, on_bar, beside, beyond)),
                               (0.2, 0.3, 0.0, 0.0), atol=1e-12)
    # The window's floor: ground from -50 to 1 and from 2 to 50, a plate floating over the
    # hole at z = 0.5, a sunk box 1 m down beside it.
    left = Part("left", "box", (25.5, 0.5, 0.1), (-24.5, 0.0, -0.4))
    right = Part("right", "box", (24.0, 0.5, 0.1), (26.0, 0.0, -0.4))
    plate = Part("plate", "box", (0.5, 0.5, 0.05), (1.5, 0.0, 0.5))
    sunk = Part("sunk", "box", (0.1, 0.5, 0.1), (1.2, 0.0, -1.4))
    np.testing.assert_allclose(features(Obstacle("hole", (left, right, plate, sunk))),
                               (0.0, 0.75, 1.0, 0.8), atol=1e-12)


# ------------------------------------------------------------------ the observation option
@pytest.mark.parametrize("observation, size", [("structure", 22), ("both", 23)])
def test_check_env_and_spaces(observation, size):
    env = gym.make(obstacles.ENV_ID, observation=observation)
    assert env.observation_space == gym.spaces.Box(-np.inf, np.inf, (size,), np.float64)
    assert task.observation_size(observation) == size
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # infinite Box bounds are intended
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


def _episode(observation: str, steps: int = 200, obstacles_=(0, 1, 4)):
    """One episode's observations and obstacle indices, torso pushed a section ahead
    every 50 steps (other obstacles)."""
    env = obstacles.HalfCheetahObstaclesEnv(obstacles=obstacles_, observation=observation)
    obs, _ = env.reset(seed=7)
    rows, indices = [obs], [env.obstacle_index]
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 6))
    for t, action in enumerate(actions):
        if t % 50 == 49:
            env.data.qpos[0] += 10.0
        obs, *_ = env.step(action)
        rows.append(obs)
        indices.append(env.obstacle_index)
    return np.array(rows), np.array(indices)


def test_both_starts_with_the_default_observation_and_structure_replaces_the_index():
    index, ids = _episode("index")
    both, ids_both = _episode("both")
    structure, ids_structure = _episode("structure")
    assert np.array_equal(ids, ids_both) and np.array_equal(ids, ids_structure)
    assert len(set(ids)) >= 2
    table = feature_table(CATALOGUE)
    assert np.array_equal(both[:, :19], index)  # bit for bit
    assert np.array_equal(both[:, 19:], table[ids])
    assert np.array_equal(structure[:, :17], index[:, :17])
    assert np.array_equal(structure[:, 17], index[:, 18])  # the distance
    assert np.array_equal(structure[:, 18:], table[ids])
    flat, _ = _episode("structure", 20, ())
    assert np.array_equal(flat[:, 17:], np.zeros((21, 5)))  # no obstacle: all zeros


def test_observe_takes_every_layout_over_arrays():
    rng = np.random.default_rng(2)
    qpos, qvel = rng.normal(size=(6, 9)), rng.normal(size=(6, 9))
    index = np.array([0, 1, 2, 3, 4, -1])
    centre = rng.uniform(0, 50, 6)
    table = feature_table(CATALOGUE)
    plain = task.observe(qpos, qvel, index, centre)
    assert plain.shape == (6, 19)
    both = task.observe(qpos, qvel, index, centre, observation="both", structure=table)
    assert np.array_equal(both[:, :19], plain) and np.array_equal(both[:, 19:], table[index])
    one = task.observe(qpos[2], qvel[2], 2, centre[2], observation="structure",
                       structure=table)
    assert one.shape == (22,) and one[17] == plain[2, 18]
    with pytest.raises(ValueError, match="needs the obstacles' structural features"):
        task.observe(qpos, qvel, index, centre, observation="structure")


def test_a_bad_observation_is_refused_in_one_line():
    for bad in ("foo", "Index", None):
        with pytest.raises(ValueError) as info:
            obstacles.HalfCheetahObstaclesEnv(observation=bad)
        assert str(info.value) == (f"observation must be one of index, structure, both, "
                                   f"found {bad!r}")


def test_the_option_survives_pickling():
    env = obstacles.HalfCheetahObstaclesEnv(obstacles=["down"], observation="structure")
    clone = pickle.loads(pickle.dumps(env))
    assert clone.reset(seed=3)[0].shape == (22,)
    np.testing.assert_array_equal(clone.reset(seed=3)[0], env.reset(seed=3)[0])


def test_observation_names_follow_the_layout():
    from matpg.interpret.formulas import OBSTACLE_INPUTS, Names, obstacle_inputs

    for observation in task.OBSERVATIONS:
        names = obstacle_inputs(observation)
        assert len(names) == task.observation_size(observation) == len(set(names))
        got = Names.for_env(obstacles.ENV_ID, len(names), 6, observation)
        assert got.inputs == names and got.actions[0] == "bthigh"
    assert obstacle_inputs("index") == OBSTACLE_INPUTS
    assert obstacle_inputs("structure")[17:] == ("obstacle_distance", *FEATURES)
    assert obstacle_inputs("both")[17:] == ("obstacle_id", "obstacle_distance", *FEATURES)
    # A size that is not the layout's: generic names.
    assert Names.for_env(obstacles.ENV_ID, 19, 6, "structure").inputs[17] == "o17"


def test_a_floating_geoms_clearance_counts_only_the_standing_geoms_under_it():
    """The free space under a floating bar goes down to the ground surface when nothing
    stands under it: a post standing 1.5 m beside it, higher than the ground but lower
    than the bar, does not shorten it."""
    post = Part("post", "box", (0.2, 0.5, 0.3), (-2.0, 0.0, 0.0))  # x -2.2..-1.8, top 0.3
    bar = Part("bar", "box", (0.5, 0.5, 0.05), (2.0, 0.0, 0.65))  # x 1.5..2.5, bottom 0.6
    np.testing.assert_allclose(features(_obstacle(post, bar)),
                               (0.3 - GROUND_Z, 0.6 - GROUND_Z, 0.0, 0.0), atol=1e-12)
