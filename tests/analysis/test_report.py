"""Tests for matpg.analysis.report and matpg.analysis.plots: fake run folders, hand cases,
the reference data."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats as sps

from matpg.analysis import plots
from matpg.analysis.reference import write_reference_report
from matpg.analysis.report import write_run_report
from matpg.analysis.run_stats import (
    final_scores,
    gecco_final_scores,
    summarise_runs,
    welch_against,
)
from matpg.analysis.tables import load_runs, read_gecco_log
from tests.helpers import needs_reference

needs_reference = needs_reference("eurogp2026/dataMultiObstacle.csv")

BASE_COLUMNS = ["generation", "train_min", "train_mean", "train_max", "n_roots", "n_team_roots",
                "n_vertices", "n_programs", "n_evaluated", "eval_seconds", "other_seconds",
                "env_steps", "steps_per_s"]


def make_run(root: Path, name: str, *, seed: int, algorithm: str = "matpg",
             method: str = "lexicase", obstacles=(0, 1), finals: dict | None = None,
             generations: int = 5, every: int = 2) -> Path:
    """A fake run folder: validation every ``every`` generations and at the last one.

    ``finals`` gives the last generation's validation scores per case; earlier validated
    generations get half of them; sections = score // 10.
    """
    run = root / name
    run.mkdir(parents=True)
    plain = not obstacles
    config = {
        "name": name.rsplit("_s", 1)[0] if plain else f"{method}_{algorithm}",
        "seed": seed,
        "generations": generations,
        "env": {"id": "HalfCheetah-v5" if plain else "Obstacles/HalfCheetahObstacles-v0",
                "kwargs": {}, "max_steps": 100, "obstacles": list(obstacles)},
        "graph": {"algorithm": algorithm, "n_roots": 10},
        "selection": {"method": method, "tournament_size": 3},
    }
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    names = {0: "wall", 1: "down", 2: "jump", 3: "stairs", 4: "maze"}
    cases = ["main"] if plain else [names[o] for o in obstacles] + (
        ["mixed"] if len(obstacles) > 1 else [])
    finals = finals or {}
    rows = []
    for g in range(generations):
        row = {c: float(g) for c in BASE_COLUMNS}
        row["generation"] = g
        row["train_max"] = 10.0 * g + seed
        validated = g % every == 0 or g == generations - 1
        for c in cases:
            score = finals.get(c, 1.0) * (1.0 if g == generations - 1 else 0.5)
            row[f"valid_{c}"] = score if validated else np.nan
            row[f"valid_sections_{c}"] = score // 10 if validated else np.nan
        row["valid_seconds"] = 0.1
        rows.append(row)
    pd.DataFrame(rows).to_csv(run / "metrics.csv", index=False)
    return run


@pytest.fixture
def runs(tmp_path):
    """Three Lexi. MATPG and three Tourn. MAPLE seeds on {0,1}, one Lexi. MAPLE seed."""
    dirs = []
    for seed, mixed in enumerate([10.0, 20.0, 30.0]):
        dirs.append(make_run(tmp_path, f"lm_s{seed}", seed=seed,
                             finals={"mixed": mixed, "wall": 2 * mixed, "down": 5.0}))
    for seed, mixed in enumerate([4.0, 6.0, 11.0]):
        dirs.append(make_run(tmp_path, f"tm_s{seed}", seed=seed, algorithm="maple",
                             method="tournament", finals={"mixed": mixed}))
    dirs.append(make_run(tmp_path, "lmaple_s0", seed=0, algorithm="maple",
                         finals={"mixed": 7.0}))
    return dirs


# ------------------------------------------------------------------------------ runs


def test_load_runs_labels_and_columns(runs, tmp_path):
    df = load_runs(runs)
    assert len(df) == 7 * 5
    first = df[df["run"] == "lm_s1"].iloc[0]
    assert first["configuration"] == "Lexi. MATPG"
    assert first["seed"] == 1 and first["algorithm"] == "matpg"
    assert first["selection"] == "lexicase"
    assert first["n_obstacles"] == 2 and first["obstacles"] == "0,1"
    assert set(df["configuration"]) == {"Lexi. MATPG", "Tourn. MAPLE", "Lexi. MAPLE"}
    for col in [*BASE_COLUMNS, "valid_wall", "valid_sections_mixed", "valid_seconds"]:
        assert col in df.columns
    assert df.loc[df["generation"] == 1, "valid_mixed"].isna().all()

    plain = load_runs([make_run(tmp_path / "plain", "smoke_s0", seed=0, algorithm="maple",
                                method="tournament", obstacles=())])
    assert set(plain["configuration"]) == {"smoke"}
    assert (plain["n_obstacles"] == 0).all() and (plain["obstacles"] == "").all()
    assert "valid_main" in plain.columns


def test_load_runs_missing_files(tmp_path, runs):
    empty = tmp_path / "not_a_run"
    empty.mkdir()
    (empty / "config.yaml").write_text("name: x\n")
    with pytest.raises(ValueError, match=r"not_a_run: missing metrics\.csv$"):
        load_runs([runs[0], empty])
    bare = tmp_path / "bare"
    bare.mkdir()
    with pytest.raises(ValueError, match="bare: missing config.yaml and metrics.csv"):
        load_runs([bare])
    with pytest.raises(ValueError, match="no run folders"):
        load_runs([])


def test_final_scores_and_summary_hand_case(runs):
    df = load_runs(runs)
    finals = final_scores(df)
    assert len(finals) == 7
    assert (finals["final_generation"] == 4).all()
    summary = summarise_runs(df)
    assert list(summary["configuration"]) == ["Tourn. MAPLE", "Lexi. MAPLE", "Lexi. MATPG"]
    lm = summary.set_index("configuration").loc["Lexi. MATPG"]
    assert lm["n_seeds"] == 3 and lm["seeds"] == "0,1,2"
    assert lm["final_generation"] == 4 and lm["final_generation_max"] == 4
    assert lm["valid_mixed_mean"] == pytest.approx(20.0)
    assert lm["valid_mixed_sd"] == pytest.approx(10.0)  # ddof=1 of 10, 20, 30
    assert lm["valid_wall_mean"] == pytest.approx(40.0)
    assert lm["valid_wall_sd"] == pytest.approx(20.0)
    assert lm["valid_down_sd"] == pytest.approx(0.0)
    assert lm["valid_mixed"] == "20.0 ± 10.0"
    assert lm["sections_mixed_mean"] == pytest.approx(2.0)  # 1, 2, 3
    one = summary.set_index("configuration").loc["Lexi. MAPLE"]
    assert one["n_seeds"] == 1 and np.isnan(one["valid_mixed_sd"])


def test_final_scores_of_unfinished_run(tmp_path):
    """A run still going: its latest validated generation, not the last logged one."""
    run = make_run(tmp_path, "r_s0", seed=0, finals={"mixed": 8.0}, generations=5, every=2)
    metrics = pd.read_csv(run / "metrics.csv").iloc[:4]  # generations 0..3, validated 0, 2
    metrics.to_csv(run / "metrics.csv", index=False)
    finals = final_scores(load_runs([run]))
    assert finals.loc[0, "last_generation"] == 3
    assert finals.loc[0, "final_generation"] == 2
    assert finals.loc[0, "valid_mixed"] == pytest.approx(4.0)


def test_welch_against_hand_case(runs):
    table = welch_against(load_runs(runs))
    assert list(table["other"]) == ["Tourn. MAPLE"]  # Lexi. MAPLE has one seed only
    row = table.iloc[0]
    a, b = np.array([10.0, 20.0, 30.0]), np.array([4.0, 6.0, 11.0])
    ref = sps.ttest_ind(a, b, equal_var=False)
    assert row["t"] == pytest.approx(ref.statistic)
    assert row["p"] == pytest.approx(ref.pvalue)
    d = (a.mean() - b.mean()) / np.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2)
    assert row["d"] == pytest.approx(d)
    assert row["n_ref"] == 3 and row["n"] == 3 and row["n_obstacles"] == 2
    assert row["alpha_corrected"] == pytest.approx(0.005)
    with pytest.raises(ValueError, match="Tourn. MATPG"):
        welch_against(load_runs(runs), reference="Tourn. MATPG")


def test_welch_leaves_out_runs_still_going(runs, tmp_path):
    """A seed validated only at generation 0 so far is not compared with finished seeds."""
    going = make_run(tmp_path / "going", "tm_s3", seed=3, algorithm="maple",
                     method="tournament", finals={"mixed": 1000.0})
    metrics = pd.read_csv(going / "metrics.csv").iloc[:2]  # generations 0, 1; validated 0
    metrics.to_csv(going / "metrics.csv", index=False)
    table = welch_against(load_runs([*runs, going]))
    row = table.iloc[0]
    assert row["other"] == "Tourn. MAPLE" and row["n"] == 3
    assert row["mean"] == pytest.approx(7.0)  # 4, 6, 11: not the 500 of generation 0
    assert row["generation"] == 4


def test_write_run_report(runs, tmp_path):
    extra = make_run(tmp_path / "three", "lm3_s0", seed=0, obstacles=(0, 1, 4),
                     finals={"mixed": 5.0})
    out = tmp_path / "report"
    written = write_run_report([*runs, extra], out)
    names = {p.name for p in written}
    assert {"summary.csv", "finals.csv", "welch.csv"} <= names
    for stem in ["curves_obs01", "final_boxes_obs01", "curves_obs014", "final_boxes_obs014",
                 "final_boxes_mixed"]:
        for fmt in ("png", "pdf"):
            assert f"{stem}.{fmt}" in names
    for p in written:
        assert p.is_file() and p.stat().st_size > 0, p
    assert (out / "curves_obs01.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "curves_obs01.pdf").read_bytes()[:5] == b"%PDF-"
    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 4

    # No welch.csv without a second configuration with >= 2 seeds.
    lonely = write_run_report(runs[:3], tmp_path / "lonely")
    assert "welch.csv" not in {p.name for p in lonely}


def test_plots_save_and_cases(tmp_path):
    fig, axes = plots.new_figure(4)
    assert len(axes) == 4
    written = plots.save(fig, tmp_path / "sub" / "fig.png")
    assert [p.name for p in written] == ["fig.png", "fig.pdf"]
    assert all(p.stat().st_size > 0 for p in written)
    df = pd.DataFrame({"valid_mixed": [1.0], "valid_sections_wall": [1.0],
                       "valid_seconds": [0.0], "valid_wall": [2.0], "valid_down": [np.nan]})
    assert plots.validation_cases(df) == ["wall", "mixed"]


# ------------------------------------------------------------------------- GECCO logs

GECCO_LOG = """\
                                                 Train                      Valid
      Gen   NbVert   NbActR  NbTeamR      Min      Avg      Max      Min      Avg      Max  T_mutat   T_eval  T_valid  T_decim  T_total
        0     1000     1000        0 -2351.65  -642.36   212.51 -1119.45  -335.32   283.21     0.00     8.71    20.97     0.11    30.09
        1     1000     1000        0 -1654.97  -474.36   292.00                                0.26     8.72     0.00     0.09    39.28
        2     1000     1000        0 -1495.73  -348.71   325.56  -900.00   100.00   400.50     0.26     8.65    20.00     0.08    88.37
        3     1000     1000        0 -1495.73  -348.71   330.00  -900.00   100.00   450.00     0.26     8.65    20.00  0.08100088.37
