"""Hand-computed cases for analysis helpers otherwise reached only through larger reports."""

import math

import numpy as np
import pandas as pd
import pytest

from matpg.analysis.run_stats import common_finals, final_samples
from matpg.analysis.stats import cohens_d_from_stats, mean_sd, named_transfer, transfer_tables
from matpg.analysis.tables import obstacle_order, order_configurations, read_gecco_logs

NAN = math.nan

# ------------------------------------------------------------------ run_stats


def test_common_finals_keeps_rows_at_their_own_obstacle_sets_latest_generation():
    """Each obstacle set has its own latest generation: 100 for "0,1" and 50 for
    "0,1,4"; rows below it, and rows with no validation (NaN), are left out."""
    finals = pd.DataFrame({
        "run": ["a", "b", "c", "d", "e", "f"],
        "n_obstacles": [2, 2, 2, 3, 3, 3],
        "obstacles": ["0,1", "0,1", "0,1", "0,1,4", "0,1,4", "0,1,4"],
        "final_generation": [100.0, 50.0, 100.0, 0.0, 50.0, NAN],
    }, index=[10, 11, 12, 13, 14, 15])
    out = common_finals(finals)
    assert list(out["run"]) == ["a", "c", "e"]
    assert list(out.index) == [10, 12, 14]  # rows of finals, not a rebuilt table
    pd.testing.assert_frame_equal(out, finals.loc[[10, 12, 14]])


def test_common_finals_of_an_empty_table_is_that_table():
    finals = pd.DataFrame(columns=["run", "n_obstacles", "obstacles", "final_generation"])
    out = common_finals(finals)
    assert out.empty
    assert list(out.columns) == list(finals.columns)


_RUN_KEY_DEFAULTS = {"name": "study", "env": "Obstacles/HalfCheetah", "algorithm": "maple",
                     "selection": "tournament", "obstacle_names": ""}


def _run(run, configuration, seed, n, obstacles, scores):
    """``load_runs`` rows of one run: ``scores`` maps generation -> (valid_wall,
    valid_mixed), NaN where that case was not validated."""
    return [{"run": run, "seed": seed, **_RUN_KEY_DEFAULTS, "n_obstacles": n,
             "obstacles": obstacles, "configuration": configuration, "generation": g,
             "valid_wall": wall, "valid_sections_wall": 1.0,
             "valid_mixed": mixed, "valid_sections_mixed": 2.0}
            for g, (wall, mixed) in scores.items()]


def _study():
    rows = [
        # Obstacle set "0,1,4" comes first in the table: the result is keyed in sorted order.
        *_run("b1", "Tourn. MATPG", 0, 3, "0,1,4", {0: (1.0, 7.0), 1: (NAN, NAN)}),
        # Never validated: no final generation, no sample.
        *_run("b2", "Lexi. MAPLE", 0, 3, "0,1,4", {0: (NAN, NAN)}),
        # Lexi. MATPG appears before Tourn. MAPLE: the samples come in the paper's order.
        *_run("a1", "Lexi. MATPG", 0, 2, "0,1",
              {0: (1.0, 5.0), 1: (NAN, NAN), 2: (3.0, 30.0)}),
        *_run("a2", "Lexi. MATPG", 1, 2, "0,1", {0: (1.0, 6.0), 2: (4.0, 20.0)}),
        # Last logged generation 3 is not validated: its score is generation 2's.
        *_run("a3", "Tourn. MAPLE", 0, 2, "0,1",
              {0: (1.0, 8.0), 2: (2.0, 10.0), 3: (NAN, NAN)}),
        # Still at generation 0: left out of the samples taken at generation 2.
        *_run("a4", "Tourn. MAPLE", 1, 2, "0,1", {0: (9.0, 99.0)}),
        # Validated at generation 2 on wall only: no mixed sample (not a NaN one).
        *_run("a5", "Lexi. MAPLE", 0, 2, "0,1", {0: (1.0, NAN), 2: (5.0, NAN)}),
    ]
    return pd.DataFrame(rows)


def test_final_samples_takes_each_runs_last_validated_generation():
    samples = final_samples(_study(), "mixed")
    assert list(samples) == [(2, "0,1"), (3, "0,1,4")]
    assert all(type(n) is int and type(o) is str for n, o in samples)
    assert list(samples[(2, "0,1")]) == ["Tourn. MAPLE", "Lexi. MATPG"]
    np.testing.assert_array_equal(samples[(2, "0,1")]["Tourn. MAPLE"], [10.0])
    np.testing.assert_array_equal(np.sort(samples[(2, "0,1")]["Lexi. MATPG"]), [20.0, 30.0])
    assert list(samples[(3, "0,1,4")]) == ["Tourn. MATPG"]
    np.testing.assert_array_equal(samples[(3, "0,1,4")]["Tourn. MATPG"], [7.0])
    for by_conf in samples.values():
        for v in by_conf.values():
            assert v.dtype == np.float64 and v.ndim == 1


