"""Error paths of config, rng and run_folder that no other test reaches: type and message."""

import numpy as np
import pytest

from matpg.config import ConfigError, config_from_dict, load_config, load_yaml
from matpg.rng import STREAMS, episode_seeds, generator
from matpg.run_folder import (
    CHECKPOINT_FORMAT,
    RunFolderError,
    array_checksum,
    atomic_write_npz,
    read_checkpoint,
    read_run_rows,
    write_checkpoint,
)

OBSTACLE_ENV = "Obstacles/HalfCheetahObstacles-v0"
BAD_OBSTACLE = {"name": "Bad Name"}
HURDLE = {"name": "hurdle", "floor": {"length": 50}}

# ------------------------------------------------------------------------------ config.py


def test_a_bad_user_obstacle_with_obstacle_indices_is_a_config_error():
    """``env.obstacles`` as indices: the registry is read when the env config is checked."""
    with pytest.raises(ConfigError, match=r"env.user_obstacles: obstacles\[0\]: name: "
                                          "expected lower-case letters"):
        config_from_dict({"env": {"id": OBSTACLE_ENV, "obstacles": [0],
                                  "user_obstacles": [BAD_OBSTACLE]}})
    cfg = config_from_dict({"env": {"id": OBSTACLE_ENV, "obstacles": [0, 5],
                                    "user_obstacles": [HURDLE]}})
    assert cfg.env.obstacle_names[5] == "hurdle"


def test_a_bad_user_obstacle_with_obstacle_names_is_a_config_error():
    """``env.obstacles`` as names: the registry is read to turn them into indices."""
    with pytest.raises(ConfigError, match=r"env.user_obstacles: obstacles\[0\]: name: "
                                          "expected lower-case letters"):
        config_from_dict({"env": {"id": OBSTACLE_ENV, "obstacles": ["wall"],
                                  "user_obstacles": [BAD_OBSTACLE]}})
    cfg = config_from_dict({"env": {"id": OBSTACLE_ENV, "obstacles": ["wall", "hurdle"],
                                    "user_obstacles": [HURDLE]}})
    assert cfg.env.obstacles == (0, 5)


def test_an_override_through_a_value_that_is_not_a_section_is_refused(tiny):
    with pytest.raises(ConfigError, match="name.first: name is not a section"):
        load_config(tiny, {"name.first": "x"})
    with pytest.raises(ConfigError, match="env.max_steps.x: max_steps is not a section"):
        load_config(tiny, {"env.max_steps.x": 1})
    assert load_config(tiny, {"env.max_steps": 7}).env.max_steps == 7


def test_a_config_file_that_is_not_yaml_is_refused(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: not valid YAML \("):
        load_yaml(path)


@pytest.mark.parametrize("text", ["- name\n- seed\n", "just text\n", "3\n"])
def test_a_config_file_that_is_not_a_mapping_is_refused(tmp_path, text):
    path = tmp_path / "list.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="list.yaml: expected a mapping at the top level"):
        load_yaml(path)


@pytest.mark.parametrize("base", ["3", "[a.yaml]", "{file: a.yaml}", "true"])
def test_a_base_that_is_not_a_file_name_is_refused(tmp_path, base):
    path = tmp_path / "top.yaml"
    path.write_text(f"base: {base}\nname: top\n")
    with pytest.raises(ConfigError, match="top.yaml: base: expected a file name, found"):
        load_yaml(path)


def test_a_base_file_name_is_loaded_under_the_file(tmp_path):
    (tmp_path / "a.yaml").write_text("name: a\nseed: 4\n")
    (tmp_path / "top.yaml").write_text("base: a.yaml\nname: top\n")
    assert load_yaml(tmp_path / "top.yaml") == {"name": "top", "seed": 4}


# --------------------------------------------------------------------------------- rng.py


@pytest.mark.parametrize("name", ["training", "Init", ""])
def test_an_unknown_stream_is_refused(name):
    with pytest.raises(ValueError, match=f"unknown stream {name!r}, expected one of"):
        generator(0, name)
    with pytest.raises(ValueError, match="unknown stream"):
        episode_seeds(0, name, 0, 1, 1)


def test_every_named_stream_is_accepted():
    draws = {name: generator(0, name).integers(2**62) for name in STREAMS}
    assert len(set(draws.values())) == len(STREAMS)


# -------------------------------------------------------------------------- run_folder.py


@pytest.mark.parametrize("version", [np.array(1.0), np.array([1]), np.array("1"),
                                     np.array(True)])
def test_a_checkpoint_with_a_bad_format_version_is_damaged(tmp_path, version):
    arrays = {"a": np.arange(3)}
    path = tmp_path / "checkpoint.npz"
    atomic_write_npz(path, {**arrays, "format_version": version,
                            "checksum": array_checksum(arrays)})
    with pytest.raises(RunFolderError, match=r"damaged checkpoint \(bad format_version\)"):
        read_checkpoint(path)


def test_a_checkpoint_with_a_checksum_but_no_format_version_is_damaged(tmp_path):
    arrays = {"a": np.arange(3)}
    path = tmp_path / "checkpoint.npz"
    atomic_write_npz(path, {**arrays, "checksum": array_checksum(arrays)})
    with pytest.raises(RunFolderError, match="bad format_version"):
        read_checkpoint(path)


@pytest.mark.parametrize("version", [np.array(CHECKPOINT_FORMAT),
                                     np.array(CHECKPOINT_FORMAT, dtype=np.uint8)])
def test_a_checkpoint_with_an_integer_format_version_is_read(tmp_path, version):
    arrays = {"a": np.arange(3)}
    path = tmp_path / "checkpoint.npz"
    atomic_write_npz(path, {**arrays, "format_version": version,
                            "checksum": array_checksum(arrays)})
    assert read_checkpoint(path).keys() == {"a"}
    write_checkpoint(path, arrays)
    assert read_checkpoint(path).keys() == {"a"}


def test_run_rows_with_a_generation_that_is_not_an_integer_are_damaged(tmp_path):
    path = tmp_path / "metrics.csv"
    path.write_text("generation,train_max\n0,1.0\nnext,2.0\n")
    with pytest.raises(RunFolderError, match=r"metrics.csv: damaged \(invalid literal for "
                                             r"int\(\).*'next'\); move it away"):
        read_run_rows(path)
    path.write_text("generation,train_max\n0,1.0\n1,2.0\n")
    assert [r["generation"] for r in read_run_rows(path)] == ["0", "1"]


def test_run_rows_of_a_row_shorter_than_the_header_are_damaged(tmp_path):
    """A row without its generation (a cut line) gives None: a TypeError in int()."""
    path = tmp_path / "metrics.csv"
    path.write_text("train_max,generation\n1.0\n")
    with pytest.raises(RunFolderError, match=r"metrics.csv: damaged \(int\(\) argument"):
        read_run_rows(path)


def test_run_rows_of_a_folder_are_damaged(tmp_path):
    folder = tmp_path / "metrics.csv"
    folder.mkdir()
    with pytest.raises(RunFolderError, match=r"metrics.csv: damaged \(\[Errno"):
        read_run_rows(folder)
