"""Error paths of the analysis functions that no other test reaches: type and message."""

import re

import numpy as np
import pandas as pd
import pytest

from matpg.analysis.report import write_run_report
from matpg.analysis.stats import (
    body_size_ratios,
    difficulty_auc,
    transfer_tables,
    welch_from_stats,
    welch_table_from_stats,
)
from matpg.analysis.tables import load_runs, read_gecco_log, read_gecco_logs

# ------------------------------------------------------------------------------ report.py


def _retest(path, **columns):
    pd.DataFrame(columns).to_csv(path, index=False)
    return path


def test_write_run_report_without_runs_or_retests_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no run folders and no re-test tables"):
        write_run_report([], tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_write_run_report_of_retests_alone_is_accepted(tmp_path):
    table = _retest(tmp_path / "t.csv", tasksTrained=["twoTasks"], score=[1.0])
    written = write_run_report([], tmp_path / "out", retests=[table])
    assert tmp_path / "out" / "report.md" in written


def test_a_retest_table_without_a_score_column_is_refused(tmp_path):
    table = _retest(tmp_path / "t.csv", obstacleTrain=["0"], points=[1.0])
    with pytest.raises(ValueError, match=r"t\.csv: not a re-test table \(no 'score' column\)"):
        write_run_report([], tmp_path / "out", retests=[table])


def test_a_retest_table_without_obstacle_train_or_tasks_trained_is_refused(tmp_path):
    table = _retest(tmp_path / "t.csv", trained=["0"], score=[1.0])
    with pytest.raises(ValueError, match=r"not a re-test table \(no 'obstacleTrain' column\)"):
        write_run_report([], tmp_path / "out", retests=[table])


# ------------------------------------------------------------------------------- stats.py


def test_difficulty_auc_needs_at_least_one_point():
    with pytest.raises(ValueError, match=r"n_points >= 1, found \(0, 2\)"):
        difficulty_auc(np.zeros((0, 2)), np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"n_points >= 1, found \(0, 1\)"):
        difficulty_auc(np.zeros(0), np.zeros(0))
    with pytest.raises(ValueError, match=r"mu must be \(n_points, n_tasks\)"):
        difficulty_auc(np.ones((1, 1, 1)), np.zeros((1, 1, 1)))
    # One point is enough: (mu - sigma) / mu.
    np.testing.assert_allclose(difficulty_auc([[4.0, 2.0]], [[1.0, 1.0]]), [0.75, 0.5])


def _episodes(pairs):
    """One row per (test, train, score)."""
    return pd.DataFrame(pairs, columns=["obstacleTest", "obstacleTrain", "score"])


def test_transfer_normalisation_needs_each_rows_diagonal():
    df = _episodes([(0, "1", 3.0), (0, "none", 1.0), (1, "1", 2.0), (1, "none", 1.0)])
    with pytest.raises(KeyError, match=r"no training column for test obstacle 0 in "
                                       r"\['1', 'none'\]"):
        transfer_tables(df)
    # The column may be the row's label as a string: rows 0 and 1 both have theirs.
    df = _episodes([(0, "0", 3.0), (0, "1", 2.0), (1, "0", 1.0), (1, "1", 5.0)])
    _, norm = transfer_tables(df)
    assert norm.loc[0, "0"] == 1.0 and norm.loc[1, "1"] == 1.0


def test_welch_from_stats_needs_two_values_in_each_sample():
    with pytest.raises(ValueError, match="each sample needs >= 2 values, found n_a=1, n_b=5"):
        welch_from_stats(1.0, 0.5, 1, 2.0, 0.5, 5)
    with pytest.raises(ValueError, match="found n_a=5, n_b=1"):
        welch_from_stats(1.0, 0.5, 5, 2.0, 0.5, 1)
    res = welch_from_stats(1.0, 0.5, 2, 2.0, 0.5, 2)  # two values each: accepted
    assert np.isfinite(res.t) and res.df == pytest.approx(2.0)


def test_welch_table_from_stats_needs_the_reference_in_the_summary():
    summary = {"A": (1.0, 0.5, 5), "B": (2.0, 0.5, 5)}
    with pytest.raises(KeyError, match=r"reference 'C' not in summary \['A', 'B'\]"):
        welch_table_from_stats(summary, "C")
    assert list(welch_table_from_stats(summary, "A").index) == ["B"]


def test_body_size_ratios_needs_the_reference_body():
    df = pd.DataFrame({"bodyChanged": ["foot,big", "foot,small"], "score": [1.0, 2.0]})
    with pytest.raises(KeyError, match=r"reference body 'classic' not in \['foot,big', "
                                       r"'foot,small'\]"):
        body_size_ratios(df)
    assert body_size_ratios(df, reference="foot,big")["ratio"].tolist() == [1.0, 2.0]


# ------------------------------------------------------------------------------ tables.py


def _run_folder(path, config="name: a\nseed: 0\nenv: {id: HalfCheetah-v5}\n",
                metrics="generation,train_max\n0,1.0\n"):
    path.mkdir()
    (path / "config.yaml").write_text(config)
    (path / "metrics.csv").write_text(metrics)
    return path


def test_a_sound_run_folder_loads(tmp_path):
    runs = load_runs([_run_folder(tmp_path / "r")])
    assert runs["generation"].tolist() == [0] and runs["name"].tolist() == ["a"]


@pytest.mark.parametrize("config,message", [
    ("name: a\nenv: {id: Obstacles/HalfCheetahObstacles-v0, obstacles: [0],\n"
     "      user_obstacles: [{geoms: []}]}\n",
     "env.user_obstacles: an obstacle without a name"),
    ("name: [unclosed\n", "config.yaml is not valid YAML"),
    ("- name\n- seed\n", "config.yaml is not a mapping"),
], ids=["unnamed user obstacle", "not yaml", "not a mapping"])
def test_a_config_yaml_that_cannot_be_read_as_a_run_is_refused(tmp_path, config, message):
    with pytest.raises(ValueError, match=message):
        load_runs([_run_folder(tmp_path / "r", config=config)])


def test_a_named_user_obstacle_is_accepted(tmp_path):
    run = _run_folder(tmp_path / "r", config=(
        "name: a\nenv: {id: Obstacles/HalfCheetahObstacles-v0, obstacles: [0, 5],\n"
        "      user_obstacles: [{name: hurdle}]}\n"))
    assert load_runs([run])["obstacle_names"].tolist() == ["Wall,Hurdle"]


def test_an_empty_config_counts_as_an_empty_mapping(tmp_path):
    runs = load_runs([_run_folder(tmp_path / "r", config="")])
    assert runs["configuration"].tolist() == ["r"]


def test_an_empty_metrics_file_is_refused(tmp_path):
    run = _run_folder(tmp_path / "r", metrics="")
    with pytest.raises(ValueError, match="metrics.csv is empty"):
        load_runs([run])


def test_metrics_without_a_generation_column_are_refused(tmp_path):
    run = _run_folder(tmp_path / "r", metrics="gen,train_max\n0,1.0\n")
    with pytest.raises(ValueError, match="metrics.csv has no 'generation' column"):
        load_runs([run])


_HEADER = "   Gen   NbVert   ...\n           Min Avg Max\n"


@pytest.mark.parametrize("n", [10, 13, 16])
def test_a_gecco_row_with_another_field_count_is_refused(tmp_path, n):
    path = tmp_path / "log.std"
    path.write_text(_HEADER + " ".join(["1"] * n) + "\n")
    with pytest.raises(ValueError, match=f"cannot read row with {n} fields"):
        read_gecco_log(path)


@pytest.mark.parametrize("n", [11, 12, 14, 15])
def test_gecco_rows_of_the_known_field_counts_are_read(tmp_path, n):
    path = tmp_path / "log.std"
    path.write_text(_HEADER + " ".join(["1"] * n) + "\n")
    df = read_gecco_log(path)
    assert len(df) == 1 and df["train_max"].iloc[0] == 1.0
    assert np.isnan(df["valid_max"].iloc[0]) == (n < 14)


def test_read_gecco_logs_of_a_folder_without_logs_names_the_pattern_and_folder(tmp_path):
    with pytest.raises(FileNotFoundError, match=re.escape(f"no x.*.std in {tmp_path}")):
        read_gecco_logs(tmp_path, pattern="x.*.std")
    (tmp_path / "x.seed4.std").write_text(_HEADER + " ".join(["1"] * 12) + "\n")
    assert read_gecco_logs(tmp_path, pattern="x.*.std")["seed"].tolist() == [4]


def test_t1_second_half_takes_the_multi_obstacle_champions_only(tmp_path):
    """Re-tests of a Wall-and-Down champion next to a Down-only one: T1's second half (the
    multi-obstacle champions) has the first only (for the fifth round's R22)."""
    rows = []
    for trained in ("01", "1"):
        for test in (0, 1):
            for seed in (0, 1):
                rows.append({"folder": "naive_lexicase_matpg", "obstacleTrain": trained,
                             "obstacleTest": test, "seedTraining": seed, "score": 100.0 + test,
                             "bodyChanged": "classic", "tasksTrained": "twoTasks"})
    table = _retest(tmp_path / "t.csv", **pd.DataFrame(rows).to_dict("list"))
    write_run_report([], tmp_path / "out", retests=[table])
    t1 = pd.read_csv(tmp_path / "out" / "table1_mixed.csv", dtype={"obstacleTrain": str})
    assert t1["obstacleTrain"].tolist() == ["01"]