def test_final_samples_of_another_case_uses_that_cases_scores():
    """The wall case: Lexi. MAPLE (a5) now has a score at generation 2."""
    samples = final_samples(_study(), "wall")
    assert list(samples[(2, "0,1")]) == ["Tourn. MAPLE", "Lexi. MAPLE", "Lexi. MATPG"]
    np.testing.assert_array_equal(samples[(2, "0,1")]["Lexi. MAPLE"], [5.0])
    np.testing.assert_array_equal(samples[(2, "0,1")]["Tourn. MAPLE"], [2.0])
    np.testing.assert_array_equal(np.sort(samples[(2, "0,1")]["Lexi. MATPG"]), [3.0, 4.0])
    np.testing.assert_array_equal(samples[(3, "0,1,4")]["Tourn. MATPG"], [1.0])


def test_final_samples_of_a_case_the_runs_lack_is_empty():
    assert final_samples(_study(), "stairs") == {}


# ---------------------------------------------------------------------- stats


def test_cohens_d_from_stats_divides_by_the_average_variance():
    """(10 - 6) / sqrt((3^2 + 1^2) / 2) = 4 / sqrt(5)."""
    assert cohens_d_from_stats(10.0, 3.0, 6.0, 1.0) == pytest.approx(4 / math.sqrt(5))
    assert cohens_d_from_stats(6.0, 1.0, 10.0, 3.0) == pytest.approx(-4 / math.sqrt(5))


def test_cohens_d_from_stats_equals_the_classic_pooled_d_for_equal_sizes():
    n = 10
    pooled = math.sqrt(((n - 1) * 2.5**2 + (n - 1) * 0.5**2) / (2 * n - 2))
    assert cohens_d_from_stats(3.0, 2.5, 1.5, 0.5) == pytest.approx(1.5 / pooled)


def test_cohens_d_from_stats_is_nan_only_when_both_sds_are_zero():
    assert math.isnan(cohens_d_from_stats(5.0, 0.0, 5.0, 0.0))
    assert math.isnan(cohens_d_from_stats(7.0, 0.0, 5.0, 0.0))
    # One sd of 2: pooled sqrt(4 / 2) = sqrt(2).
    assert cohens_d_from_stats(7.0, 0.0, 5.0, 2.0) == pytest.approx(2 / math.sqrt(2))


@pytest.mark.filterwarnings("error")
def test_mean_sd_drops_nan_and_uses_ddof_1():
    """[1, 2, 4]: mean 7/3; squared deviations 16/9 + 1/9 + 25/9 = 42/9, / (3 - 1)."""
    mean, sd, n = mean_sd([1.0, NAN, 2.0, 4.0])
    assert mean == pytest.approx(7 / 3)
    assert sd == pytest.approx(math.sqrt(21 / 9))
    assert n == 3
    assert mean_sd(pd.Series([4.0, NAN, 2.0, 1.0])) == (mean, sd, 3)


@pytest.mark.filterwarnings("error")
def test_mean_sd_of_one_value_has_no_sd_and_of_none_no_mean():
    mean, sd, n = mean_sd(np.array([5.0, NAN]))
    assert (mean, n) == (5.0, 1) and math.isnan(sd)
    for empty in ([], [NAN, NAN]):
        mean, sd, n = mean_sd(empty)
        assert math.isnan(mean) and math.isnan(sd) and n == 0


def test_named_transfer_names_tested_rows_and_trained_columns():
    """Rows are test obstacles, columns training conditions ("none": the plain env);
    the matrix is not square, so swapping the two would change its shape."""
    matrix = pd.DataFrame([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], index=[0, 4],
                          columns=["1", "none", "4"])
    out = named_transfer(matrix)
    assert list(out.index) == ["Wall", "Maze"]
    assert list(out.columns) == ["Down", "None", "Maze"]
    assert out.index.name == "tested_on" and out.columns.name == "trained_on"
    assert out.loc["Maze", "None"] == 5.0 and out.loc["Wall", "Maze"] == 3.0
    np.testing.assert_array_equal(out.to_numpy(), matrix.to_numpy())


