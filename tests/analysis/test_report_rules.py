"""Rules of matpg.analysis.report (what ``matpg stats`` writes), one test each: which files,
from which runs, which comparison gets which runs (the Welch test's reference, --against,
its case), which denominators each normalised table uses, which re-test rows enter Fig. 6,
Table 1's second half, the best agent and Fig. 3, and what report.md says. Expectations are
hand-computed from tiny run folders and re-test tables, or scipy's for a statistic."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats as sps

from matpg.analysis import report
from matpg.analysis.report import comparison_markdown, missing_key, write_run_report
from matpg.analysis.run_stats import original_comparison
from matpg.analysis.stats import PUBLISHED_DENOMINATORS
from matpg.analysis.tables import load_runs, read_results_csv

NAN = math.nan
OBS = "Obstacles/HalfCheetahObstacles-v0"
CASE = {0: "wall", 1: "down", 2: "jump", 3: "stairs", 4: "maze"}


def make_run(root: Path, name: str, *, seed: int, algorithm="maple", method="tournament",
             obstacles=(0, 1), finals=None, sac=False, steps=10, plain_name=None) -> Path:
    """A run of 5 generations validated at 0, 2 and 4: ``finals`` (case -> score) at 4, half
    of it before; sections = score // 10. ``plain_name``: a plain-env run of that name."""
    run = root / name
    run.mkdir(parents=True)
    config = {"name": plain_name or name, "seed": seed, "generations": 5}
    if plain_name:
        config["env"] = {"id": "HalfCheetah-v5"}
    else:
        config["env"] = {"id": OBS, "obstacles": list(obstacles)}
    if sac:
        config["sac"] = {"lr": 0.001}
    else:
        config["graph"] = {"algorithm": algorithm}
        config["selection"] = {"method": method}
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    rows = []
    for g in range(5):
        row = {"generation": g, "train_min": 0.0, "train_mean": 1.0, "train_max": 2.0 + g,
               "env_steps": steps, "eval_seconds": 1.0, "other_seconds": 2.0,
               "valid_seconds": 0.5 if g % 2 == 0 else NAN}
        for case, v in (finals or {}).items():
            score = v if g == 4 else v / 2
            row[f"valid_{case}"] = score if g % 2 == 0 else NAN
            row[f"valid_sections_{case}"] = score // 10 if g % 2 == 0 else NAN
        rows.append(row)
    pd.DataFrame(rows).to_csv(run / "metrics.csv", index=False)
    return run


def _study_runs(root: Path) -> list[Path]:
    dirs = []
    for seed, (mixed, wall) in enumerate([(10.0, 100.0), (20.0, 200.0), (30.0, 300.0)]):
        dirs.append(make_run(root, f"lm_s{seed}", seed=seed, algorithm="matpg",
                             method="lexicase",
                             finals={"wall": wall, "down": 80.0, "mixed": mixed}))
    for seed, mixed in enumerate([4.0, 8.0]):
        dirs.append(make_run(root, f"tm_s{seed}", seed=seed,
                             finals={"wall": 100.0, "down": 20.0 * (seed + 1), "mixed": mixed}))
    dirs.append(make_run(root, "lmaple_s0", seed=0, method="lexicase",
                         finals={"wall": 1.0, "down": 1.0, "mixed": 7.0}))
    # The difficulty study: tournament MAPLE on one obstacle (D Wall 200, D Down 400).
    for seed, wall in enumerate([150.0, 250.0]):
        dirs.append(make_run(root, f"wall_s{seed}", seed=seed, obstacles=(0,),
                             finals={"wall": wall}))
    dirs.append(make_run(root, "down_s0", seed=0, obstacles=(1,), finals={"down": 400.0}))
    # SAC on Wall.
    for seed, wall in enumerate([100.0, 300.0]):
        dirs.append(make_run(root, f"sac_s{seed}", seed=seed, obstacles=(0,), sac=True,
                             finals={"wall": wall}))
    return dirs


def _reference_dir(root: Path) -> Path:
    """The original's all_data.csv, Lexi. MATPG on Wall and Down at generations 2 and 4."""
    folder = root / "reference"
    (folder / "eurogp2026").mkdir(parents=True)
    rows = [{"Gen": g, "folder": "Lexi.MATPG", "taskGroup": "twoTasks", "seed": s,
             "Type": "Naive", "ValidationScoreObs0": 100.0 * (s + 1),
             "ValidationScoreObs1": 50.0, "ValidationScoreObs01": 15.0 + 10 * s,
             "ValidationSuccessObs0": 1.0, "ValidationSuccessObs1": 2.0,
             "ValidationSuccessObs01": 3.0}
            for g in (2, 4) for s in (0, 1)]
    pd.DataFrame(rows).to_csv(folder / "eurogp2026" / "all_data.csv")
    return folder


RETEST_COLUMNS = ["environment", "tasksTrained", "folder", "obstacleTrain", "obstacleTest",
                  "seedTraining", "seedTesting", "score", "success", "bodyChanged",
                  "bodyScale"]


