"""Obstacles from a data file (issue 36, part 1): the YAML format, the registry of the five
built-in obstacles and a user's, the checks of a bad file, and configs that name them."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import yaml

import obstacles
from matpg.config import ConfigError, config_from_dict, dump_config, load_config
from matpg.envs.batch import EnvSpec, GymLockstepEnv, env_spec
from matpg.envs.obstacle_batch import ObstacleBatchEnv
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from obstacles.catalogue import (
    CATALOGUE,
    NAMES,
    ObstacleFileError,
    Part,
    catalogue_with,
    flat_intervals,
    half_extents,
    obstacles_from_data,
    read_obstacle_file,
)
from obstacles.model import build_xml
from tests.envs.test_obstacle_engine import Gait
from tests.helpers import ROOT

HURDLE = ROOT / "experiments" / "obstacles" / "hurdle.yaml"

CONFIG = """
name: hurdle_config
generations: 1
env: {id: Obstacles/HalfCheetahObstacles-v0, obstacle_file: my_obstacles.yaml,
      obstacles: [wall, hurdle], max_steps: 20}
graph: {algorithm: maple, n_roots: 4}
"""


def _hurdle() -> list[dict]:
    return yaml.safe_load(HURDLE.read_text())["obstacles"]


def test_builtin_file_is_the_registry_of_the_five():
    """builtin.yaml holds the five obstacles in index order; the model they make is the
    reference's (tests/obstacles/test_obstacles.py compares it with the authors' XML)."""
    text = (resources.files("obstacles") / "builtin.yaml").read_text()
    assert obstacles_from_data(yaml.safe_load(text)["obstacles"], "builtin", taken=()) \
        == CATALOGUE
    assert NAMES == ("wall", "down", "jump", "stairs", "maze")
    assert catalogue_with() == CATALOGUE


def test_user_obstacles_follow_the_built_in_ones():
    registry = catalogue_with(_hurdle())
    assert [o.name for o in registry] == [*NAMES, "hurdle"]
    hurdle = registry[5]
    # The floor: 50 m of ground boxes, open from 1 to 1.5 m after the centre.
    assert flat_intervals(hurdle) == ((-25.0, 1.0), (1.5, 25.0))
    assert [p.name for p in hurdle.parts] == ["board", "bar", "floor0", "floor1"]
    assert obstacles.index_of("Hurdle", registry) == 5
    assert read_obstacle_file(HURDLE) == _hurdle()


@pytest.mark.parametrize("shape, size, half", [
    ("box", (0.1, 0.2, 0.3), (0.1, 0.2, 0.3)),
    ("cylinder", (0.1, 0.3), (0.1, 0.1, 0.3)),
    ("capsule", (0.1, 0.3), (0.1, 0.1, 0.4)),
    ("ellipsoid", (0.1, 0.2, 0.3), (0.1, 0.2, 0.3)),
    ("sphere", (0.2,), (0.2, 0.2, 0.2)),
])
def test_every_shape_has_its_extent_and_compiles(shape, size, half):
    part = Part("p", shape, size, (1.0, 0.0, 0.0))
    np.testing.assert_allclose(half_extents(part), half, rtol=0, atol=1e-12)
    turned = Part("p", shape, size, (1.0, 0.0, 0.0), axisangle=(1.0, 0.0, 0.0, np.pi / 2))
    np.testing.assert_allclose(half_extents(turned), (half[0], half[2], half[1]), atol=1e-9)
    data = [{"name": "thing", "floor": {"length": 40},
             "geoms": [{"name": "p", "type": shape, "size": list(size), "pos": [1.0, 0, 0],
                        "axisangle": [0, 1, 0, 0.3], "rgba": [0.2, 0.4, 0.6, 1]}]}]
    model = mujoco.MjModel.from_xml_string(build_xml([5], catalogue_with(data)))
    assert model.geom("obstacle5_p").type[0] == getattr(mujoco.mjtGeom, f"mjGEOM_{shape.upper()}")


def _error(tmp_path: Path, text: str) -> str:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ObstacleFileError) as info:
        read_obstacle_file(path)
    message = str(info.value)
    assert len(message.splitlines()) == 1 and message.startswith(str(path)), message
    return message


GOOD_GEOM = "{name: bar, type: box, size: [0.05, 0.6, 0.1], pos: [0, 0, -0.2]}"


@pytest.mark.parametrize("text, words", [
    ("obstacles: [{name: hurdle, floor: {}, geoms: [" + GOOD_GEOM + "]}]\nextra: 1\n",
     ["extra: unknown key", "obstacles"]),
    ("obstacles: [{name: hurdle, floor: {}, height: 2}]", ["(hurdle)", "height: unknown key"]),
    ("obstacles: [{name: hurdle, floor: {width: 2}}]", ["floor: width: unknown key"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: box, size: [1, 1, 1], "
     "pos: [0, 0, 0], colour: red}]}]", ["geoms[0] (bar): colour: unknown key", "rgba"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: box, "
     "size: [0.05, -0.6, 0.1], pos: [0, 0, -0.2]}]}]", ["size: must be positive", "-0.6"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: cylinder, "
     "size: [0.05, 0.6, 0.1], pos: [0, 0, -0.2]}]}]", ["size: expected a list of 2"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: mesh, size: [1], "
     "pos: [0, 0, 0]}]}]", ["type: expected one of box, cylinder, capsule"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: box}]}]",
     ["missing size, pos"]),
    ("obstacles: [{name: hurdle, floor: {length: -5}}]", ["length: expected a number > 0"]),
    ("obstacles: [{name: hurdle, floor: {open: [[2, 1]]}}]", ["open[0]: need from < to"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: box, size: [1, 1, 1], "
     "pos: [0, 0, 0], rgba: [2, 0, 0, 1]}]}]", ["rgba: expected numbers in [0, 1]"]),
    ("obstacles: [{name: wall, floor: {}}]", ["name: 'wall' is taken"]),
    ("obstacles: [{name: mixed, floor: {}}]", ["name: 'mixed' is taken"]),
    ("obstacles: [{name: Hurdle, floor: {}}]", ["name: expected lower-case letters"]),
    ("obstacles: [{name: a, floor: {}}, {name: a, floor: {}}]", ["obstacles[1] (a)", "taken"]),
    ("obstacles: [{name: hurdle}]", ["no geoms and no floor"]),
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: floor0, type: box, "
     "size: [1, 1, 1], pos: [0, 0, 0]}]}]", ["names must be unique", "floor0"]),
    # In the cheetah's way where the section starts: a box 4 m before the centre.
    ("obstacles: [{name: hurdle, floor: {}, geoms: [{name: bar, type: box, "
     "size: [0.05, 0.6, 0.1], pos: [-4, 0, -0.2]}]}]", ["geom bar rises", "start zone"]),
    ("obstacles: [{name: hurdle, geoms: [" + GOOD_GEOM + "]}]", ["no floor under", "start zone"]),
    ("obstacles: [{name: hurdle, floor: {open: [[-5, -4]]}}]", ["no floor under"]),
    ("obstacles: [" + ", ".join(f"{{name: o{i}, floor: {{}}}}" for i in range(6)) + "]",
     ["6 obstacles, at most 5", "digits"]),
    ("obstacles: []", ["non-empty list"]),
    ("- just a list", ["expected a mapping"]),
    ("obstacles: [{name: hurdle, floor: {}\n  geoms: [oops", ["not valid YAML"]),
])
def test_bad_obstacle_files_are_one_line(tmp_path, text, words):
    message = _error(tmp_path, text)
    for w in words:
        assert w in message, message


def test_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(ObstacleFileError, match="no such obstacle file"):
        read_obstacle_file(tmp_path / "none.yaml")


def test_gymnasium_takes_an_obstacle_file():
    env = gym.make(obstacles.ENV_ID, obstacle_file=str(HURDLE), obstacles=["wall", "hurdle"],
                   ordered=True)
    obs, info = env.reset(seed=0, options={"obstacles": ["hurdle"]})
    assert obs[17] == 5 and info["obstacle"] == 5
    assert env.unwrapped.model.geom("obstacle5_bar").type[0] == mujoco.mjtGeom.mjGEOM_CYLINDER
    env.close()


def test_the_batched_engine_plays_a_user_obstacle_as_gymnasium():
    spec = EnvSpec(obstacles.ENV_ID, {"obstacles": [0, 5], "catalogue": catalogue_with(_hurdle())},
                   max_steps=1000)
    r = np.zeros(4, np.int32)
    jobs = Jobs(r, np.arange(4, dtype=np.int64) + 3, np.array([0, 1, 0, 1], np.int32),
                np.full(4, -1, np.int32))
    options = [{"obstacles": [5]}, None]
    a = rollout(ObstacleBatchEnv(spec, 4), Gait(), jobs, options)
    b = rollout(GymLockstepEnv(spec, 2), Gait(), jobs, options)
    assert np.array_equal(a.returns, b.returns) and np.array_equal(a.lengths, b.lengths)
    assert np.array_equal(a.info, b.info)
    assert a.lengths.min() < 1000  # one episode ends early


# ------------------------------------------------------------------------------- configs
def test_configs_name_obstacles_and_carry_the_file(tmp_path, monkeypatch):
    (tmp_path / "my_obstacles.yaml").write_text(HURDLE.read_text())
    (tmp_path / "config.yaml").write_text(CONFIG)
    monkeypatch.chdir(ROOT)  # the file is found next to the config, not in the cwd
    cfg = load_config(tmp_path / "config.yaml")
    assert cfg.env.obstacles == (0, 5) and cfg.env.obstacle_names[5] == "hurdle"
    assert cfg.env.user_obstacles == tuple(_hurdle())
    assert env_spec(cfg).kwargs["catalogue"][5].name == "hurdle"
    # The dumped config (a run folder's config.yaml) carries the obstacles: it loads
    # without the file, as the same config.
    dumped = tmp_path / "run" / "config.yaml"
    dumped.parent.mkdir()
    dumped.write_text(dump_config(cfg))
    (tmp_path / "my_obstacles.yaml").unlink()
    assert load_config(dumped) == cfg
    # Built-in runs are as before: no catalogue in their environment.
    plain = config_from_dict({"env": {"id": obstacles.ENV_ID, "obstacles": ["down", 4]}})
    assert plain.env.obstacles == (1, 4) and "catalogue" not in env_spec(plain).kwargs


def test_set_obstacle_file_is_relative_to_the_working_directory(tmp_path, monkeypatch):
    (tmp_path / "config.yaml").write_text(CONFIG.replace("obstacle_file: my_obstacles.yaml,", ""))
    other = tmp_path / "sub"
    other.mkdir()
    (other / "mine.yaml").write_text(HURDLE.read_text().replace("hurdle", "bump"))
    monkeypatch.chdir(other)
    cfg = load_config(tmp_path / "config.yaml", {"env.obstacle_file": "mine.yaml",
                                                  "env.obstacles": ["bump", "wall"]})
    assert cfg.env.obstacles == (5, 0) and cfg.env.obstacle_names[5] == "bump"


@pytest.mark.parametrize("obstacles_, words", [
    (["wall", "hurdel"], ["env.obstacles", "unknown obstacle 'hurdel'", "hurdle"]),
    (["hurdle", 5], ["env.obstacles", "at most once", "5 repeated"]),
    ([0, 6], ["env.obstacles", "no obstacle 6", "0..5", "hurdle"]),
])
def test_bad_obstacle_lists_are_one_line(tmp_path, obstacles_, words):
    (tmp_path / "my_obstacles.yaml").write_text(HURDLE.read_text())
    (tmp_path / "config.yaml").write_text(CONFIG)
    with pytest.raises(ConfigError) as info:
        load_config(tmp_path / "config.yaml", {"env.obstacles": obstacles_})
    for w in words:
        assert w in str(info.value), info.value


def test_a_bad_obstacle_file_in_a_config_is_one_line(tmp_path):
    (tmp_path / "my_obstacles.yaml").write_text("obstacles: [{name: hurdle, floor: {len: 2}}]")
    (tmp_path / "config.yaml").write_text(CONFIG)
    with pytest.raises(ConfigError, match=r"env.obstacle_file: .*my_obstacles.yaml: "
                                          r"obstacles\[0\] \(hurdle\): floor: len: unknown"):
        load_config(tmp_path / "config.yaml")
    (tmp_path / "my_obstacles.yaml").unlink()
    with pytest.raises(ConfigError, match="no such obstacle file"):
        load_config(tmp_path / "config.yaml")


def test_another_obstacle_file_replaces_the_configs_user_obstacles(tmp_path, monkeypatch):
    """``--set env.obstacle_file=...`` on a config that carries user obstacles (a run
    folder's config.yaml) reads the new file's obstacles instead of the old ones; given with
    ``env.user_obstacles`` too, those are the ones used."""
    (tmp_path / "my_obstacles.yaml").write_text(HURDLE.read_text())
    (tmp_path / "config.yaml").write_text(CONFIG)
    cfg = load_config(tmp_path / "config.yaml")
    carried = tmp_path / "carried.yaml"
    carried.write_text(dump_config(cfg))
    (tmp_path / "bump.yaml").write_text(HURDLE.read_text().replace("hurdle", "bump"))
    monkeypatch.chdir(tmp_path)
    other = load_config(carried, {"env.obstacle_file": "bump.yaml",
                                  "env.obstacles": ["wall", "bump"]})
    assert other.env.obstacle_names[5] == "bump" and "hurdle" not in other.env.obstacle_names
    given = [{**_hurdle()[0], "name": "ramp"}]
    both = load_config(carried, {"env.obstacle_file": "bump.yaml", "env.user_obstacles": given,
                                 "env.obstacles": ["ramp"]})
    assert both.env.obstacle_names[5] == "ramp" and both.env.obstacles == (5,)


def test_a_geom_is_no_ground_piece_unless_it_says_so():
    geoms = [{"name": "bar", "type": "box", "size": [0.05, 0.6, 0.1], "pos": [0, 0, -0.2]},
             {"name": "step", "type": "box", "size": [1, 0.6, 0.1], "pos": [3, 0, -0.4],
              "ground": True}]
    (obstacle,) = obstacles_from_data([{"name": "h", "floor": {}, "geoms": geoms}], "f")
    parts = {p.name: p for p in obstacle.parts}
    assert parts["bar"].ground is False and parts["step"].ground is True
