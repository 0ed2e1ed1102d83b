"""Rules of matpg.analysis.tables, one test each: the names and orders of the paper's tables,
a run's identity (_run_identity: which runs form one configuration), what load_runs reads and
refuses, the validation cases, and the published files' quirks. Expectations are written out
by hand."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from matpg.analysis import tables
from matpg.analysis.tables import (
    CONFIG_ORDER,
    DIFFICULTY_ORDER,
    GROUP_KEYS,
    OBSTACLE_NAMES,
    RUN_KEYS,
    _run_identity,
    default_reference_dir,
    load_runs,
    mixed_test_code,
    obstacle_names,
    obstacle_order,
    order_configurations,
    read_gecco_log,
    read_results_csv,
    validation_cases,
)

OBS = "Obstacles/HalfCheetahObstacles-v0"


def _folder(root: Path, name: str, config, metrics: pd.DataFrame | None = None) -> Path:
    """A run folder: ``config`` (mapping or YAML text) and a metrics table."""
    run = root / name
    run.mkdir(parents=True)
    text = config if isinstance(config, str) else yaml.safe_dump(config)
    (run / "config.yaml").write_text(text)
    if metrics is None:
        metrics = pd.DataFrame({"generation": [0, 1], "train_max": [1.0, 2.0]})
    metrics.to_csv(run / "metrics.csv", index=False)
    return run


# ------------------------------------------------------------------- names and orders


def test_constants_name_the_obstacles_configurations_and_keys():
    """The built-in obstacles by index, the paper's difficulty and configuration orders, the
    identification and group columns."""
    assert OBSTACLE_NAMES == {0: "Wall", 1: "Down", 2: "Jump", 3: "Stairs", 4: "Maze"}
    assert DIFFICULTY_ORDER == (0, 1, 4, 2, 3)
    assert CONFIG_ORDER == ("Tourn. MAPLE", "Tourn. MATPG", "Lexi. MAPLE", "Lexi. MATPG",
                            "Lexi. ep. MAPLE", "Lexi. ep. MATPG")
    assert RUN_KEYS == ["run", "seed", "name", "env", "algorithm", "selection", "n_obstacles",
                        "obstacles", "obstacle_names", "configuration"]
    assert GROUP_KEYS == ["configuration", "n_obstacles", "obstacles"]


def test_validation_cases_orders_obstacles_easiest_first_then_mixed_then_the_others():
    """Not cases: valid_sections_*, valid_seconds, an all-empty column, a text column. Known
    cases in the order wall, down, maze, jump, stairs, mixed; others as the columns come."""
    df = pd.DataFrame({
        "generation": [0, 1], "valid_zeta": [1.0, np.nan], "valid_mixed": [np.nan, 2.0],
        "valid_sections_wall": [1.0, 1.0], "valid_seconds": [0.1, 0.2],
        "valid_stairs": [1.0, 1.0], "valid_empty": [np.nan, np.nan], "valid_text": ["a", "b"],
        "valid_jump": [1.0, 1.0], "valid_wall": [1.0, 1.0], "valid_alpha": [3.0, 3.0],
        "valid_maze": [1.0, 1.0], "valid_down": [np.nan, 1.0], "train_max": [0.0, 0.0]})
    assert validation_cases(df) == ["wall", "down", "maze", "jump", "stairs", "mixed", "zeta",
                                    "alpha"]
    assert validation_cases(df[["generation", "valid_sections_wall", "valid_seconds"]]) == []
    # Numbers written as text (a CSV column read as object) still count.
    assert validation_cases(pd.DataFrame({"valid_main": ["", "3.5"]})) == ["main"]


def test_mixed_test_code_sorts_and_reverses_a_pair_with_wall():
    assert mixed_test_code([4, 1, 0]) == 14
    assert mixed_test_code([1, 0]) == 10
    assert mixed_test_code([3, 0, 3]) == 30
    assert mixed_test_code([0, 2, 3]) == 23  # three digits: the leading 0 is only dropped
    assert mixed_test_code([0]) == 0
    assert mixed_test_code([4]) == 4


def test_obstacle_names_adds_the_runs_own_without_changing_the_built_in_table():
    """The runs' (obstacles, obstacle_names) pairs name their indices; a plain run's empty
    pair names nothing; OBSTACLE_NAMES itself is left as it was."""
    runs = pd.DataFrame({"obstacles": ["5,0", "5,0", "", "6"],
                         "obstacle_names": ["Ramp,Wall", "Ramp,Wall", "", "Hurdle"]})
    names = obstacle_names(runs)
    assert names == {0: "Wall", 1: "Down", 2: "Jump", 3: "Stairs", 4: "Maze", 5: "Ramp",
                     6: "Hurdle"}
    assert 5 not in OBSTACLE_NAMES and obstacle_names(None) == OBSTACLE_NAMES
    assert obstacle_names(pd.DataFrame({"obstacles": ["0"]})) == OBSTACLE_NAMES


def test_obstacle_order_built_in_by_difficulty_then_own_ones_ascending():
    assert obstacle_order([7, 3, 5, 0, 2, 4, 1, 6, 5]) == [0, 1, 4, 2, 3, 5, 6, 7]
    assert obstacle_order(["9", 4, 8]) == [4, 8, 9]


def test_order_configurations_paper_order_then_the_others_sorted_once():
    labels = ["Zeta", "Lexi. ep. MATPG", "SAC", "Lexi. MATPG", "Alpha", "Tourn. MATPG",
              "SAC", "Lexi. MATPG (structure)", "Tourn. MAPLE"]
    assert order_configurations(labels) == [
        "Tourn. MAPLE", "Tourn. MATPG", "Lexi. MATPG", "Lexi. ep. MATPG", "Alpha",
        "Lexi. MATPG (structure)", "SAC", "Zeta"]


def test_default_reference_dir_is_shared_reference_beside_the_checkout():
    assert default_reference_dir("/a/b/repo") == Path("/a/b/shared/reference")


# ---------------------------------------------------------------------- _run_identity


def _identity(config, folder="folder"):
    return _run_identity(Path("/runs") / folder, config)


def test_identity_of_an_obstacle_run_lowercases_and_keeps_the_obstacles_order():
    """Algorithm and method lowercased; the obstacles joined in the config's order (not
    sorted), with their names; the label is selection then algorithm."""
    config = {"seed": 4, "name": "study", "env": {"id": OBS, "obstacles": [4, 0]},
              "graph": {"algorithm": "MATPG"}, "selection": {"method": "Lexicase"}}
    assert _identity(config) == {
        "seed": 4, "name": "study", "env": OBS, "algorithm": "matpg", "selection": "lexicase",
        "n_obstacles": 2, "obstacles": "4,0", "obstacle_names": "Maze,Wall",
        "configuration": "Lexi. MATPG"}


def test_identity_defaults_are_seed_0_maple_and_tournament():
    config = {"env": {"id": OBS, "obstacles": [1]}}
    assert _identity(config) == {
        "seed": 0, "name": "", "env": OBS, "algorithm": "maple", "selection": "tournament",
        "n_obstacles": 1, "obstacles": "1", "obstacle_names": "Down",
        "configuration": "Tourn. MAPLE"}


def test_identity_an_obstacle_env_without_obstacles_is_still_labelled_by_its_method():
    ident = _identity({"name": "x", "env": {"id": OBS}})
    assert ident["configuration"] == "Tourn. MAPLE"
    assert (ident["n_obstacles"], ident["obstacles"], ident["obstacle_names"]) == (0, "", "")


def test_identity_a_plain_env_id_with_obstacles_is_an_obstacle_run():
    ident = _identity({"name": "p", "env": {"id": "HalfCheetah-v5", "obstacles": [2]},
                       "graph": {"algorithm": "matpg"}})
    assert (ident["configuration"], ident["n_obstacles"], ident["obstacles"],
            ident["obstacle_names"]) == ("Tourn. MATPG", 1, "2", "Jump")


def test_identity_of_a_plain_run_is_its_config_name_else_its_folder():
    ident = _identity({"name": "smoke", "seed": 2, "env": {"id": "HalfCheetah-v5"},
                       "selection": {"method": "lexicase"}})
    assert ident == {"seed": 2, "name": "smoke", "env": "HalfCheetah-v5", "algorithm": "maple",
                     "selection": "lexicase", "n_obstacles": 0, "obstacles": "",
                     "obstacle_names": "", "configuration": "smoke"}
    assert _identity({"env": {"id": "HalfCheetah-v5"}}, "run_s3")["configuration"] == "run_s3"


def test_identity_of_a_sac_run_ignores_graph_and_selection():
    config = {"sac": {"lr": 0.001}, "graph": {"algorithm": "matpg"},
              "selection": {"method": "lexicase"}, "env": {"id": OBS, "obstacles": [3]}}
    ident = _identity(config)
    assert (ident["algorithm"], ident["selection"], ident["configuration"]) == ("sac", "", "SAC")
    assert (ident["n_obstacles"], ident["obstacles"]) == (1, "3")


@pytest.mark.parametrize("selection, label", [
    ({"method": "lexicase", "cases": "episodes"}, "Lexi. ep. MAPLE"),
    ({"method": "lexicase", "cases": "tasks"}, "Lexi. MAPLE"),
    ({"method": "tournament", "cases": "episodes"}, "Tourn. MAPLE"),  # episodes: lexicase only
    ({"method": "random"}, "Random MAPLE"),
])
def test_identity_selection_labels(selection, label):
    assert _identity({"env": {"id": OBS, "obstacles": [0]},
                      "selection": selection})["configuration"] == label


def test_identity_an_unknown_algorithm_is_written_in_capitals():
    assert _identity({"env": {"id": OBS, "obstacles": [0]},
                      "graph": {"algorithm": "tpg"}})["configuration"] == "Tourn. TPG"


@pytest.mark.parametrize("kwargs, label", [
    ({"observation": "structure"}, "Lexi. MATPG (structure)"),
    ({"observation": "index"}, "Lexi. MATPG"),
    ({"other": 1}, "Lexi. MATPG"),
])
def test_identity_agents_observing_anything_but_the_index_are_another_configuration(
        kwargs, label):
    config = {"env": {"id": OBS, "obstacles": [0, 1], "kwargs": kwargs},
              "graph": {"algorithm": "matpg"}, "selection": {"method": "lexicase"}}
    assert _identity(config)["configuration"] == label


def test_identity_names_a_runs_own_obstacles_from_its_config():
    config = {"env": {"id": OBS, "obstacles": [5, 0],
                      "user_obstacles": [{"name": "ramp"}, {"name": "hurdle"}]}}
    assert _identity(config)["obstacle_names"] == "Ramp,Wall"


# -------------------------------------------------------------------------- load_runs


def test_load_runs_puts_the_run_keys_first_then_the_metrics_columns(tmp_path):
    metrics = pd.DataFrame({"generation": [0, 1, 2], "train_max": [1.0, 2.0, 3.0],
                            "valid_wall": [5.0, np.nan, 7.0]})
    a = _folder(tmp_path, "a_s1", {"seed": 1, "env": {"id": OBS, "obstacles": [0]}}, metrics)
    b = _folder(tmp_path, "b_s2", {"seed": 2, "env": {"id": OBS, "obstacles": [0]}})
    df = load_runs([a, b])
    assert list(df.columns) == [*RUN_KEYS, "generation", "train_max", "valid_wall"]
    assert list(df["run"]) == ["a_s1"] * 3 + ["b_s2"] * 2
    assert list(df["seed"]) == [1, 1, 1, 2, 2]
    assert list(df["generation"]) == [0, 1, 2, 0, 1]
    assert list(df.index) == [0, 1, 2, 3, 4]
    assert np.isnan(df.loc[1, "valid_wall"]) and np.isnan(df.loc[3, "valid_wall"])


def test_load_runs_names_runs_by_folder_unless_two_folders_share_a_name(tmp_path):
    config = {"env": {"id": OBS, "obstacles": [0]}}
    a = _folder(tmp_path / "x", "run", config)
    b = _folder(tmp_path / "y", "run", config)
    c = _folder(tmp_path / "y", "other", config)
    assert set(load_runs([a, b])["run"]) == {str(a), str(b)}
    assert set(load_runs([a, c])["run"]) == {"run", "other"}


def test_load_runs_of_a_metrics_file_with_a_header_only_adds_no_rows(tmp_path):
    config = {"env": {"id": OBS, "obstacles": [0, 5], "user_obstacles": [{"name": "ramp"}]}}
    empty = _folder(tmp_path, "empty", config, pd.DataFrame({"generation": []}))
    full = _folder(tmp_path, "full", config)
    df = load_runs([empty, full])
    assert list(df["run"]) == ["full", "full"]


def test_load_runs_of_an_empty_config_is_a_plain_run_named_by_its_folder(tmp_path):
    df = load_runs([_folder(tmp_path, "bare_run", "")])
    assert (df["configuration"] == "bare_run").all() and (df["seed"] == 0).all()
    assert (df["n_obstacles"] == 0).all()


@pytest.mark.parametrize("config, metrics, message", [
    ("a: [1", "generation\n0\n", "config.yaml is not valid YAML"),
    ("- 1\n- 2\n", "generation\n0\n", "config.yaml is not a mapping"),
    ("name: x\n", "", "metrics.csv is empty"),
    ("name: x\n", "gen,score\n0,1\n", "metrics.csv has no 'generation' column"),
])
def test_load_runs_refuses_damaged_folders(tmp_path, config, metrics, message):
    run = tmp_path / "damaged"
    run.mkdir()
    (run / "config.yaml").write_text(config)
    (run / "metrics.csv").write_text(metrics)
    with pytest.raises(ValueError, match=f"damaged: {message}"):
        load_runs([run])


@pytest.mark.parametrize("obstacles", [[5], [-1], [True], ["1"], [0, 4, 5]])
def test_load_runs_refuses_obstacles_the_registry_lacks(tmp_path, obstacles):
    run = _folder(tmp_path, "r", {"env": {"id": OBS, "obstacles": obstacles}})
    known = "0 Wall, 1 Down, 2 Jump, 3 Stairs, 4 Maze"
    with pytest.raises(ValueError, match=rf"env\.obstacles: no obstacle .* \(known: {known}\)"):
        load_runs([run])


def test_load_runs_accepts_the_last_obstacle_of_the_registry_own_ones_included(tmp_path):
    own = {"user_obstacles": [{"name": "ramp"}]}
    ok = _folder(tmp_path, "ok", {"env": {"id": OBS, "obstacles": [4, 5], **own}})
    assert load_runs([ok])["obstacle_names"].iloc[0] == "Maze,Ramp"
    bad = _folder(tmp_path, "bad", {"env": {"id": OBS, "obstacles": [6], **own}})
    with pytest.raises(ValueError, match=r"no obstacle 6 \(known: .*4 Maze, 5 Ramp\)"):
        load_runs([bad])


def test_load_runs_refuses_an_own_obstacle_without_a_name(tmp_path):
    run = _folder(tmp_path, "r", {"env": {"id": OBS, "obstacles": [0],
                                          "user_obstacles": [{"shape": "box"}]}})
    with pytest.raises(ValueError, match="env.user_obstacles: an obstacle without a name"):
        load_runs([run])


def test_load_runs_refuses_two_names_for_one_obstacle_and_accepts_one(tmp_path):
    def run(name, label):
        return _folder(tmp_path, name, {"env": {"id": OBS, "obstacles": [0, 5],
                                                "user_obstacles": [{"name": label}]}})

    a, b, c = run("a", "ramp"), run("b", "hurdle"), run("c", "ramp")
    with pytest.raises(ValueError, match=r"run folders a and b name obstacle 5 differently "
                                         r"\(Ramp, Hurdle\)"):
        load_runs([a, b])
    assert set(load_runs([a, c])["obstacle_names"]) == {"Wall,Ramp"}


# ------------------------------------------------------------------- published files


def test_read_results_csv_keeps_obstacle_train_as_text_and_drops_unnamed_columns(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(",environment,obstacleTrain,,score\n0,hc,01423,,1.5\n1,hc,none,,2.5\n"
                    "2,hc,0,,3.5\n")
    df = read_results_csv(path)
    assert list(df.columns) == ["environment", "obstacleTrain", "score"]
    assert list(df["obstacleTrain"]) == ["01423", "none", "0"]
    assert list(df["score"]) == [1.5, 2.5, 3.5]
    # All digits (dataOneObstacle.csv has no 'none' row in some cuts): still text.
    path.write_text("obstacleTrain,score\n01,1.0\n0,2.0\n")
    assert list(read_results_csv(path)["obstacleTrain"]) == ["01", "0"]


def test_read_gecco_log_reads_rows_by_their_field_count(tmp_path):
    """11 fields: no Valid, T_decim and T_total merged (times empty); 12: no Valid; 14: Valid,
    times merged; 15: all. Headers are skipped; another count is refused."""
    path = tmp_path / "log.std"
    path.write_text("   Gen NbVert\n"
                    "0 10 3 1 -1 0 5 0.1 0.2 0.3 9.912345\n"
                    "1 11 4 2 -1 0 6 0.1 0.2 0.3 0.4 1.0\n"
                    "2 12 5 3 -1 0 7 1 2 8 0.1 0.2 0.3 9.912345\n"
                    "3 13 6 4 -1 0 9 1 2 9 0.1 0.2 0.3 0.4 2.0\n")
    log = read_gecco_log(path)
    assert list(log["generation"]) == [0, 1, 2, 3]
    assert list(log["n_team_roots"]) == [1, 2, 3, 4]
    for c in ("generation", "n_vertices", "n_action_roots", "n_team_roots"):
        assert log[c].dtype == np.int64
    np.testing.assert_array_equal(log["train_max"], [5.0, 6.0, 7.0, 9.0])
    np.testing.assert_array_equal(log["valid_max"], [np.nan, np.nan, 8.0, 9.0])
    np.testing.assert_array_equal(log["t_total"], [np.nan, 1.0, np.nan, 2.0])
    np.testing.assert_array_equal(log["t_mutat"], [np.nan, 0.1, np.nan, 0.1])
    path.write_text("0 10 3 1 -1 0 5 1 2 0.1 0.2 0.3 0.4\n")
    with pytest.raises(ValueError, match="cannot read row with 13 fields"):
        read_gecco_log(path)


def test_module_lists_what_it_exports():
    for name in tables.__all__:
        assert hasattr(tables, name), name


@pytest.mark.parametrize("scalar", [2, 7])
def test_load_runs_refuses_a_scalar_obstacle_list(tmp_path, scalar):
    """env.obstacles must be a list: a single number, known (2) or not (7), is refused in
    one line."""
    run = _folder(tmp_path, "r", {"env": {"id": OBS, "obstacles": scalar}})
    with pytest.raises(ValueError, match=r"env.obstacles: expected a list of obstacle "
                                         rf"indices, found {scalar}"):
        load_runs([run])