"""  # noqa: E501


def test_read_gecco_log(tmp_path):
    path = tmp_path / "MAPLE.half_cheetah.seed3.std"
    path.write_text(GECCO_LOG)
    log = read_gecco_log(path)
    assert list(log["generation"]) == [0, 1, 2, 3]
    assert log.loc[0, "valid_max"] == pytest.approx(283.21)
    assert np.isnan(log.loc[1, "valid_max"])
    assert log.loc[1, "train_max"] == pytest.approx(292.0)
    assert log.loc[1, "t_total"] == pytest.approx(39.28)
    assert log.loc[3, "valid_max"] == pytest.approx(450.0) and np.isnan(log.loc[3, "t_total"])
    # The notebook recipe: the last row without missing values (gen 3 has merged times).
    finals = gecco_final_scores(log.assign(seed=3))
    assert finals.loc[3] == pytest.approx(400.5)


def test_gecco_training_table_hand_case():
    """Per generation: the original's seeds' mean, min, max of Train Max, and each matpg
    configuration's over its runs (a run that stopped early leaves its cells empty)."""
    from matpg.analysis.run_stats import gecco_training_table

    logs = pd.DataFrame({"seed": [0, 0, 1, 1], "generation": [0, 1, 0, 1],
                         "train_max": [10.0, 30.0, 20.0, 50.0]})
    runs = pd.DataFrame({"run": ["a", "a", "b"], "configuration": ["x", "x", "x"],
                         "generation": [0, 1, 0], "train_max": [1.0, 5.0, 3.0]})
    t = gecco_training_table(logs, runs, 1).set_index("generation")
    assert t.loc[1, "original_mean"] == 40.0 and t.loc[1, "original_min"] == 30.0
    assert t.loc[0, "original_max"] == 20.0 and t.loc[0, "original_seeds"] == 2
    assert t.loc[0, "x_mean"] == 2.0 and t.loc[0, "x_seeds"] == 2
    assert t.loc[1, "x_mean"] == 5.0 and t.loc[1, "x_seeds"] == 1
    assert np.isnan(t.loc[1, "b"]) and t.loc[1, "a"] == 5.0