def _retest_rows():
    """(folder, obstacleTrain, obstacleTest, seedTraining, score, body, scale) rows."""
    one, two, lm = "naive_tournament_maple", "naive_tournament_maple", "naive_lexicase_matpg"
    rows = [
        # Fig. 6: single-obstacle and plain champions on single obstacles.
        (one, "0", 0, 0, 300.0), (one, "0", 0, 1, 500.0), (one, "0", 1, 0, 100.0),
        (one, "0", 1, 1, 300.0), (one, "0", 4, 0, 7.0),  # no Maze champion: no Maze row
        (one, "1", 0, 0, 100.0), (one, "1", 1, 0, 600.0),
        (one, "none", 0, 0, 50.0), (one, "none", 1, 0, 100.0),
        (one, "0", 0, 0, 9999.0, "foot,big", 1.2),  # another body: not in Fig. 6
        # T1 second half: champions of Wall and Down (mixed test 10).
        (lm, "01", 0, 0, 100.0), (lm, "01", 0, 0, 300.0), (lm, "01", 0, 1, 200.0),
        (lm, "01", 0, 1, 200.0), (lm, "01", 1, 0, 400.0), (lm, "01", 1, 0, 400.0),
        (lm, "01", 1, 1, 100.0), (lm, "01", 1, 1, 400.0), (lm, "01", 10, 0, 50.0),
        (lm, "01", 10, 1, 90.0), (lm, "01", 0, 0, 99999.0, "foot,big", 1.2),
        (two, "01", 0, 0, 200.0), (two, "01", 1, 0, 800.0),  # no mixed test: no best agent
        # Fig. 3: the plain environment's episodes on two bodies.
        (one, "none", None, 0, 100.0), (one, "none", None, 0, 300.0),
        (one, "none", None, 0, 50.0, "foot,big", 1.2),
        (one, "none", None, 0, 150.0, "foot,big", 1.2),
        (lm, "01", None, 0, 200.0),  # a two-obstacle champion on the plain environment
    ]
    out = []
    for i, r in enumerate(rows):
        folder, train, test, seed, score = r[:5]
        body, scale = (r[5], r[6]) if len(r) > 5 else ("classic", 1.0)
        out.append({"environment": "half_cheetah", "tasksTrained": "x", "folder": folder,
                    "obstacleTrain": train, "obstacleTest": test, "seedTraining": seed,
                    "seedTesting": i, "score": score, "success": 0.0, "bodyChanged": body,
                    "bodyScale": scale})
    return pd.DataFrame(out, columns=RETEST_COLUMNS)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    dirs = _study_runs(root / "runs")
    retest = root / "retest.csv"
    _retest_rows().to_csv(retest, index=False)
    out = root / "report"
    written = write_run_report(dirs, out, reference_dir=_reference_dir(root), retests=[retest],
                               curves=False)
    return out, written, dirs, root


def test_report_writes_every_table_of_the_study_once(study):
    out, written, _, _ = study
    names = [p.name for p in written]
    figures = {f"{stem}.{fmt}" for stem in ("fig5_single_obstacle", "fig7_sac", "fig6_transfer",
                                            "fig3_body_size") for fmt in ("png", "pdf")}
    assert sorted(names) == sorted({
        "summary.csv", "finals.csv", "welch.csv", "original_comparison.csv",
        "original_comparison.md", "fig5_difficulty.csv", "denominators.csv",
        "table1_population.csv", "fig7_sac.csv", "fig6_transfer_raw.csv",
        "fig6_transfer_normalised.csv", "table1_mixed.csv", "table1_best_agent.csv",
        "fig3_body_size.csv", "report.md", *figures})
    assert all(p.parent == out and p.is_file() for p in written)
    assert not list(out.glob("curves*")) and not list(out.glob("final_boxes*"))


def test_summary_and_finals_hold_every_run(study):
    out, _, dirs, _ = study
    finals = pd.read_csv(out / "finals.csv")
    assert sorted(finals["run"]) == sorted(d.name for d in dirs)
    assert (finals["final_generation"] == 4).all() and (finals["last_generation"] == 4).all()
    summary = pd.read_csv(out / "summary.csv", keep_default_na=False)
    assert list(zip(summary["obstacles"].astype(str), summary["configuration"],
                    strict=True)) == [
        ("0", "Tourn. MAPLE"), ("0", "SAC"), ("1", "Tourn. MAPLE"), ("0,1", "Tourn. MAPLE"),
        ("0,1", "Lexi. MAPLE"), ("0,1", "Lexi. MATPG")]
    lm = summary.iloc[5]
    assert lm["valid_mixed"] == "20.0 ± 10.0" and lm["n_seeds"] == 3


def test_welch_csv_compares_the_reference_with_the_others_of_two_or_more_seeds(study):
    out, *_ = study
    welch = pd.read_csv(out / "welch.csv")
    assert list(welch["other"]) == ["Tourn. MAPLE"]
    row = welch.iloc[0]
    assert (row["reference"], row["case"], row["generation"]) == ("Lexi. MATPG", "mixed", 4)
    assert (row["obstacles"], row["n_ref"], row["n"]) == ("0,1", 3, 2)
    a, b = [10.0, 20.0, 30.0], [4.0, 8.0]
    assert row["p"] == pytest.approx(sps.ttest_ind(a, b, equal_var=False).pvalue)
    assert (row["mean_ref"], row["mean"]) == (20.0, 6.0)


