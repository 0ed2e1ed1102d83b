"""Configs: YAML round trip, inheritance, every experiment file loads, errors name the key."""

from pathlib import Path

import pytest
import yaml

from matpg.config import (
    ConfigError,
    config_differences,
    config_from_dict,
    dump_config,
    load_config,
    to_dict,
)

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("path", sorted((ROOT / "experiments").rglob("*.yaml")),
                         ids=lambda p: p.name)
def test_every_experiment_file_loads(path, tmp_path):
    if "ablations" in path.parts:
        from matpg.evolve.study import load_study
        runs = load_study(path)[1]
        assert runs
        assert len({r.out for r in runs}) == len(runs)  # one folder per run
    elif "sac" in path.parts:
        from matpg.config import dump_sac_config, load_sac_config
        cfg = load_sac_config(path)
        (tmp_path / "cfg.yaml").write_text(dump_sac_config(cfg))
        assert load_sac_config(tmp_path / "cfg.yaml") == cfg
    elif set(yaml.safe_load(path.read_text())) == {"obstacles"}:  # an obstacle file
        from obstacles.catalogue import read_obstacle_file
        assert read_obstacle_file(path)
    elif path.name != "base.yaml":
        cfg = load_config(path)
        assert config_from_dict(yaml.safe_load(dump_config(cfg))) == cfg


def test_single_obstacle_study_names_runs_by_obstacle():
    from matpg.evolve.study import load_study
    _, runs, _ = load_study(ROOT / "experiments" / "ablations" / "laptop_single_obstacle.yaml")
    assert len(runs) == 15
    assert runs[0].out.name == "laptop_tourn_maple_obs0_s0"
    assert runs[-1].out.name == "laptop_tourn_maple_obs4_s2"
    assert runs[-1].config.env.obstacles == (4,)


def test_sac_config_rejects_unknown_keys_and_bad_values(tmp_path):
    from matpg.config import load_sac_config
    path = tmp_path / "sac.yaml"
    for text, key in [("sac: {gamma: 2}\n", "sac.gamma"), ("sac: {colour: red}\n", "sac.colour"),
                      ("sac: {ent_coef: hot}\n", "sac.ent_coef"),
                      ("steps_per_generation: 0\n", "steps_per_generation"),
                      ("env: {id: HalfCheetah-v5, obstacles: [0]}\n", "env.obstacles")]:
        path.write_text(text)
        with pytest.raises(ConfigError, match=key):
            load_sac_config(path)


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
    ({"env": {"id": "HalfCheetah-v5", "obstacles": [0, 9]}}, "env.obstacles"),
    ({"env": {"id": "HalfCheetah-v5", "obstacles": [1]}}, "env.obstacles"),
])
def test_bad_values_name_their_key(data, key):
    with pytest.raises(ConfigError) as e:
        config_from_dict(data)
    assert str(e.value).startswith(key)


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n", "---\n"])
def test_an_empty_config_file_is_an_error(tmp_path, text):
    path = tmp_path / "empty.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="empty file"):
        load_config(path)
    (tmp_path / "top.yaml").write_text("base: empty.yaml\nname: x\n")
    with pytest.raises(ConfigError, match="empty.yaml: empty file"):
        load_config(tmp_path / "top.yaml")


def test_config_differences_name_dotted_keys():
    old = {"seed": 0, "graph": {"n_roots": 10, "algorithm": "maple"}, "gone": 1}
    new = {"seed": 0, "graph": {"n_roots": 12, "algorithm": "maple"}, "added": [1]}
    assert config_differences(old, new) == [("graph.n_roots", 10, 12),
                                            ("added", "(missing)", [1]),
                                            ("gone", 1, "(missing)")]
    cfg = load_config(ROOT / "experiments" / "smoke.yaml")
    assert config_differences(yaml.safe_load(dump_config(cfg)), to_dict(cfg)) == []


def test_configs_and_obstacles_are_frozen():
    """Configs are frozen dataclasses (and so are the obstacles they carry): a value set
    once cannot change under a run."""
    import dataclasses

    from matpg.config import (
        EnvConfig,
        EvaluationConfig,
        ExperimentConfig,
        GraphConfig,
        ProgramConfig,
        SacConfig,
        SacExperimentConfig,
        SelectionConfig,
        ValidationConfig,
    )
    from obstacles.catalogue import CATALOGUE

    for cls in (EnvConfig, ProgramConfig, GraphConfig, SelectionConfig, EvaluationConfig,
                ValidationConfig, ExperimentConfig, SacConfig, SacExperimentConfig):
        instance = cls()
        name = dataclasses.fields(instance)[0].name
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(instance, name, getattr(instance, name))
    obstacle = CATALOGUE[0]
    for thing in (obstacle, obstacle.parts[0]):
        with pytest.raises(dataclasses.FrozenInstanceError):
            thing.name = "other"
