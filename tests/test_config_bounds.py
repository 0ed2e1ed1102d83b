"""Every bound of a config check, tested at its edge: the last value refused and the first
accepted, so that a check written ``>`` for ``>=`` (or one end of a range dropped) shows."""

import pytest
import yaml

from matpg.config import ConfigError, config_from_dict, load_sac_config

OBSTACLES = "Obstacles/HalfCheetahObstacles-v0"

# (key refused, the refused config, the accepted config at the other side of the edge)
EDGES = [
    ("env.max_steps", {"env": {"max_steps": 0}}, {"env": {"max_steps": 1}}),
    ("env.obstacles", {"env": {"id": OBSTACLES, "obstacles": [5]}},
     {"env": {"id": OBSTACLES, "obstacles": [4]}}),
    ("env.obstacles", {"env": {"id": OBSTACLES, "obstacles": [-1]}},
     {"env": {"id": OBSTACLES, "obstacles": [0]}}),
    ("program.n_constants", {"program": {"n_constants": -1, "instructions": [0]}},
     {"program": {"n_constants": 0, "instructions": [0]}}),
    ("program.init_min_lines", {"program": {"init_min_lines": 0}},
     {"program": {"init_min_lines": 1}}),
    ("program.init_min_lines", {"program": {"init_min_lines": 5, "init_max_lines": 4}},
     {"program": {"init_min_lines": 4, "init_max_lines": 4}}),
    ("program.init_min_lines",
     {"program": {"init_min_lines": 1, "init_max_lines": 9, "max_lines": 8}},
     {"program": {"init_min_lines": 1, "init_max_lines": 8, "max_lines": 8}}),
    *[(f"program.{p}", {"program": {p: bad}}, {"program": {p: good}})
      for p in ("p_delete", "p_add", "p_mutate", "p_swap", "p_constant")
      for bad, good in ((-1e-9, 0.0), (1.0 + 1e-9, 1.0))],
    ("program.instructions", {"program": {"instructions": [20]}},
     {"program": {"instructions": [19]}}),
    ("program.instructions", {"program": {"instructions": [-1]}},
     {"program": {"instructions": [0]}}),
    ("program.instructions", {"program": {"instructions": []}},
     {"program": {"instructions": [3]}}),
    ("program.instructions", {"program": {"n_constants": 0, "instructions": [11]}},
     {"program": {"n_constants": 0, "instructions": [10]}}),
    ("graph.n_roots", {"graph": {"n_roots": 1}}, {"graph": {"n_roots": 2}}),
    ("graph.team_ratio", {"graph": {"algorithm": "matpg", "team_ratio": 1.0}},
     {"graph": {"algorithm": "matpg", "team_ratio": 0.999}}),
    ("graph.team_ratio", {"graph": {"algorithm": "matpg", "team_ratio": -1e-9}},
     {"graph": {"algorithm": "matpg", "team_ratio": 0.0}}),
    ("graph.team_ratio", {"graph": {"algorithm": "maple", "team_ratio": 1e-9}},
     {"graph": {"algorithm": "maple", "team_ratio": 0.0}}),
    ("graph.max_team_edges", {"graph": {"max_team_edges": 1}},
     {"graph": {"max_team_edges": 2}}),
    ("graph.max_team_edges", {"graph": {"max_team_edges": 31}},
     {"graph": {"max_team_edges": 30}}),
    ("graph.init_action_edges", {"graph": {"init_action_edges": 0}},
     {"graph": {"init_action_edges": 1}}),
    ("selection.survivor_fraction", {"selection": {"survivor_fraction": 0.0}},
     {"selection": {"survivor_fraction": 1e-9}}),
    ("selection.survivor_fraction", {"selection": {"survivor_fraction": 1.0}},
     {"selection": {"survivor_fraction": 1.0 - 1e-9}}),
    ("selection.tournament_size", {"selection": {"tournament_size": 1}},
     {"selection": {"tournament_size": 2}}),
    ("evaluation.episodes", {"evaluation": {"episodes": 0}}, {"evaluation": {"episodes": 1}}),
    ("evaluation.max_evaluations", {"evaluation": {"max_evaluations": 0}},
     {"evaluation": {"max_evaluations": 1}}),
    ("evaluation.workers", {"evaluation": {"workers": -1}}, {"evaluation": {"workers": 0}}),
    ("evaluation.sims_per_worker", {"evaluation": {"sims_per_worker": 0}},
     {"evaluation": {"sims_per_worker": 1}}),
    ("validation.every", {"validation": {"every": 0}}, {"validation": {"every": 1}}),
    ("validation.episodes", {"validation": {"episodes": 0}}, {"validation": {"episodes": 1}}),
    ("generations", {"generations": 0}, {"generations": 1}),
    ("seed", {"seed": -1}, {"seed": 0}),
    ("checkpoint_every", {"checkpoint_every": 0}, {"checkpoint_every": 1}),
]