def test_denominators_are_matpgs_where_the_difficulty_study_ran_else_published(study):
    """Wall: mean of the single-obstacle tournament MAPLE finals 150 and 250; Down: 400."""
    out, *_ = study
    d = pd.read_csv(out / "denominators.csv")
    assert list(d.columns) == ["obstacle", "name", "D", "source"]
    assert list(d["obstacle"]) == [0, 1, 2, 3, 4]
    assert list(d["name"]) == ["Wall", "Down", "Jump", "Stairs", "Maze"]
    assert list(d["D"]) == [200.0, 400.0, PUBLISHED_DENOMINATORS[2],
                            PUBLISHED_DENOMINATORS[3], PUBLISHED_DENOMINATORS[4]]
    assert list(d["source"]) == ["matpg", "matpg", "published", "published", "published"]
    fig5 = pd.read_csv(out / "fig5_difficulty.csv", index_col="obstacle")
    assert list(fig5.index) == [1, 0]  # Down, one run with no spread, is the easier
    assert list(fig5["D"]) == [400.0, 200.0] and list(fig5["n_seeds"]) == [1, 2]


def test_table1_population_uses_matpgs_denominators_and_multi_obstacle_runs(study):
    """Lexi. MATPG Wall finals 100, 200, 300 / 200: 0.5, 1, 1.5; Down 80 / 400 = 0.2."""
    out, *_ = study
    t1 = pd.read_csv(out / "table1_population.csv")
    assert list(t1["obstacles"]) == ["0,1"] * 3
    assert list(t1["configuration"]) == ["Tourn. MAPLE", "Lexi. MAPLE", "Lexi. MATPG"]
    lm = t1.iloc[2]
    assert lm["Wall_mean"] == pytest.approx(1.0) and lm["Wall_sd"] == pytest.approx(0.5)
    assert lm["Down_mean"] == pytest.approx(0.2) and lm["Wall"] == "1.00±0.5"


def test_fig7_holds_the_obstacles_sac_trained_on_normalised_by_matpgs_d(study):
    """SAC and tournament MAPLE on Wall; MAPLE's Down run (no SAC there) is left out. SAC's
    finals 100 and 300 / 200; steps cumulated over 5 generations of 10."""
    out, *_ = study
    fig7 = pd.read_csv(out / "fig7_sac.csv")
    assert set(fig7["obstacle"]) == {0}
    assert set(fig7["configuration"]) == {"SAC", "Tourn. MAPLE"}
    last = fig7[(fig7["configuration"] == "SAC") & (fig7["generation"] == 4)].iloc[0]
    assert last["mean"] == pytest.approx(1.0) and last["sd"] == pytest.approx(math.sqrt(0.5))
    assert last["env_steps"] == 50.0 and last["n"] == 2
    maple = fig7[(fig7["configuration"] == "Tourn. MAPLE") & (fig7["generation"] == 4)]
    assert maple["mean"].iloc[0] == pytest.approx(1.0)  # 150, 250 over D 200


def test_original_comparison_files_of_the_runs_that_share_the_originals_sets(study):
    out, _, dirs, root = study
    table = pd.read_csv(out / "original_comparison.csv")
    all_data = read_results_csv(root / "reference" / "eurogp2026" / "all_data.csv")
    expected = original_comparison(load_runs(dirs), all_data)
    pd.testing.assert_frame_equal(table, expected, check_dtype=False)
    assert set(table["configuration"]) == {"Lexi. MATPG"}
    mixed = table[(table["case"] == "mixed") & (table["generation"] == 4)].iloc[0]
    assert (mixed["matpg_mean"], mixed["original_mean"]) == (20.0, 20.0) and mixed["inside"]
    assert (out / "original_comparison.md").read_text() == comparison_markdown(expected)


def test_fig6_rows_of_classic_single_obstacle_champions_with_their_diagonal(study):
    """Tested on Wall: trained on Wall mean(300, 500), on Down 100, plain 50; on Down: 200,
    600, 100. No Maze row (no Maze champion); two-obstacle champions and other bodies are left
    out. Normalised: (cell - row min) / (diagonal - row min)."""
    out, *_ = study
    raw = pd.read_csv(out / "fig6_transfer_raw.csv", index_col=0)
    assert raw.index.name == "tested_on" and list(raw.index) == ["Wall", "Down"]
    assert list(raw.columns) == ["Wall", "Down", "None"]
    np.testing.assert_array_equal(raw.to_numpy(), [[400.0, 100.0, 50.0], [200.0, 600.0, 100.0]])
    norm = pd.read_csv(out / "fig6_transfer_normalised.csv", index_col=0)
    np.testing.assert_allclose(norm.to_numpy(), [[1.0, 50 / 350, 0.0], [0.2, 1.0, 0.0]])