def test_named_transfer_uses_the_given_names():
    matrix = pd.DataFrame([[1.0, 2.0]], index=["5"], columns=[5, "none"])
    out = named_transfer(matrix, {5: "Ramp"})
    assert list(out.index) == ["Ramp"] and list(out.columns) == ["Ramp", "None"]


def test_transfer_tables_gives_raw_means_then_row_min_max_normalised():
    """Raw cell = mean over that (test, train) pair; normalised cell =
    (cell - row min) / (diagonal - row min), the row min over every column, none too:

    test 0: '0' mean(10, 20) = 15, '1' 5, none 25 -> (15-5)/10 = 1, 0, (25-5)/10 = 2
    test 1: '0' 8, '1' mean(12, 16) = 14, none 2 -> (8-2)/12 = 0.5, 1, 0
    """
    df = pd.DataFrame({
        "obstacleTrain": ["none", "1", "0", "0", "1", "none", "0", "1"],
        "obstacleTest": [1, 1, 1, 0, 0, 0, 0, 1],
        "score": [2.0, 12.0, 8.0, 10.0, 5.0, 25.0, 20.0, 16.0],
    })
    raw, norm = transfer_tables(df)
    expected_raw = pd.DataFrame([[15.0, 5.0, 25.0], [8.0, 14.0, 2.0]], index=[0, 1],
                                columns=["0", "1", "none"])
    expected_norm = pd.DataFrame([[1.0, 0.0, 2.0], [0.5, 1.0, 0.0]], index=[0, 1],
                                 columns=["0", "1", "none"])
    pd.testing.assert_frame_equal(raw, expected_raw, check_names=False)
    pd.testing.assert_frame_equal(norm, expected_norm, check_names=False)


# --------------------------------------------------------------------- tables


def test_obstacle_order_puts_built_in_obstacles_by_difficulty_then_others_ascending():
    """Built-in difficulty order is Wall 0, Down 1, Maze 4, Jump 2, Stairs 3."""
    assert obstacle_order([7, 3, 0, 4, 4, 5, 6]) == [0, 4, 3, 5, 6, 7]
    assert obstacle_order(iter(["2", 1, 3, "4"])) == [1, 4, 2, 3]
    assert obstacle_order([]) == []


def test_order_configurations_paper_order_first_then_others_sorted_once_each():
    labels = ["Lexi. MATPG", "SAC", "Tourn. MAPLE", "Lexi. MATPG", "Custom", "SAC",
              "Lexi. ep. MAPLE"]
    expected = ["Tourn. MAPLE", "Lexi. MATPG", "Lexi. ep. MAPLE", "Custom", "SAC"]
    assert order_configurations(labels) == expected
    assert order_configurations(pd.Series(labels)) == expected
    assert order_configurations(["Zeta", "Alpha"]) == ["Alpha", "Zeta"]
    assert order_configurations([]) == []


_HEADER = ("Gen NbVert NbActR NbTeamR    Train               Valid            Times\n"
           "                         Min Avg Max          Min Avg Max     mutat eval valid "
           "decim total\n")


def _gecco_row(gen, train_max, valid_max=None):
    """A data row: 7 fields, the 3 Valid fields on validated rows only, then 5 times."""
    valid = f" 1.0 2.0 {valid_max}" if valid_max is not None else ""
    return f"{gen} 10 3 0 -5.0 0.5 {train_max}{valid} 0.1 0.2 0.3 0.4 1.0\n"


def test_read_gecco_logs_reads_seeds_from_names_and_sorts_by_seed_then_generation(tmp_path):
    """seed10 sorts before seed2 as a file name but after it as a seed; seed 2's rows are
    written out of generation order."""
    (tmp_path / "MAPLE.half_cheetah.seed10.std").write_text(
        _HEADER + _gecco_row(0, 100.0, 90.0) + _gecco_row(1, 110.0))
    (tmp_path / "MAPLE.half_cheetah.seed2.std").write_text(
        _HEADER + _gecco_row(1, 21.0) + _gecco_row(0, 20.0, 19.0))
    (tmp_path / "TPG.half_cheetah.seed3.std").write_text(_HEADER + _gecco_row(0, 3.0))
    df = read_gecco_logs(tmp_path)
    assert list(df.columns) == ["seed", "generation", "n_vertices", "n_action_roots",
                                "n_team_roots", "train_min", "train_avg", "train_max",
                                "valid_min", "valid_avg", "valid_max", "t_mutat", "t_eval",
                                "t_valid", "t_decim", "t_total"]
    assert list(df["seed"]) == [2, 2, 10, 10]
    assert list(df["generation"]) == [0, 1, 0, 1]
    assert list(df["train_max"]) == [20.0, 21.0, 100.0, 110.0]
    np.testing.assert_array_equal(df["valid_max"], [19.0, NAN, 90.0, NAN])
    assert list(df.index) == [0, 1, 2, 3]