# --------------------------------------------------------------------- reference data


@needs_reference
def test_reference_report_t1_and_fig3(reference_report):
    out, written = reference_report
    for p in written:
        assert p.is_file() and p.stat().st_size > 0, p
    names = {p.name for p in written}
    for stem in ["fig3_body_size", "fig6_transfer", "gecco_maple_curves"]:
        assert {f"{stem}.png", f"{stem}.pdf"} <= names
    t1 = pd.read_csv(out / "table1_mixed.csv").set_index("Algo Sel.")
    assert list(t1.columns[1:6]) == ["Wall", "Down", "Maze", "Jump", "Stairs"]
    assert round(t1.loc["MATPG Lexi.", "Down_mean"], 3) == 0.905
    assert round(t1.loc["MATPG Lexi.", "Down_sd"], 3) == 0.210
    assert round(t1.loc["MAPLE Tourn.", "Wall_mean"], 3) == 0.239
    assert round(t1.loc["MAPLE Tourn.", "Wall_sd"], 3) == 0.231
    assert t1.loc["MATPG Lexi.", "Down"] == "0.91±0.2"
    assert " ".join(t1.loc["MAPLE Lexi.", ["Wall", "Down", "Maze", "Jump", "Stairs"]]) == (
        "0.12±0.2 0.60±0.2 0.15±0.2 0.10±0.0 0.10±0.1")
    body = pd.read_csv(out / "fig3_body_size.csv", index_col=0)
    assert round(body.loc["classic", "mean"]) == 3622
    assert body.loc["thigh,big", "ratio"] == pytest.approx(0.944, abs=1e-3)
    assert body.loc["torso,small", "ratio"] == pytest.approx(0.579, abs=1e-3)
    t2 = pd.read_csv(out / "table2_welch.csv").set_index("other")
    assert (t2["p"].round(3) == t2["published_p"]).all()
    assert (t2["d"].round(2) == t2["published_d"]).all()
    fig6 = pd.read_csv(out / "fig6_transfer_raw.csv", index_col=0)
    assert fig6.loc["Maze", "Maze"] == pytest.approx(374.76, abs=0.005)
    report = (out / "report.md").read_text()
    assert "**NO**" not in report and "All checked numbers match" in report