def test_table1_mixed_of_multi_obstacle_champions_with_matpgs_denominators(study):
    """Only the champions trained on two obstacles (not the single-obstacle ones), classic
    body: Lexi. MATPG Wall 100, 300, 200, 200 / 200; Down 400, 400, 100, 400 / 400: mean
    0.8125, sd over the episodes (ddof=1) 0.375; the paper's row order; the obstacles not
    tested empty."""
    out, *_ = study
    t1 = pd.read_csv(out / "table1_mixed.csv", dtype={"obstacleTrain": str})
    assert list(t1["obstacleTrain"]) == ["01", "01"]
    assert list(t1["Algo Sel."]) == ["MAPLE Tourn.", "MATPG Lexi."]
    assert list(t1.columns[:7]) == ["obstacleTrain", "Algo Sel.", "folder", "Wall", "Down",
                                    "Maze", "Jump"]
    lm = t1.iloc[1]
    assert (lm["Wall"], lm["Down"]) == ("1.00±0.4", "0.81±0.4")
    assert lm["Down_sd"] == pytest.approx(0.375)
    assert lm["Wall_sd"] == pytest.approx(math.sqrt(1 / 6)) and lm["Wall_n"] == 4
    assert pd.isna(lm["Maze"]) and lm["Maze_n"] == 0
    tm = t1.iloc[0]
    assert (tm["Wall_mean"], tm["Down_mean"]) == (1.0, 2.0)


def test_best_agent_is_the_seed_best_on_mixed_episodes_of_folders_that_have_them(study):
    """Seed 1 (mixed 90 > 50; on Down, seed 0 is the better): Wall mean(200, 200) / 200,
    Down mean(100, 400) / 400; tournament MAPLE has no mixed episodes: no row."""
    out, *_ = study
    best = pd.read_csv(out / "table1_best_agent.csv", dtype={"obstacleTrain": str})
    assert list(best.columns) == ["obstacleTrain", "folder", "training_seed", "obstacle",
                                  "normalised_score"]
    assert set(best["folder"]) == {"naive_lexicase_matpg"}
    assert (best["training_seed"] == 1).all() and (best["obstacleTrain"] == "01").all()
    assert dict(zip(best["obstacle"], best["normalised_score"], strict=True)) == {
        "Wall": 1.0, "Down": 0.625}


def test_fig3_of_the_plain_environments_episodes(study):
    out, *_ = study
    body = pd.read_csv(out / "fig3_body_size.csv", index_col=0)
    assert list(body.index) == ["classic", "foot,big"]
    assert list(body["mean"]) == [200.0, 100.0] and list(body["ratio"]) == [1.0, 0.5]
    assert list(body["n"]) == [3, 2]


def test_report_md_states_the_main_numbers(study):
    out, *_ = study
    md = (out / "report.md").read_text()
    assert md.startswith("# matpg runs: tables and figures\n")
    assert "Runs: 11 (Tourn. MAPLE, Lexi. MAPLE, Lexi. MATPG, SAC)." in md
    assert "at generation 4 (runs not validated there yet are left out)" in md
    assert "Bonferroni alpha 0.005." in md
    assert "| 0,1 | Lexi. MATPG (20.0 ± 10.0, 3) | Tourn. MAPLE (6.0 ± 2.8, 2) |" in md
    assert "Ranking, easiest first: Down, Wall; the paper's: Wall, Down (different)." in md
    assert ("Normalised score = score / D_k: Wall 200.0 (matpg), Down 400.0 (matpg), Jump "
            "1265.0 (published), Stairs 795.0 (published), Maze 562.4 (published).") in md
    assert "| obstacles | Algo Sel. | seeds | Wall | Down |" in md
    assert "| 0,1 | MATPG Lexi. | 3 | 1.00±0.5 | 0.20±0.0 |" in md
    assert "| 0,1 | MAPLE Lexi. | 1 | 0.01 | 0.00 |" in md
    assert "| Wall | SAC | 2 | 1.00 ± 0.71 | 50 |" in md
    assert "| Wall | Tourn. MAPLE | 2 | 1.00 ± 0.35 | 50 |" in md
    assert "| Wall | 400.0 | 2 | 1 |" in md and "| Down | 600.0 | 1 | 1 |" in md
    assert "| 01 | MATPG Lexi. | 1.00±0.4 | 0.81±0.4 |  |  |  |" in md
    assert "| foot,big | 1.2 | 100.0 | 0.500 | 2 |" in md
    assert "| classic | 1 | 200.0 | 1.000 | 3 |" in md


# ----------------------------------------------------------- the Welch test: which runs


def _pair(root, reference_seeds, other_seeds, *, other_obstacles=(0, 1)):
    """Lexi. MATPG seeds on Wall and Down, Tourn. MAPLE seeds on ``other_obstacles``."""
    dirs = [make_run(root, f"ref_s{s}", seed=s, algorithm="matpg", method="lexicase",
                     finals={"mixed": 10.0 + 5 * s, "wall": 3.0 + s})
            for s in range(reference_seeds)]
    dirs += [make_run(root, f"oth_s{s}", seed=s, obstacles=other_obstacles,
                      finals={"mixed": 2.0 + s, "wall": 1.0 + 2 * s}) for s in range(other_seeds)]
    return dirs