@pytest.mark.parametrize("key, refused, accepted", EDGES,
                         ids=[f"{k}:{yaml.safe_dump(r, default_flow_style=True).strip()}"
                              for k, r, _ in EDGES])
def test_each_bound_refuses_its_edge_and_accepts_the_next_value(key, refused, accepted):
    with pytest.raises(ConfigError) as e:
        config_from_dict(refused)
    assert str(e.value).startswith(key), str(e.value)
    config_from_dict(accepted)


SAC_EDGES = [
    ("sac.learning_rate", {"learning_rate": 0.0}, {"learning_rate": 1e-12}),
    ("sac.buffer_size", {"buffer_size": 0}, {"buffer_size": 1}),
    ("sac.learning_starts", {"learning_starts": -1}, {"learning_starts": 0}),
    ("sac.batch_size", {"batch_size": 0}, {"batch_size": 1}),
    ("sac.tau", {"tau": 0.0}, {"tau": 1e-9}),
    ("sac.tau", {"tau": 1.0 + 1e-9}, {"tau": 1.0}),
    ("sac.gamma", {"gamma": -1e-9}, {"gamma": 0.0}),
    ("sac.gamma", {"gamma": 1.0 + 1e-9}, {"gamma": 1.0}),
    ("sac.train_freq", {"train_freq": 0}, {"train_freq": 1}),
    ("sac.train_freq", {"gradient_steps": 0}, {"gradient_steps": 1}),
    ("sac.ent_coef", {"ent_coef": "0"}, {"ent_coef": "1e-12"}),
    ("sac.net_arch", {"net_arch": []}, {"net_arch": [1]}),
    ("sac.net_arch", {"net_arch": [4, 0]}, {"net_arch": [4, 1]}),
    ("sac.threads", {"threads": 0}, {"threads": 1}),
]


@pytest.mark.parametrize("key, refused, accepted", SAC_EDGES,
                         ids=[f"{k}:{r}" for k, r, _ in SAC_EDGES])
def test_each_sac_bound_refuses_its_edge_and_accepts_the_next_value(key, refused, accepted,
                                                                   tmp_path):
    path = tmp_path / "sac.yaml"
    path.write_text(yaml.safe_dump({"sac": refused}))
    with pytest.raises(ConfigError) as e:
        load_sac_config(path)
    assert str(e.value).startswith(key), str(e.value)
    path.write_text(yaml.safe_dump({"sac": accepted}))
    load_sac_config(path)


@pytest.mark.parametrize("top, key", [({"steps_per_generation": 0}, "steps_per_generation"),
                                      ({"generations": 0}, "generations"),
                                      ({"seed": -1}, "seed")])
def test_sac_experiment_bounds(top, key, tmp_path):
    path = tmp_path / "sac.yaml"
    path.write_text(yaml.safe_dump(top))
    with pytest.raises(ConfigError, match=f"^{key}"):
        load_sac_config(path)
    path.write_text(yaml.safe_dump({k: v + 1 for k, v in top.items()}))
    load_sac_config(path)