@needs_reference
def test_reference_report_gecco_finals(reference_report):
    out, _ = reference_report
    finals = pd.read_csv(out / "gecco_maple_final.csv")
    assert len(finals) == 10
    np.testing.assert_allclose(finals["final_valid_max"], finals["published"], atol=0.051)
    assert finals["final_valid_max"].mean() == pytest.approx(2690.4, abs=0.05)
    assert finals["final_valid_max"].std(ddof=1) == pytest.approx(226.3, abs=0.05)


def test_reference_report_missing_dir(tmp_path):
    with pytest.raises(FileNotFoundError, match="reference data not found"):
        write_reference_report(tmp_path / "nowhere", tmp_path / "out")


def test_original_comparison_maps_cases_to_the_originals_columns(tmp_path):
    from matpg.analysis.report import comparison_markdown
    from matpg.analysis.run_stats import original_comparison

    runs = load_runs([
        make_run(tmp_path, "a_s0", seed=0, finals={"wall": 300.0, "down": 100.0, "mixed": 200.0},
                 generations=51, every=50),
        make_run(tmp_path, "a_s1", seed=1, finals={"wall": 500.0, "down": 300.0, "mixed": 400.0},
                 generations=51, every=50),
    ])
    base = {"folder": "Lexi.MATPG", "taskGroup": "twoTasks", "Gen": 50}
    all_data = pd.DataFrame([
        {**base, "seed": s, "ValidationScoreObs0": w, "ValidationScoreObs1": d,
         "ValidationScoreObs01": m, "ValidationSuccessObs0": 1.0,
         "ValidationSuccessObs1": 0.0, "ValidationSuccessObs01": 0.5}
        for s, (w, d, m) in enumerate([(350.0, 50.0, 250.0), (450.0, 90.0, 260.0)])
    ] + [{**base, "folder": "Tourn.MAPLE", "seed": 0, "ValidationScoreObs01": 1.0,
          "ValidationScoreObs0": 1.0, "ValidationScoreObs1": 1.0}])
    table = original_comparison(runs, all_data).set_index("case")
    assert set(table["generation"]) == {50}  # generation 0 is not in the original's rows
    assert table.loc["wall", "matpg_mean"] == 400.0
    assert (table.loc["wall", "original_min"], table.loc["wall", "original_max"]) == (350, 450)
    assert table.loc["wall", "inside"] and not table.loc["down", "inside"]
    assert table.loc["mixed", "original_mean"] == 255.0
    assert table.loc["mixed", "original_sections"] == 0.5
    assert table.loc["mixed", "matpg_sections"] == 30.0  # make_run: sections = score // 10
    assert "| Lexi. MATPG | 0,1 | 50 | mixed | 300.0 [200.0 - 400.0] (2)" in \
        comparison_markdown(table.reset_index())