@pytest.mark.parametrize("reference_seeds, other_seeds, other_obstacles, welch", [
    (2, 2, (0, 1), True),
    (1, 3, (0, 1), False),  # the reference has one seed
    (3, 1, (0, 1), False),  # no other configuration with two seeds
    (2, 2, (0, 4), False),  # the other one is on another obstacle set
])
def test_welch_csv_needs_the_reference_and_another_with_two_seeds_in_one_set(
        tmp_path, reference_seeds, other_seeds, other_obstacles, welch):
    dirs = _pair(tmp_path / "runs", reference_seeds, other_seeds,
                 other_obstacles=other_obstacles)
    written = write_run_report(dirs, tmp_path / "out", curves=False)
    assert ((tmp_path / "out" / "welch.csv") in written) is welch
    assert (tmp_path / "out" / "welch.csv").exists() is welch
    assert ("## Table 2" in (tmp_path / "out" / "report.md").read_text()) is welch


def test_welch_against_another_reference_and_case(tmp_path):
    """--against Tourn. MAPLE: it is the reference, Lexi. MATPG the other; case wall given."""
    dirs = _pair(tmp_path / "runs", 2, 3)
    write_run_report(dirs, tmp_path / "out", reference="Tourn. MAPLE", case="wall",
                     curves=False)
    row = pd.read_csv(tmp_path / "out" / "welch.csv").iloc[0]
    assert (row["reference"], row["other"], row["case"]) == ("Tourn. MAPLE", "Lexi. MATPG",
                                                             "wall")
    a, b = [1.0, 3.0, 5.0], [3.0, 4.0]
    assert row["p"] == pytest.approx(sps.ttest_ind(a, b, equal_var=False).pvalue)
    assert (row["mean_ref"], row["mean"]) == (3.0, 3.5)
    # Lexi. MATPG is no configuration of these runs any more: no welch.csv.
    written = write_run_report(dirs[:2], tmp_path / "out2", reference="Tourn. MAPLE",
                               curves=False)
    assert "welch.csv" not in {p.name for p in written}


def test_welch_case_defaults_to_main_over_the_first_case(tmp_path):
    """Plain runs with valid_alpha then valid_main: the case is main."""
    dirs = []
    for conf, values in (("ref", [1.0, 2.0, 4.0]), ("oth", [0.0, 1.0])):
        for s, v in enumerate(values):
            dirs.append(make_run(tmp_path / "runs", f"{conf}_s{s}", seed=s, plain_name=conf,
                                 finals={"alpha": 100.0 - v, "main": v}))
    write_run_report(dirs, tmp_path / "out", reference="ref", curves=False)
    row = pd.read_csv(tmp_path / "out" / "welch.csv", keep_default_na=False).iloc[0]
    assert (row["case"], row["other"], row["n_obstacles"], row["obstacles"]) == (
        "main", "oth", 0, "")
    assert row["mean_ref"] == pytest.approx(7 / 3)


def test_welch_case_without_mixed_or_main_is_the_first_case(tmp_path):
    """Runs on Wall and Down with no mixed score: the first case, wall (easiest first)."""
    root = tmp_path / "runs"
    dirs = [make_run(root, f"ref_s{s}", seed=s, algorithm="matpg", method="lexicase",
                     finals={"down": 50.0 + s, "wall": 10.0 + s}) for s in range(2)]
    dirs += [make_run(root, f"oth_s{s}", seed=s, finals={"down": 1.0, "wall": 1.0 + 3 * s})
             for s in range(2)]
    write_run_report(dirs, tmp_path / "out", curves=False)
    row = pd.read_csv(tmp_path / "out" / "welch.csv").iloc[0]
    assert row["case"] == "wall" and row["mean_ref"] == 10.5 and row["mean"] == 2.5


# ----------------------------------------------------------------- figures of the runs


def test_curves_per_obstacle_set_and_mixed_boxes_only_for_several_sets(tmp_path):
    """A plain setting (no suffix) and one obstacle set with mixed scores: curves and boxes
    per setting, no final_boxes_mixed (one set with mixed scores only)."""
    root = tmp_path / "runs"
    dirs = [make_run(root, f"p_s{s}", seed=s, plain_name="smoke", finals={"main": 1.0 + s})
            for s in range(2)]
    dirs += [make_run(root, f"o_s{s}", seed=s, finals={"wall": 1.0, "mixed": 2.0 + s})
             for s in range(2)]
    names = {p.name for p in write_run_report(dirs, tmp_path / "out")}
    for stem in ("curves", "final_boxes", "curves_obs01", "final_boxes_obs01"):
        assert {f"{stem}.png", f"{stem}.pdf"} <= names
    assert not any(n.startswith("final_boxes_mixed") for n in names)


# ------------------------------------------------------------- without some inputs


