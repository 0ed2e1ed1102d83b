"""Rules of matpg.analysis.run_stats, one test each: which generation a run's final score is
read at, how runs are grouped into configurations and obstacle sets, the order of rows and
columns, the means and sds, which runs enter the Welch test, T1's first half, the difficulty
study, Fig. 7, the comparison with the original's logs and the seed power. Expectations are
hand-computed, or scipy's for a statistic."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from matpg.analysis.run_stats import (
    difficulty_table,
    final_scores,
    gecco_final_scores,
    gecco_training_table,
    original_comparison,
    sample_efficiency,
    seed_power,
    single_obstacle_logs,
    summarise_runs,
    table1_population,
    welch_against,
)
from matpg.analysis.tables import RUN_KEYS, load_runs

NAN = math.nan
OBS = "Obstacles/HalfCheetahObstacles-v0"
_NAMES = {"0": "Wall", "1": "Down", "2": "Jump", "3": "Stairs", "4": "Maze"}


def _run(run, conf, seed, obstacles, columns, names=None):
    """``load_runs`` rows of one run: ``columns`` maps a column to its values per row
    (``generation`` among them)."""
    n = len(obstacles.split(",")) if obstacles else 0
    labels = names or ",".join(_NAMES[o] for o in obstacles.split(",") if o)
    length = len(columns["generation"])
    keys = {"run": run, "seed": seed, "name": "study", "env": OBS, "algorithm": "maple",
            "selection": "tournament", "n_obstacles": n, "obstacles": obstacles,
            "obstacle_names": labels, "configuration": conf}
    return [{**keys, **{c: v[i] for c, v in columns.items()}} for i in range(length)]


def _frame(*runs):
    return pd.DataFrame([row for run in runs for row in run])


def _final(run, conf, seed, obstacles, generation=4, **scores):
    """A run validated once, at ``generation``: ``scores`` maps a case to its score (its
    sections are the score's tens)."""
    columns = {"generation": [generation]}
    for case, v in scores.items():
        columns[f"valid_{case}"] = [v]
        columns[f"valid_sections_{case}"] = [NAN if np.isnan(v) else v // 10]
    return _run(run, conf, seed, obstacles, columns)


# ------------------------------------------------------------------------ final_scores


def test_final_scores_reads_each_case_at_its_last_validated_generation():
    """Rows out of generation order: each case's score is that of its largest validated
    generation; last_generation the largest logged one; final_generation the latest of the
    cases' generations; a run never validated has empty scores and no final generation.
    Rows come in the order the runs come; columns: run keys, the two generations, then
    score and sections per case (cases easiest obstacle first, mixed last)."""
    b = _run("b", "Lexi. MATPG", 1, "0,1", {
        "generation": [4, 5, 0, 2],
        "valid_mixed": [NAN, NAN, 2.0, 22.0], "valid_sections_mixed": [NAN, NAN, 0.0, NAN],
        "valid_wall": [40.0, NAN, 1.0, 20.0], "valid_sections_wall": [4.0, NAN, 0.0, 2.0]})
    a = _run("a", "Tourn. MAPLE", 0, "0,1", {
        "generation": [0, 1], "valid_mixed": [NAN, NAN], "valid_sections_mixed": [NAN, NAN],
        "valid_wall": [NAN, NAN], "valid_sections_wall": [NAN, NAN]})
    finals = final_scores(_frame(b, a))
    assert list(finals.columns) == [*RUN_KEYS, "last_generation", "final_generation",
                                    "valid_wall", "valid_sections_wall", "valid_mixed",
                                    "valid_sections_mixed"]
    assert list(finals["run"]) == ["b", "a"]
    rb, ra = finals.iloc[0], finals.iloc[1]
    assert (rb["last_generation"], rb["final_generation"]) == (5, 4)
    assert (rb["valid_wall"], rb["valid_sections_wall"]) == (40.0, 4.0)
    assert rb["valid_mixed"] == 22.0 and np.isnan(rb["valid_sections_mixed"])
    assert rb["seed"] == 1 and rb["configuration"] == "Lexi. MATPG"
    assert ra["last_generation"] == 1 and np.isnan(ra["final_generation"])
    assert np.isnan(ra["valid_wall"]) and np.isnan(ra["valid_mixed"])


def test_final_scores_without_sections_columns_leaves_sections_empty():
    df = _frame(_run("r", "Tourn. MAPLE", 0, "1", {"generation": [0, 1],
                                                   "valid_down": [3.0, 5.0]}))
    row = final_scores(df).iloc[0]
    assert row["valid_down"] == 5.0 and np.isnan(row["valid_sections_down"])
    assert row["final_generation"] == 1


def test_final_scores_of_no_rows_has_the_front_columns():
    empty = pd.DataFrame(columns=[*RUN_KEYS, "generation", "valid_wall"])
    assert list(final_scores(empty).columns) == [*RUN_KEYS, "last_generation",
                                                 "final_generation"]


def test_final_scores_of_a_metrics_file_with_blank_cells(tmp_path):
    """Blank cells (not validated) are skipped, the last row's blank too."""
    run = tmp_path / "r"
    run.mkdir()
    (run / "config.yaml").write_text(f"env: {{id: {OBS}, obstacles: [0]}}\n")
    (run / "metrics.csv").write_text("generation,valid_wall,valid_sections_wall\n"
                                     "0,1.5,0\n1,,\n2,3.5,2\n3,,\n")
    row = final_scores(load_runs([run])).iloc[0]
    assert (row["last_generation"], row["final_generation"]) == (3, 2)
    assert (row["valid_wall"], row["valid_sections_wall"]) == (3.5, 2.0)


# ---------------------------------------------------------------------- summarise_runs


def _summary_study():
    return _frame(
        _final("m1", "Lexi. MATPG", 10, "0,1", 4, mixed=10.0, wall=1.0),
        _final("m2", "Lexi. MATPG", 2, "0,1", 4, mixed=20.0, wall=1.0),
        _final("m3", "Lexi. MATPG", 5, "0,1", 2, mixed=60.0, wall=1.0),
        _final("c1", "Custom", 0, "0,1", mixed=1.0),
        _final("t1", "Tourn. MAPLE", 0, "0,1", mixed=7.0, wall=2.0),
        _final("e1", "Lexi. ep. MAPLE", 0, "0,1", mixed=NAN),
        _final("a1", "Alpha", 0, "0,1", mixed=2.0),
        _final("x1", "Tourn. MAPLE", 0, "0,1,4", mixed=NAN, wall=5.0),
        _final("l1", "Lexi. MAPLE", 0, "0,4", mixed=3.0),
        _final("l2", "Lexi. MAPLE", 1, "0,4", mixed=5.0),
        _final("p1", "smoke", 0, "", main=9.0),
    )


def test_summary_rows_are_ordered_by_obstacle_count_set_then_paper_configuration():
    """Plain first (0 obstacles); then by obstacle set; within a set the paper's order,
    then the other labels sorted."""
    s = summarise_runs(_summary_study())
    assert list(zip(s["n_obstacles"], s["obstacles"], s["configuration"], strict=True)) == [
        (0, "", "smoke"),
        (2, "0,1", "Tourn. MAPLE"), (2, "0,1", "Lexi. MATPG"), (2, "0,1", "Lexi. ep. MAPLE"),
        (2, "0,1", "Alpha"), (2, "0,1", "Custom"),
        (2, "0,4", "Lexi. MAPLE"),
        (3, "0,1,4", "Tourn. MAPLE"),
    ]
    assert list(s.index) == list(range(8))


def test_summary_columns_in_their_documented_order():
    s = summarise_runs(_summary_study())
    per_case = [f"{p}{c}{q}" for c in ("wall", "mixed", "main")
                for p, q in (("valid_", "_mean"), ("valid_", "_sd"), ("valid_", ""),
                             ("sections_", "_mean"), ("sections_", "_sd"))]
    assert list(s.columns) == ["configuration", "n_obstacles", "obstacles", "n_seeds", "seeds",
                               "final_generation", "final_generation_max", *per_case]


def test_summary_means_sds_seeds_and_generations_of_a_group():
    """Lexi. MATPG on Wall and Down: seeds 10, 2, 5 (listed sorted as numbers); mixed 10, 20,
    60: mean 30, sd sqrt(1400 / 2) (ddof=1); sections 1, 2, 6: mean 3, sd sqrt(7); final
    generations 4, 4, 2: smallest 2, largest 4."""
    s = summarise_runs(_summary_study()).set_index(["configuration", "obstacles"])
    row = s.loc[("Lexi. MATPG", "0,1")]
    assert (row["n_seeds"], row["seeds"]) == (3, "2,5,10")
    assert (row["final_generation"], row["final_generation_max"]) == (2, 4)
    assert row["valid_mixed_mean"] == pytest.approx(30.0)
    assert row["valid_mixed_sd"] == pytest.approx(math.sqrt(700.0))
    assert row["valid_mixed"] == "30.0 ± 26.5"
    assert row["sections_mixed_mean"] == pytest.approx(3.0)
    assert row["sections_mixed_sd"] == pytest.approx(math.sqrt(7.0))
    assert row["valid_wall_mean"] == 1.0 and row["valid_wall_sd"] == 0.0
    two = s.loc[("Lexi. MAPLE", "0,4")]
    assert two["valid_mixed"] == "4.0 ± 1.4" and two["seeds"] == "0,1"


def test_summary_cells_of_one_seed_and_of_no_score():
    """One seed: the mean alone, no sd. No score: an empty cell, no mean, and no final
    generation when the run was never validated."""
    s = summarise_runs(_summary_study()).set_index(["configuration", "obstacles"])
    one = s.loc[("Tourn. MAPLE", "0,1")]
    assert one["valid_mixed"] == "7.0" and np.isnan(one["valid_mixed_sd"])
    assert one["n_seeds"] == 1 and one["seeds"] == "0"
    none = s.loc[("Tourn. MAPLE", "0,1,4")]
    assert none["valid_mixed"] == "" and np.isnan(none["valid_mixed_mean"])
    assert none["valid_wall"] == "5.0" and none["final_generation"] == 4
    never = s.loc[("Lexi. ep. MAPLE", "0,1")]
    assert np.isnan(never["final_generation"]) and np.isnan(never["final_generation_max"])
    assert s.loc[("smoke", ""), "valid_main"] == "9.0"
    assert s.loc[("smoke", ""), "valid_mixed"] == ""


def test_summary_groups_by_configuration_and_obstacle_set_and_counts_a_seed_once():
    """One configuration on two obstacle sets gives two rows; a seed run twice (two folders)
    is one seed, both runs in the mean."""
    df = _frame(_final("a", "Lexi. MATPG", 3, "0,1", mixed=10.0),
                _final("b", "Lexi. MATPG", 3, "0,1", mixed=20.0),
                _final("c", "Lexi. MATPG", 3, "0,4", mixed=50.0))
    s = summarise_runs(df)
    assert list(s["obstacles"]) == ["0,1", "0,4"]
    assert list(s["n_seeds"]) == [1, 1] and list(s["seeds"]) == ["3", "3"]
    assert list(s["valid_mixed_mean"]) == [15.0, 50.0]


# ----------------------------------------------------------------------- welch_against


def _welch_study():
    runs = []
    for conf, values, obstacles, gen in [
        ("Lexi. MATPG", [10.0, 20.0, 30.0], "0,1", 4),
        ("Zeta", [1.0, 2.0], "0,1", 4),
        ("Tourn. MATPG", [5.0, 9.0], "0,1", 4),
        ("Lexi. MAPLE", [1.0], "0,1", 4),
        ("Tourn. MAPLE", [4.0, 6.0, 11.0], "0,1", 4),
        ("Tourn. MAPLE", [0.0, 1.0, 1.5], "0,4", 2),
        ("Lexi. MATPG", [1.0, 2.0, 4.0], "0,4", 2),
        ("Lexi. MATPG", [3.0], "0,1,4", 4),
        ("Tourn. MAPLE", [1.0, 2.0], "0,1,4", 4),
        ("Lexi. MATPG", [1.0, 2.0], "1,4", 4),  # nothing to compare with
        ("Lexi. MAPLE", [1.0], "1,4", 4),
    ]:
        for seed, v in enumerate(values):
            runs.append(_final(f"{conf}{obstacles}{seed}", conf, seed, obstacles, gen,
                               mixed=v, wall=10 * v + seed))
    # Still going (validated at 2, its set at 4): in no sample.
    runs.append(_final("going", "Tourn. MAPLE", 9, "0,1", 2, mixed=1000.0, wall=1000.0))
    # No mixed score: Lexi. MAPLE has one mixed sample (left out), two wall ones.
    runs.append(_final("nomix", "Lexi. MAPLE", 1, "0,1", 4, mixed=NAN, wall=7.0))
    return _frame(*runs)


WELCH_COLUMNS = ["n_obstacles", "obstacles", "reference", "other", "case", "generation",
                 "mean_ref", "sd_ref", "n_ref", "mean", "sd", "n", "t", "df", "p", "d",
                 "alpha_corrected", "significant"]


def _expected(a, b):
    a, b = np.asarray(a), np.asarray(b)
    res = sps.ttest_ind(a, b, equal_var=False)
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    df = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    d = (a.mean() - b.mean()) / math.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2)
    return res.statistic, df, res.pvalue, d


def test_welch_compares_within_each_obstacle_set_the_others_in_paper_order():
    """Per obstacle set (sorted): the reference against every other configuration with >= 2
    seeds, in the paper's order then the others sorted; a set whose reference has one seed, or
    with no other configuration of two seeds, is left out; generation = the set's final
    generation."""
    t = welch_against(_welch_study())
    assert list(t.columns) == WELCH_COLUMNS
    assert list(zip(t["obstacles"], t["other"], strict=True)) == [
        ("0,1", "Tourn. MAPLE"), ("0,1", "Tourn. MATPG"), ("0,1", "Zeta"),
        ("0,4", "Tourn. MAPLE")]
    assert list(t["n_obstacles"]) == [2, 2, 2, 2]
    assert list(t["generation"]) == [4, 4, 4, 2]
    assert set(t["reference"]) == {"Lexi. MATPG"} and set(t["case"]) == {"mixed"}


def test_welch_statistics_equal_scipys_and_the_hand_formulas():
    t = welch_against(_welch_study())
    cases = [([10.0, 20.0, 30.0], [4.0, 6.0, 11.0]), ([10.0, 20.0, 30.0], [5.0, 9.0]),
             ([10.0, 20.0, 30.0], [1.0, 2.0]), ([1.0, 2.0, 4.0], [0.0, 1.0, 1.5])]
    for (_, row), (a, b) in zip(t.iterrows(), cases, strict=True):
        stat, df, p, d = _expected(a, b)
        assert row["t"] == pytest.approx(stat, rel=1e-12)
        assert row["df"] == pytest.approx(df, rel=1e-12)
        assert row["p"] == pytest.approx(p, rel=1e-12)
        assert row["d"] == pytest.approx(d, rel=1e-12)
        assert row["mean_ref"] == pytest.approx(np.mean(a))
        assert row["sd_ref"] == pytest.approx(np.std(a, ddof=1))
        assert row["mean"] == pytest.approx(np.mean(b))
        assert row["sd"] == pytest.approx(np.std(b, ddof=1))
        assert (row["n_ref"], row["n"]) == (len(a), len(b))
        assert row["alpha_corrected"] == pytest.approx(0.005)
        assert bool(row["significant"]) == (p < 0.005)


def test_welch_bonferroni_level_is_alpha_over_n_and_strictly_below():
    """alpha 0.2 over 4 comparisons: 0.05. With one comparison and alpha = p exactly, p is
    not below the level: not significant."""
    t = welch_against(_welch_study(), alpha=0.2, n_comparisons=4)
    assert (t["alpha_corrected"] == 0.05).all()
    assert list(t["significant"]) == list(t["p"] < 0.05)
    p = float(t.loc[t["obstacles"] == "0,4", "p"].iloc[0])
    at = welch_against(_welch_study(), alpha=p, n_comparisons=1)
    row = at[at["obstacles"] == "0,4"].iloc[0]
    assert row["alpha_corrected"] == p and not bool(row["significant"])


def test_welch_against_another_reference_and_another_case():
    t = welch_against(_welch_study(), reference="Tourn. MAPLE", case="wall")
    assert list(zip(t["obstacles"], t["other"], strict=True)) == [
        ("0,1", "Tourn. MATPG"), ("0,1", "Lexi. MAPLE"), ("0,1", "Lexi. MATPG"),
        ("0,1", "Zeta"), ("0,4", "Lexi. MATPG")]
    assert set(t["reference"]) == {"Tourn. MAPLE"} and set(t["case"]) == {"wall"}
    assert t.iloc[1]["mean"] == 8.5 and t.iloc[1]["n"] == 2  # 10 and 7
    row = t.iloc[2]  # wall = 10 * mixed + seed
    a, b = [40.0, 61.0, 112.0], [100.0, 201.0, 302.0]
    assert row["p"] == pytest.approx(sps.ttest_ind(a, b, equal_var=False).pvalue)
    assert row["mean_ref"] == pytest.approx(71.0)


def test_welch_without_a_comparable_set_says_which_reference_and_case():
    with pytest.raises(ValueError, match=r"'Lexi. MAPLE' and another configuration with >= 2 "
                                         r"seeds of final valid_mixed"):
        welch_against(_welch_study(), reference="Lexi. MAPLE")


# ----------------------------------------------------------------- original_comparison


def _orig(folder, group, gen, seed, scores, successes):
    return {"folder": folder, "taskGroup": group, "Gen": gen, "seed": seed,
            **{f"ValidationScoreObs{k}": v for k, v in scores.items()},
            **{f"ValidationSuccessObs{k}": v for k, v in successes.items()}}


def _comparison_inputs():
    cols = lambda wall, down, mixed: {  # noqa: E731
        "generation": [0, 25, 50, 100],
        "valid_wall": wall, "valid_sections_wall": [w // 100 for w in wall],
        "valid_down": down, "valid_sections_down": [d // 100 for d in down],
        "valid_mixed": mixed, "valid_sections_mixed": [m // 100 for m in mixed]}
    runs = _frame(
        _run("a0", "Lexi. MATPG", 0, "1,0", cols([1.0, NAN, 300.0, 310.0],
                                                 [1.0, NAN, 100.0, 110.0],
                                                 [1.0, NAN, 200.0, 210.0])),
        _run("a1", "Lexi. MATPG", 1, "1,0", cols([1.0, NAN, 500.0, 510.0],
                                                 [1.0, NAN, 300.0, 310.0],
                                                 [1.0, NAN, 400.0, 410.0])),
        _run("b0", "Lexi. MATPG", 0, "0,4", {"generation": [50], "valid_wall": [5.0],
                                            "valid_maze": [5.0], "valid_mixed": [5.0]}),
        _run("c0", "Tourn. MAPLE", 0, "0,1,4", {
            "generation": [50], "valid_wall": [40.0], "valid_sections_wall": [1.0],
            "valid_down": [50.0], "valid_sections_down": [1.0], "valid_maze": [70.0],
            "valid_sections_maze": [2.0], "valid_mixed": [80.0],
            "valid_sections_mixed": [3.0]}),
        _run("d0", "Tourn. MATPG", 0, "0", {"generation": [50], "valid_wall": [9.0]}),
    )
    two = [_orig("Lexi.MATPG", "twoTasks", g, s, {0: w, 1: d, "01": m},
                 {0: 1.0 + s, 1: 2.0, "01": 0.5 * s})
           for g, vals in ((25, [(1, 1, 1), (2, 2, 2)]),
                           (50, [(350.0, 50.0, 250.0), (450.0, 200.0, 260.0)]),
                           (100, [(300.0, 0.0, 100.0), (330.0, 10.0, 300.0)]))
           for s, (w, d, m) in enumerate(vals)]
    three = [_orig("Tourn.MAPLE", "threeTasks", 50, s, {0: 30.0 + s, 1: 50.0, 4: m4, "014": mx},
                   {0: 0.0, 1: 0.0, 4: 1.0 + s, "014": 2.0})
             for s, (m4, mx) in enumerate([(70.0, 80.0), (80.0, 100.0), (90.0, 120.0)])]
    other = [_orig("Tourn.MAPLE", "twoTasks", 50, 0, {0: 1000.0, 1: 1000.0, "01": 1000.0},
                   {0: 9.0, 1: 9.0, "01": 9.0}),
             _orig("Tourn.MATPG", "oneTask", 50, 0, {0: 9.0}, {0: 1.0})]
    return runs, pd.DataFrame(two + three + other)


COMPARISON_COLUMNS = ["configuration", "obstacles", "generation", "case", "matpg_mean",
                      "matpg_min", "matpg_max", "matpg_seeds", "matpg_sections",
                      "original_mean", "original_min", "original_max", "original_seeds",
                      "original_sections", "inside"]


def test_original_comparison_matches_obstacle_sets_generations_and_columns():
    """Only the original's obstacle sets (Wall and Down, in any order; Wall, Down and Maze)
    and matpg's validated generations the original logged; mixed reads
    ValidationScoreObs<sorted indices>."""
    runs, all_data = _comparison_inputs()
    t = original_comparison(runs, all_data)
    assert list(t.columns) == COMPARISON_COLUMNS
    assert sorted(zip(t["configuration"], t["obstacles"], t["generation"], t["case"],
                      strict=True)) == sorted(
        [("Lexi. MATPG", "1,0", g, c) for g in (50, 100) for c in ("wall", "down", "mixed")]
        + [("Tourn. MAPLE", "0,1,4", 50, c) for c in ("wall", "down", "maze", "mixed")])


def test_original_comparison_values_and_inside_with_its_bounds():
    runs, all_data = _comparison_inputs()
    t = original_comparison(runs, all_data).set_index(["configuration", "generation", "case"])
    wall = t.loc[("Lexi. MATPG", 50, "wall")]
    assert (wall["matpg_mean"], wall["matpg_min"], wall["matpg_max"]) == (400.0, 300.0, 500.0)
    assert (wall["matpg_seeds"], wall["matpg_sections"]) == (2, 4.0)
    assert (wall["original_mean"], wall["original_min"], wall["original_max"]) == (
        400.0, 350.0, 450.0)
    assert (wall["original_seeds"], wall["original_sections"]) == (2, 1.5)
    assert wall["inside"]
    down = t.loc[("Lexi. MATPG", 50, "down")]  # matpg 200, the original's max 200
    assert down["matpg_mean"] == 200.0 and down["original_max"] == 200.0 and down["inside"]
    mixed = t.loc[("Lexi. MATPG", 100, "mixed")]  # 310 above [100, 300]
    assert mixed["original_mean"] == 200.0 and mixed["original_sections"] == 0.25
    assert not mixed["inside"]
    maze = t.loc[("Tourn. MAPLE", 50, "maze")]  # 70, the original's min 70
    assert (maze["original_mean"], maze["original_min"], maze["original_seeds"]) == (
        80.0, 70.0, 3)
    assert maze["original_sections"] == 2.0 and maze["inside"]
    mix3 = t.loc[("Tourn. MAPLE", 50, "mixed")]
    assert (mix3["original_mean"], mix3["matpg_sections"]) == (100.0, 3.0)
    assert not t.loc[("Tourn. MAPLE", 50, "wall"), "inside"]


def test_original_comparison_without_a_match_is_empty_with_its_columns():
    runs, all_data = _comparison_inputs()
    t = original_comparison(runs[runs["run"] == "b0"], all_data)
    assert t.empty and list(t.columns) == COMPARISON_COLUMNS


# -------------------------------------------------------------------------- seed_power


def _power_data():
    rows = []
    for folder, values in (("Lexi.MATPG", [5.0, 6.0, 7.0, 8.5]),
                           ("Lexi.MAPLE", [2.5, 3.0, 4.0, 5.5]),  # p 0.028
                           ("Tourn.MAPLE", [2.0, 3.5, 4.0, 5.0])):  # p 0.022
        for seed, v in enumerate(values):
            rows.append({"taskGroup": "twoTasks", "Type": "Naive", "Gen": 50, "folder": folder,
                         "seed": seed, "ValidationScoreObs01": v})
            rows.append({"taskGroup": "twoTasks", "Type": "Naive", "Gen": 100, "folder": folder,
                         "seed": seed, "ValidationScoreObs01": -v})
            rows.append({"taskGroup": "threeTasks", "Type": "Naive", "Gen": 50,
                         "folder": folder, "seed": seed, "ValidationScoreObs014": 10 - v})
    rows += [{"taskGroup": "twoTasks", "Type": "Other", "Gen": 50, "folder": "Lexi.MATPG",
              "seed": 7, "ValidationScoreObs01": -100.0},
             {"taskGroup": "twoTasks", "Type": "Naive", "Gen": 50, "folder": "Lexi.MATPG",
              "seed": 8, "ValidationScoreObs01": NAN}]
    return pd.DataFrame(rows)


def test_seed_power_shares_with_all_seeds_drawn_and_bonferroni_over_the_others():
    """Drawing all 4 seeds, every draw is the whole sample: ahead and p 0.028 is below 0.05
    but not below 0.05 / 2; p 0.022 is below both. Five seeds are more than there are: no
    rows. The p_all rows hold scipy's p on all the seeds (other Types, generations, task
    groups and empty values left out)."""
    data = _power_data()
    t = seed_power(data, 50, n_seeds=(4, 5), draws=3)
    assert list(t.columns) == ["other", "n", "first_share", "welch_share", "bonferroni_share",
                               "p_all"]
    drawn = t[t["p_all"].isna()]
    assert list(zip(drawn["other"], drawn["n"], strict=True)) == [("Lexi.MAPLE", 4),
                                                                   ("Tourn.MAPLE", 4)]
    assert list(drawn["first_share"]) == [1.0, 1.0]
    assert list(drawn["welch_share"]) == [1.0, 1.0]
    assert list(drawn["bonferroni_share"]) == [0.0, 1.0]
    full = t[t["p_all"].notna()]
    assert list(full["other"]) == ["Lexi.MAPLE", "Tourn.MAPLE"] and list(full["n"]) == [4, 4]
    ref = [5.0, 6.0, 7.0, 8.5]
    for other, b in (("Lexi.MAPLE", [2.5, 3.0, 4.0, 5.5]), ("Tourn.MAPLE", [2.0, 3.5, 4.0, 5.0])):
        p = sps.ttest_ind(ref, b, equal_var=False).pvalue
        assert full.loc[full["other"] == other, "p_all"].iloc[0] == pytest.approx(p)
    assert full["first_share"].isna().all() and full["welch_share"].isna().all()


def test_seed_power_a_reference_behind_is_never_ahead():
    """Three tasks read ValidationScoreObs014 (10 - v: the reference now has the lowest
    scores): significant differences, but the reference behind, so every share is 0."""
    t = seed_power(_power_data(), 50, task_group="threeTasks", n_seeds=(4,), draws=2)
    drawn = t[t["p_all"].isna()]
    assert len(drawn) == 2
    assert (drawn[["first_share", "welch_share", "bonferroni_share"]] == 0.0).all().all()


def test_seed_power_without_the_reference_is_empty():
    t = seed_power(_power_data(), 50, reference="Lexi.Nothing")
    assert t.empty and list(t.columns) == ["other", "n", "first_share", "welch_share",
                                           "bonferroni_share", "p_all"]
    assert seed_power(_power_data(), 75).empty


# --------------------------------------------------------------- single_obstacle_logs


def _single_study():
    def valid(run, conf, seed, obstacles, gens, scores, names=None, case=None):
        case = case or _NAMES[obstacles].lower()
        return _run(run, conf, seed, obstacles, {
            "generation": gens, f"valid_{case}": scores,
            f"valid_sections_{case}": [NAN if np.isnan(s) else s // 10 for s in scores]},
            names)
    return _frame(
        valid("r4b", "Tourn. MAPLE", 1, "4", [0, 1, 2], [20.0, NAN, 40.0]),
        valid("r4a", "Tourn. MAPLE", 0, "4", [0, 1, 2], [10.0, NAN, 30.0]),
        valid("r0", "Tourn. MAPLE", 0, "0", [0, 1], [5.0, 6.0]),
        valid("l4", "Lexi. MATPG", 0, "4", [0], [99.0]),
        valid("m", "Tourn. MAPLE", 0, "0,4", [0], [77.0], "Wall,Maze", case="maze"),
        valid("r5", "Tourn. MAPLE", 0, "5", [0], [3.0], "Ramp", case="ramp"),
    )


def test_single_obstacle_logs_takes_one_obstacle_runs_of_one_configuration():
    logs = single_obstacle_logs(_single_study())
    assert list(logs) == [0, 4, 5]
    expected = pd.DataFrame({"run": ["r4b", "r4b", "r4a", "r4a"], "seed": [1, 1, 0, 0],
                             "Gen": [0, 2, 0, 2],
                             "ValidationScoreObs4": [20.0, 40.0, 10.0, 30.0],
                             "ValidationSuccessObs4": [2.0, 4.0, 1.0, 3.0]})
    pd.testing.assert_frame_equal(logs[4], expected, check_dtype=False)
    assert list(logs[5]["ValidationScoreObs5"]) == [3.0]  # the run's own obstacle by name
    assert list(logs[0]["ValidationScoreObs0"]) == [5.0, 6.0]
    other = single_obstacle_logs(_single_study(), configuration="Lexi. MATPG")
    assert list(other) == [4] and list(other[4]["run"]) == ["l4"]


# -------------------------------------------------------------------- difficulty_table


def _difficulty_logs():
    return {
        2: pd.DataFrame({"run": ["a"] * 3 + ["b"] * 3, "Gen": [0, 5, 9] * 2,
                         "ValidationScoreObs2": [1.0, 2.0, 4.0, 3.0, 4.0, 6.0]}),
        # Run c stopped at generation 0: the generations every run logged are {0}.
        0: pd.DataFrame({"run": ["a", "a", "b", "b", "c"], "Gen": [0, 5, 0, 5, 0],
                         "ValidationScoreObs0": [4.0, 8.0, 4.0, 8.0, 4.0]}),
        7: pd.DataFrame({"run": ["c"] * 3, "Gen": [0, 1, 2],
                         "ValidationScoreObs7": [1.0, 2.0, 2.0]}),
    }


def test_difficulty_table_ranks_the_easiest_largest_auc_first():
    """Obstacle 2: mu (2, 3, 5), sd sqrt(2) each (ddof=1): AUC (10 - 3 sqrt 2) / 5 = 1.15;
    obstacle 0, at generation 0 only: no spread, 4 / 4; obstacle 7, one run: 5 / 2, no final
    sd, named by its index."""
    t = difficulty_table(_difficulty_logs())
    assert list(t.columns) == ["name", "n_seeds", "n_points", "last_generation", "auc",
                               "coefficient", "D", "final_sd", "rank"]
    assert t.index.name == "obstacle" and list(t.index) == [7, 2, 0]
    assert list(t["rank"]) == [1, 2, 3]
    auc2 = (10 - 3 * math.sqrt(2)) / 5
    np.testing.assert_allclose(t["auc"], [2.5, auc2, 1.0])
    np.testing.assert_allclose(t["coefficient"], [1.0, auc2 / 2.5, 0.4])
    assert list(t["name"]) == ["7", "Jump", "Wall"]
    assert list(t["n_seeds"]) == [1, 2, 3] and list(t["n_points"]) == [3, 3, 1]
    assert list(t["last_generation"]) == [2, 9, 0]
    assert list(t["D"]) == [2.0, 5.0, 4.0]
    assert np.isnan(t.loc[7, "final_sd"]) and t.loc[0, "final_sd"] == 0.0
    assert t.loc[2, "final_sd"] == pytest.approx(math.sqrt(2))


def test_difficulty_table_ddof_and_names():
    t = difficulty_table(_difficulty_logs(), ddof=0, names={0: "W", 2: "J", 7: "Ramp"})
    assert t.loc[2, "auc"] == pytest.approx((10 - 3) / 5) and t.loc[2, "final_sd"] == 1.0
    assert list(t["name"]) == ["Ramp", "J", "W"]


def test_difficulty_table_of_no_logs_is_empty_with_its_columns():
    t = difficulty_table({})
    assert t.empty and t.index.name == "obstacle"
    assert list(t.columns) == ["name", "n_seeds", "n_points", "last_generation", "auc",
                               "coefficient", "D", "final_sd", "rank"]


# ------------------------------------------------------------------- table1_population


def _t1(run, conf, seed, obstacles, **finals):
    """Validated at 0 (999 everywhere), not at 1, at 2 (``finals``), not at 3."""
    cols = {"generation": [0, 1, 2, 3]}
    for case, v in finals.items():
        cols[f"valid_{case}"] = [999.0, NAN, v, NAN]
    return _run(run, conf, seed, obstacles, cols)


def _t1_study():
    return _frame(
        _t1("x0", "Lexi. MATPG", 0, "1,0", wall=100.0, down=50.0),
        _t1("x1", "Lexi. MATPG", 1, "1,0", wall=200.0, down=50.0),
        _t1("x2", "Lexi. MATPG", 2, "1,0", wall=600.0, down=50.0),
        _t1("y0", "Tourn. MAPLE", 0, "1,0", wall=100.0, down=20.0),
        _t1("z0", "Tourn. MAPLE", 0, "0,1,4", wall=200.0, down=100.0, maze=25.0),
        _t1("z1", "Tourn. MAPLE", 1, "0,1,4", wall=400.0, down=100.0, maze=75.0),
        _t1("j0", "Lexi. MAPLE", 0, "0,2", wall=200.0, jump=5.0),
        _t1("j1", "Lexi. MAPLE", 1, "0,2", wall=200.0, jump=5.0),
        _t1("s0", "Tourn. MAPLE", 0, "4", maze=50.0),
    )


D = {0: 200.0, 1: 100.0, 4: 50.0}


def test_table1_population_rows_multi_obstacle_sets_sorted_then_paper_order():
    t = table1_population(_t1_study(), D)
    assert list(zip(t["n_obstacles"], t["obstacles"], t["configuration"], strict=True)) == [
        (2, "0,2", "Lexi. MAPLE"), (2, "1,0", "Tourn. MAPLE"), (2, "1,0", "Lexi. MATPG"),
        (3, "0,1,4", "Tourn. MAPLE")]
    assert list(t.columns[:5]) == ["n_obstacles", "obstacles", "configuration", "Algo Sel.",
                                   "n_seeds"]
    assert list(t["Algo Sel."]) == ["MAPLE Lexi.", "MAPLE Tourn.", "MATPG Lexi.", "MAPLE Tourn."]
    assert list(t["n_seeds"]) == [2, 1, 3, 2]
    cells = [c for c in t.columns if c in ("Wall", "Down", "Maze", "Jump")]
    assert cells == ["Wall", "Down", "Maze"]  # Jump has no D; the difficulty order


def test_table1_population_cells_are_final_scores_over_d_mean_and_sd_over_seeds():
    """Lexi. MATPG on Wall: 100, 200, 600 / 200 = 0.5, 1, 3: mean 1.5, sd sqrt(1.75)
    (ddof=1); one seed: the mean alone, two decimals; an obstacle not trained: no cell."""
    t = table1_population(_t1_study(), D).set_index(["obstacles", "configuration"])
    lm = t.loc[("1,0", "Lexi. MATPG")]
    assert lm["Wall"] == "1.50±1.3" and lm["Down"] == "0.50±0.0"
    assert lm["Wall_mean"] == pytest.approx(1.5)
    assert lm["Wall_sd"] == pytest.approx(math.sqrt(1.75))
    assert lm["Wall_n"] == 3 and pd.isna(lm["Maze"])
    tm = t.loc[("1,0", "Tourn. MAPLE")]
    assert tm["Wall"] == "0.50" and tm["Down"] == "0.20" and np.isnan(tm["Wall_sd"])
    three = t.loc[("0,1,4", "Tourn. MAPLE")]
    assert three["Maze"] == "1.00±0.7" and three["Wall"] == "1.50±0.7"
    assert three["Maze_sd"] == pytest.approx(math.sqrt(0.5))
    assert pd.isna(t.loc[("0,2", "Lexi. MAPLE"), "Down"])


def test_table1_population_cells_follow_the_difficulty_order_or_the_given_one():
    """Jump and Maze: Maze first (easier), not by index; given (2, 4), Jump first."""
    runs = _frame(_t1("a", "Lexi. MAPLE", 0, "2,4", jump=10.0, maze=10.0),
                  _t1("b", "Lexi. MAPLE", 1, "2,4", jump=10.0, maze=10.0))
    names = ("Wall", "Down", "Maze", "Jump")
    t = table1_population(runs, {2: 10.0, 4: 10.0})
    assert [c for c in t.columns if c in names] == ["Maze", "Jump"]
    t = table1_population(runs, {2: 10.0, 4: 10.0}, obstacles=(2, 4))
    assert [c for c in t.columns if c in names] == ["Jump", "Maze"]
    t = table1_population(_t1_study(), D, obstacles=(4,))
    assert [c for c in t.columns if c in names] == ["Maze"]


# ------------------------------------------------------------------- sample_efficiency


def _sac_study():
    def single(run, conf, obstacles, steps, wall):
        case = _NAMES[obstacles[0]].lower()
        return _run(run, conf, 0, obstacles, {
            "generation": [0, 1, 2], "env_steps": [steps] * 3, "eval_seconds": [1.0] * 3,
            "other_seconds": [2.0] * 3, "valid_seconds": [0.5, NAN, 0.5],
            f"valid_{case}": wall})
    return _frame(
        single("s0", "SAC", "0", 10, [100.0, NAN, 300.0]),
        single("s1", "SAC", "0", 20, [200.0, NAN, 500.0]),
        single("t0", "Tourn. MAPLE", "0", 5, [100.0, NAN, 100.0]),
        single("t4", "Tourn. MAPLE", "4", 5, [1.0, NAN, 1.0]),
        single("l0", "Lexi. MATPG", "0", 5, [1.0, NAN, 1.0]),
        single("m", "Tourn. MAPLE", "0,1", 5, [1.0, NAN, 1.0]),
    )


def test_sample_efficiency_cumulates_steps_and_seconds_over_every_generation():
    """SAC on Wall, D 100: generation 2 has 3 generations of steps (30 and 60, mean 45) and
    of seconds (3.5 + 3 + 3.5 = 10); scores 3 and 5: mean 4, sd sqrt(2) (ddof=1). Multi-
    obstacle runs, other configurations and obstacles without D are left out."""
    t = sample_efficiency(_sac_study(), {0: 100.0})
    assert list(t.columns) == ["configuration", "obstacle", "generation", "env_steps",
                               "seconds", "mean", "sd", "n"]
    assert list(zip(t["configuration"], t["obstacle"], t["generation"], strict=True)) == [
        ("SAC", 0, 0), ("SAC", 0, 2), ("Tourn. MAPLE", 0, 0), ("Tourn. MAPLE", 0, 2)]
    sac = t[t["configuration"] == "SAC"].set_index("generation")
    assert (sac.loc[0, "env_steps"], sac.loc[2, "env_steps"]) == (15.0, 45.0)
    assert (sac.loc[0, "seconds"], sac.loc[2, "seconds"]) == (3.5, 10.0)
    assert (sac.loc[0, "mean"], sac.loc[2, "mean"]) == (1.5, 4.0)
    assert sac.loc[2, "sd"] == pytest.approx(math.sqrt(2)) and sac.loc[2, "n"] == 2
    maple = t[t["configuration"] == "Tourn. MAPLE"].set_index("generation")
    assert maple.loc[2, "n"] == 1 and np.isnan(maple.loc[2, "sd"])
    only = sample_efficiency(_sac_study(), {0: 100.0}, configurations=("Lexi. MATPG",))
    assert set(only["configuration"]) == {"Lexi. MATPG"} and list(only["n"]) == [1, 1]


# ------------------------------------------------------------------------- GECCO logs


def test_gecco_final_scores_last_complete_row_per_seed_by_generation():
    """Seed 1's generation 2 lacks its time: generation 1's 20; seed 0's last is 5, not its
    best 6."""
    logs = pd.DataFrame({"seed": [1, 1, 1, 0, 0], "generation": [2, 0, 1, 1, 0],
                         "valid_max": [30.0, 10.0, 20.0, 5.0, 6.0],
                         "t_total": [NAN, 1.0, 1.0, 1.0, 1.0]})
    finals = gecco_final_scores(logs)
    assert list(finals.index) == [0, 1] and list(finals) == [5.0, 20.0]


def test_gecco_training_table_stops_at_max_generation_and_keeps_missing_ones():
    logs = pd.DataFrame({"seed": [0, 0, 0, 1], "generation": [0, 1, 2, 0],
                         "train_max": [1.0, 2.0, 3.0, 5.0]})
    runs = pd.DataFrame({"run": ["a", "a", "a", "b"], "configuration": ["x", "x", "x", "y"],
                         "generation": [0, 1, 2, 1], "train_max": [7.0, 8.0, 9.0, 4.0]})
    t = gecco_training_table(logs, runs, 1)
    assert list(t["generation"]) == [0, 1]
    assert list(t["original_seeds"]) == [2, 1] and list(t["original_mean"]) == [3.0, 2.0]
    assert list(t["x_max"]) == [7.0, 8.0] and list(t["a"]) == [7.0, 8.0]
    assert np.isnan(t.loc[0, "y_mean"]) and t.loc[1, "y_mean"] == 4.0
    assert list(t["y_seeds"]) == [0, 1]
