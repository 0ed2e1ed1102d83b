"""Configs: YAML round trip, inheritance, every experiment file loads, errors name the key."""

from pathlib import Path

import pytest
import yaml

from matpg.config import ConfigError, config_from_dict, dump_config, load_config

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("path", sorted((ROOT / "experiments").rglob("*.yaml")),
                         ids=lambda p: p.name)
def test_every_experiment_file_loads(path):
    if "ablations" in path.parts:
        from matpg.ablate import load_study
        assert load_study(path)[1]
    elif path.name != "base.yaml":
        cfg = load_config(path)
        assert config_from_dict(yaml.safe_load(dump_config(cfg))) == cfg


def test_base_inheritance_merges_sections(tmp_path):
    (tmp_path / "base.yaml").write_text("generations: 7\ngraph: {n_roots: 30, algorithm: matpg}\n")
    (tmp_path / "top.yaml").write_text("base: base.yaml\ngraph: {n_roots: 40}\n")
    cfg = load_config(tmp_path / "top.yaml")
    assert (cfg.generations, cfg.graph.n_roots, cfg.graph.algorithm) == (7, 40, "matpg")
    assert cfg.graph.resolved_team_ratio == 0.33333


def test_base_cycle_is_an_error(tmp_path):
    (tmp_path / "a.yaml").write_text("base: b.yaml\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\n")
    with pytest.raises(ConfigError, match="include each other"):
        load_config(tmp_path / "a.yaml")


@pytest.mark.parametrize("data, key", [
    ({"env": {"obstacles": [7]}}, "env.obstacles"),
    ({"program": {"n_constants": 0}}, "program.instructions"),
    ({"graph": {"algorithm": "maple", "team_ratio": 0.3}}, "graph.team_ratio"),
    ({"selection": {"survivor_fraction": 1.5}}, "selection.survivor_fraction"),
    ({"env": {"id": "Obstacles/HalfCheetahObstacles-v0", "obstacles": []}}, "env.obstacles"),
    ({"evaluation": {"workers": True}}, "evaluation.workers"),
])
def test_bad_values_name_their_key(data, key):
    with pytest.raises(ConfigError) as e:
        config_from_dict(data)
    assert str(e.value).startswith(key)