def test_report_without_matching_reference_data_writes_no_comparison(tmp_path):
    dirs = _pair(tmp_path / "runs", 2, 2)
    empty = tmp_path / "nothing"
    empty.mkdir()
    names = {p.name for p in write_run_report(dirs, tmp_path / "a", reference_dir=empty,
                                              curves=False)}
    assert not any(n.startswith("original_comparison") for n in names)
    ref = _reference_dir(tmp_path)  # Lexi. MATPG at generations 2 and 4: a match
    names = {p.name for p in write_run_report(dirs, tmp_path / "b", reference_dir=ref,
                                              curves=False)}
    assert {"original_comparison.csv", "original_comparison.md"} <= names
    other = _pair(tmp_path / "runs_04", 2, 2, other_obstacles=(0, 4))
    names = {p.name for p in write_run_report(other[2:], tmp_path / "c", reference_dir=ref,
                                              curves=False)}
    assert not any(n.startswith("original_comparison") for n in names)


def test_report_without_studies_writes_no_study_tables(tmp_path):
    """Multi-obstacle runs only: no difficulty study, no SAC; published D; T1 first half."""
    dirs = _pair(tmp_path / "runs", 2, 2)
    (tmp_path / "none").mkdir()
    names = {p.name for p in write_run_report(dirs, tmp_path / "out", curves=False,
                                              reference_dir=tmp_path / "none")}
    assert names == {"summary.csv", "finals.csv", "welch.csv", "denominators.csv",
                     "table1_population.csv", "report.md"}
    d = pd.read_csv(tmp_path / "out" / "denominators.csv")
    assert (d["source"] == "published").all()
    assert list(d["D"]) == [PUBLISHED_DENOMINATORS[k] for k in range(5)]
    t1 = pd.read_csv(tmp_path / "out" / "table1_population.csv").set_index("configuration")
    assert t1.loc["Lexi. MATPG", "Wall_mean"] == pytest.approx(3.5 / PUBLISHED_DENOMINATORS[0])
    md = (tmp_path / "out" / "report.md").read_text()
    assert "Difficulty of each obstacle" not in md and "SAC next to MAPLE" not in md


def test_report_of_single_obstacle_runs_alone_has_no_table1_population(tmp_path):
    dirs = [make_run(tmp_path / "runs", f"w_s{s}", seed=s, obstacles=(0,),
                     finals={"wall": 10.0 * (s + 1)}) for s in range(2)]
    names = {p.name for p in write_run_report(dirs, tmp_path / "out", curves=False)}
    assert "table1_population.csv" not in names and "fig5_difficulty.csv" in names
    assert "fig7_sac.csv" not in names
    md = (tmp_path / "out" / "report.md").read_text()
    assert "Ranking, easiest first: Wall; the paper's: Wall (the same)." in md
    assert "| 1 | Wall | 2 | 3 (4) | " in md


def test_report_md_t1_columns_by_difficulty_and_one_sac_seed_without_sd(tmp_path):
    """Runs on Jump and Maze: T1's columns Maze then Jump (the difficulty order, not the
    index); one SAC seed on Jump (published D 1265): its mean alone, no sd."""
    root = tmp_path / "runs"
    dirs = [make_run(root, f"jm_s{s}", seed=s, obstacles=(2, 4), algorithm="matpg",
                     method="lexicase", finals={"jump": 1.0, "maze": 1.0, "mixed": 1.0})
            for s in range(2)]
    dirs.append(make_run(root, "sac_s0", seed=0, obstacles=(2,), sac=True,
                         finals={"jump": 506.0}))
    write_run_report(dirs, tmp_path / "out", curves=False)
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| obstacles | Algo Sel. | seeds | Maze | Jump |" in md
    assert "| Jump | SAC | 1 | 0.40 | 50 |" in md


def test_single_obstacle_runs_of_other_configurations_are_no_difficulty_study(tmp_path):
    dirs = [make_run(tmp_path / "runs", f"w_s{s}", seed=s, obstacles=(0,), algorithm="matpg",
                     method="lexicase", finals={"wall": 10.0 * (s + 1)}) for s in range(2)]
    names = {p.name for p in write_run_report(dirs, tmp_path / "out", curves=False)}
    assert "fig5_difficulty.csv" not in names
    assert (pd.read_csv(tmp_path / "out" / "denominators.csv")["source"] == "published").all()


# -------------------------------------------------------------------------- re-tests


def test_retests_alone_use_the_published_denominators(tmp_path):
    path = tmp_path / "retest.csv"
    _retest_rows().to_csv(path, index=False)
    names = {p.name for p in write_run_report([], tmp_path / "out", retests=[path])}
    assert names == {"fig6_transfer_raw.csv", "fig6_transfer_normalised.csv",
                     "fig6_transfer.png", "fig6_transfer.pdf", "table1_mixed.csv",
                     "table1_best_agent.csv", "fig3_body_size.csv", "fig3_body_size.png",
                     "fig3_body_size.pdf", "denominators.csv", "report.md"}
    t1 = pd.read_csv(tmp_path / "out" / "table1_mixed.csv").set_index("Algo Sel.")
    assert t1.loc["MATPG Lexi.", "Wall_mean"] == pytest.approx(200.0 / PUBLISHED_DENOMINATORS[0])
    assert t1.loc["MATPG Lexi.", "Down_mean"] == pytest.approx(325.0 / PUBLISHED_DENOMINATORS[1])
    md = (tmp_path / "out" / "report.md").read_text()
    assert "Runs:" not in md