def test_final_scores_take_each_case_at_its_own_last_validation(tmp_path):
    """A case left empty at the last validation (a hand-merged metrics.csv) keeps its
    earlier score; final_generation is the latest generation of any of the scores."""
    run = make_run(tmp_path, "r_s0", seed=0, finals={"wall": 6.0, "mixed": 8.0})
    metrics = pd.read_csv(run / "metrics.csv")
    metrics.loc[metrics["generation"] == 4, ["valid_wall", "valid_sections_wall"]] = np.nan
    metrics.to_csv(run / "metrics.csv", index=False)
    finals = final_scores(load_runs([run]))
    assert finals.loc[0, "valid_wall"] == pytest.approx(3.0)  # generation 2: half of 6
    assert finals.loc[0, "valid_mixed"] == pytest.approx(8.0)  # generation 4
    assert finals.loc[0, "final_generation"] == 4


def test_summary_final_generation_is_the_earliest_over_the_seeds(tmp_path):
    """A group with a seed still going: ``final_generation`` is the smallest final validated
    generation over its seeds, ``final_generation_max`` the largest."""
    dirs = [make_run(tmp_path, f"lm_s{s}", seed=s, finals={"mixed": 10.0}) for s in range(2)]
    metrics = pd.read_csv(dirs[1] / "metrics.csv").iloc[:4]  # validated at 0 and 2 so far
    metrics.to_csv(dirs[1] / "metrics.csv", index=False)
    row = summarise_runs(load_runs(dirs)).iloc[0]
    assert row["n_seeds"] == 2
    assert (row["final_generation"], row["final_generation_max"]) == (2, 4)