def test_read_gecco_logs_reads_out_k_names_with_another_pattern(tmp_path):
    (tmp_path / "run.out.7.std").write_text(_HEADER + _gecco_row(0, 7.0))
    (tmp_path / "run.out.3.std").write_text(_HEADER + _gecco_row(0, 3.0))
    df = read_gecco_logs(tmp_path, pattern="run.out.*.std")
    assert list(df["seed"]) == [3, 7]
    assert list(df["train_max"]) == [3.0, 7.0]


def test_read_gecco_logs_without_a_matching_file_raises(tmp_path):
    (tmp_path / "TPG.half_cheetah.seed0.std").write_text(_HEADER + _gecco_row(0, 1.0))
    with pytest.raises(FileNotFoundError, match="MAPLE.half_cheetah"):
        read_gecco_logs(tmp_path)


def test_seed_power_first_share_is_per_draw_over_all_the_others():
    """``first_share``: the share of draws in which the reference's mean beats every other
    configuration's at once. Drawing all 3 seeds (one possible draw), the reference is ahead
    of one configuration and behind the other: never first, 0.0 (not 0.5)."""
    from matpg.analysis.run_stats import seed_power

    rows = [{"taskGroup": "twoTasks", "Type": "Naive", "Gen": 50, "folder": f, "seed": i,
             "ValidationScoreObs01": v}
            for f, vals in (("Lexi.MATPG", [5.0, 6, 7]), ("Lexi.MAPLE", [1.0, 2, 3]),
                            ("Tourn.MAPLE", [10.0, 11, 12]))
            for i, v in enumerate(vals)]
    table = seed_power(pd.DataFrame(rows), 50, n_seeds=(3,), draws=4)
    drawn = table[table.p_all.isna()]
    assert drawn["first_share"].tolist() == [0.0, 0.0]


def test_gecco_training_table_min_and_max_are_over_each_configurations_runs():
    from matpg.analysis.run_stats import gecco_training_table

    logs = pd.DataFrame({"seed": [0, 1], "generation": [0, 0], "train_max": [10.0, 20.0]})
    runs = pd.DataFrame({"run": ["a", "b", "c", "d"], "configuration": ["x", "x", "x", "y"],
                         "generation": [0, 0, 0, 0], "train_max": [1.0, 7.0, 3.0, 9.0]})
    t = gecco_training_table(logs, runs, 0).set_index("generation")
    assert (t.loc[0, "x_min"], t.loc[0, "x_mean"], t.loc[0, "x_max"]) == (1.0, 11.0 / 3, 7.0)
    assert (t.loc[0, "y_min"], t.loc[0, "y_max"], t.loc[0, "y_seeds"]) == (9.0, 9.0, 1)


def test_table1_population_leaves_the_obstacles_a_set_did_not_train_empty():
    """Runs on Wall and Down next to runs on Wall, Down and Maze: the first set's row has no
    Maze cell (not an empty one with n = 0), the second set's has it."""
    from matpg.analysis.run_stats import table1_population

    rows = []
    for obstacles, maze in (("0,1", np.nan), ("0,1,4", 50.0)):
        for seed in (0, 1):
            rows.append({"run": f"r{obstacles}_{seed}", "seed": seed, "name": "n", "env": "e",
                         "algorithm": "maple", "selection": "lexicase",
                         "n_obstacles": len(obstacles.split(",")), "obstacles": obstacles,
                         "obstacle_names": obstacles.replace("0", "Wall").replace(
                             "1", "Down").replace("4", "Maze"), "configuration": "Lexi. MAPLE",
                         "generation": 0, "valid_wall": 100.0 + seed, "valid_down": 200.0,
                         "valid_maze": maze, "valid_mixed": 1.0})
    table = table1_population(pd.DataFrame(rows), {0: 100.0, 1: 200.0, 4: 50.0},
                              obstacles=(0, 1, 4)).set_index("obstacles")
    assert pd.isna(table.loc["0,1", "Maze_n"]) and pd.isna(table.loc["0,1", "Maze"])
    assert table.loc["0,1,4", "Maze_n"] == 2 and table.loc["0,1,4", "Maze_mean"] == 1.0
    assert table.loc["0,1", "Wall_mean"] == pytest.approx(1.005)