def test_retests_of_several_tables_are_read_together(tmp_path):
    rows = _retest_rows()
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    rows.iloc[:12].to_csv(a, index=False)  # the rows of Fig. 6 and T1 split over two
    rows.iloc[12:].to_csv(b, index=False)
    write_run_report([], tmp_path / "out", retests=[a, b])
    raw = pd.read_csv(tmp_path / "out" / "fig6_transfer_raw.csv", index_col=0)
    assert raw.loc["Wall", "Wall"] == 400.0
    t1 = pd.read_csv(tmp_path / "out" / "table1_mixed.csv").set_index("Algo Sel.")
    assert t1.loc["MATPG Lexi.", "Wall_n"] == 4


def test_a_table_without_obstacle_train_reads_it_from_tasks_trained(tmp_path):
    """dataMultiObstacle.csv's layout: twoTasks is Wall and Down; no obstacleTest column in
    another table reads as the plain environment's episodes."""
    multi = pd.DataFrame({"tasksTrained": ["twoTasks"] * 3 + ["sevenTasks"],
                          "folder": ["naive_lexicase_matpg"] * 4, "obstacleTest": [0, 1, 10, 0],
                          "seedTraining": [0] * 4, "seedTesting": [0, 1, 2, 3],
                          "score": [90.730, 132.424, 5.0, 1.0]})
    multi.to_csv(tmp_path / "multi.csv", index=False)
    frame = report._retest_frame(tmp_path / "multi.csv")
    assert list(frame["obstacleTrain"]) == ["01", "01", "01", "none"]
    assert frame["obstacleTest"].notna().all()
    body = pd.DataFrame({"obstacleTrain": ["none", "none"], "seedTraining": [0, 0],
                         "seedTesting": [0, 1], "score": [1.0, 2.0],
                         "bodyChanged": ["classic", "foot,big"]})
    body.to_csv(tmp_path / "body.csv", index=False)
    assert report._retest_frame(tmp_path / "body.csv")["obstacleTest"].isna().all()
    write_run_report([], tmp_path / "out", retests=[tmp_path / "multi.csv"])
    t1 = pd.read_csv(tmp_path / "out" / "table1_mixed.csv", dtype={"obstacleTrain": str})
    assert list(t1["obstacleTrain"]) == ["01"]
    assert t1.loc[0, "Wall_mean"] == pytest.approx(0.1) and t1.loc[0, "Down_mean"] == (
        pytest.approx(0.1))


def test_a_retest_table_without_body_column_is_all_classic(tmp_path):
    rows = _retest_rows()
    rows = rows[rows["bodyChanged"] == "classic"].drop(columns=["bodyChanged", "bodyScale"])
    rows.to_csv(tmp_path / "t.csv", index=False)
    names = {p.name for p in write_run_report([], tmp_path / "out", retests=[tmp_path / "t.csv"])}
    assert "fig6_transfer_raw.csv" in names and "table1_mixed.csv" in names
    assert "fig3_body_size.csv" not in names  # one body only
    raw = pd.read_csv(tmp_path / "out" / "fig6_transfer_raw.csv", index_col=0)
    assert raw.loc["Wall", "Wall"] == 400.0


def test_fig3_of_obstacle_episodes_when_no_plain_episode(tmp_path):
    """Without plain-environment episodes every row is a body's episode."""
    rows = pd.DataFrame({"obstacleTrain": ["0"] * 4, "obstacleTest": [0, 0, 0, 0],
                         "seedTraining": [0] * 4, "seedTesting": [0, 1, 2, 3],
                         "score": [10.0, 30.0, 40.0, 40.0],
                         "bodyChanged": ["classic", "classic", "torso,small", "torso,small"]})
    rows.to_csv(tmp_path / "t.csv", index=False)
    write_run_report([], tmp_path / "out", retests=[tmp_path / "t.csv"])
    body = pd.read_csv(tmp_path / "out" / "fig3_body_size.csv", index_col=0)
    assert list(body["ratio"]) == [1.0, 2.0]


def test_fig3_needs_the_classic_body(tmp_path):
    rows = pd.DataFrame({"obstacleTrain": ["none"] * 2, "seedTraining": [0, 0],
                         "seedTesting": [0, 1], "score": [1.0, 2.0],
                         "bodyChanged": ["foot,big", "torso,small"]})
    rows.to_csv(tmp_path / "t.csv", index=False)
    names = {p.name for p in write_run_report([], tmp_path / "out", retests=[tmp_path / "t.csv"])}
    assert "fig3_body_size.csv" not in names


# ----------------------------------------------------------------------- small helpers


def test_setting_titles_and_stems():
    known = {0: "Wall", 1: "Down", 4: "Maze", 5: "Ramp"}
    assert report._setting_title(0, "", known) == "Plain environment"
    assert report._setting_title(1, "4", known) == "1 obstacle (Maze)"
    assert report._setting_title(3, "5,0,1", known) == "3 obstacles (Ramp, Wall, Down)"
    assert report._setting_stem(0, "") == ""
    assert report._setting_stem(3, "0,1,4") == "_obs014"


def test_missing_key_names_the_key_and_where_it_was_looked_up():
    def lookup():
        return {}["valid_wall"]

    try:
        lookup()
    except KeyError as e:
        message = missing_key(e)
    assert message.startswith("no key 'valid_wall' (KeyError in lookup, test_report_rules.py:")
    assert message.endswith(")")


def test_comparison_markdown_rows():
    table = pd.DataFrame([
        {"configuration": "Lexi. MATPG", "obstacles": "0,1", "generation": 50, "case": "wall",
         "matpg_mean": 12.34, "matpg_min": 10.0, "matpg_max": 14.68, "matpg_seeds": 2,
         "matpg_sections": 1.25, "original_mean": 11.0, "original_min": 9.0,
         "original_max": 13.0, "original_seeds": 10, "original_sections": 0.5, "inside": True},
        {"configuration": "Tourn. MAPLE", "obstacles": "0,1,4", "generation": 0,
         "case": "mixed", "matpg_mean": 5.0, "matpg_min": 5.0, "matpg_max": 5.0,
         "matpg_seeds": 1, "matpg_sections": 0.0, "original_mean": 1.0, "original_min": 0.0,
         "original_max": 2.0, "original_seeds": 3, "original_sections": 0.0, "inside": False},
    ])
    lines = comparison_markdown(table).splitlines()
    assert len(lines) == 4 and lines[1] == "|---|---|---|---|---|---|---|---|---|"
    assert lines[2] == ("| Lexi. MATPG | 0,1 | 50 | wall | 12.3 [10.0 - 14.7] (2) | 1.2 | 11.0 "
                        "[9.0 - 13.0] (10) | 0.5 | yes |")
    assert lines[3] == ("| Tourn. MAPLE | 0,1,4 | 0 | mixed | 5.0 (1) | 0.0 | 1.0 [0.0 - 2.0] "
                        "(3) | 0.0 | no |")


def test_welch_markdown_lists_the_generations_and_the_corrected_alpha():
    welch = pd.DataFrame([
        {"obstacles": "0,1,4", "reference": "Lexi. MATPG", "other": "Tourn. MAPLE",
         "generation": 100, "mean_ref": 10.04, "sd_ref": 1.26, "n_ref": 10, "mean": 8.0,
         "sd": 2.0, "n": 9, "t": 2.12345, "df": 15.55, "p": 0.0456789, "d": 1.234,
         "alpha_corrected": 0.0025, "significant": False},
        {"obstacles": "0,1", "reference": "Lexi. MATPG", "other": "Lexi. MAPLE",
         "generation": 50, "mean_ref": 1.0, "sd_ref": 0.5, "n_ref": 3, "mean": 0.0, "sd": 0.25,
         "n": 3, "t": 3.0, "df": 2.9, "p": 0.001, "d": 2.5, "alpha_corrected": 0.0025,
         "significant": True}])
    lines = report._welch_markdown(welch)
    assert lines[0] == "## Table 2: Welch t-test of the reference against each configuration"
    assert "at generation 50, 100 (runs" in lines[2] and "Bonferroni alpha 0.0025." in lines[2]
    assert lines[6] == ("| 0,1,4 | Lexi. MATPG (10.0 ± 1.3, 10) | Tourn. MAPLE (8.0 ± 2.0, 9) "
                        "| 2.123 | 15.6 | 0.0457 | 1.23 | False |")
    assert lines[7].endswith("| 3.000 | 2.9 | 0.0010 | 2.50 | True |")
    assert lines[-1] == ""


def test_a_runs_own_obstacle_is_named_in_the_difficulty_study_and_denominators(tmp_path):
    root = tmp_path / "runs"
    dirs = []
    for seed, score in enumerate([30.0, 50.0]):
        run = make_run(root, f"ramp_s{seed}", seed=seed, obstacles=(5,),
                       finals={"ramp": score})
        config = yaml.safe_load((run / "config.yaml").read_text())
        config["env"]["user_obstacles"] = [{"name": "ramp"}]
        (run / "config.yaml").write_text(yaml.safe_dump(config))
        dirs.append(run)
    write_run_report(dirs, tmp_path / "out", curves=False)
    d = pd.read_csv(tmp_path / "out" / "denominators.csv").set_index("obstacle")
    assert (d.loc[5, "name"], d.loc[5, "D"], d.loc[5, "source"]) == ("Ramp", 40.0, "matpg")
    assert list(d.index) == [0, 1, 2, 3, 4, 5]
    fig5 = pd.read_csv(tmp_path / "out" / "fig5_difficulty.csv", index_col="obstacle")
    assert fig5.loc[5, "name"] == "Ramp"


def test_stats_command_passes_against_to_the_welch_test(tmp_path):
    """``matpg stats FOLDER --against X``: the run folders under FOLDER, X the reference."""
    from typer.testing import CliRunner

    from matpg.cli import app

    _pair(tmp_path / "runs", 2, 3)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["stats", str(tmp_path / "runs"), "--out", str(out),
                                      "--against", "Tourn. MAPLE"])
    assert result.exit_code == 0, result.output
    row = pd.read_csv(out / "welch.csv").iloc[0]
    assert (row["reference"], row["other"], row["n_ref"], row["n"]) == (
        "Tourn. MAPLE", "Lexi. MATPG", 3, 2)
