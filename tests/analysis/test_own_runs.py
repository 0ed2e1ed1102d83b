"""matpg's own-run report computes what the reference report computes, fed the same rows.

The published rows go through the own-run path twice: the re-test CSVs (dataOneObstacle,
dataMultiObstacle, dataBodyChanged) as if ``matpg evaluate --out`` had written them, and
the original's per-generation logs (all_data.csv) written as matpg run folders. The own-run
tables must equal the reference report's, and numbers computed here directly from the
published files with numpy and scipy.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats as sps

from matpg.analysis.reference import FIG8A_FINAL_STATS
from matpg.analysis.report import write_run_report
from matpg.analysis.run_stats import difficulty_table, sample_efficiency, single_obstacle_logs
from matpg.analysis.stats import PUBLISHED_DENOMINATORS, t1_label
from matpg.analysis.tables import load_runs, mixed_test_code, read_results_csv
from tests.helpers import REFERENCE, needs_reference

EUROGP = REFERENCE / "eurogp2026"
needs_reference = needs_reference("eurogp2026/all_data.csv")
LABELS = {"Tourn.MAPLE": ("maple", "tournament"), "Tourn.MATPG": ("matpg", "tournament"),
          "Lexi.MAPLE": ("maple", "lexicase"), "Lexi.MATPG": ("matpg", "lexicase")}
CASES = {0: "wall", 1: "down", 4: "maze"}


def test_mixed_test_code():
    assert mixed_test_code([0, 1, 4, 2, 3]) == 1234  # the published encoding
    assert mixed_test_code([0, 1, 4]) == 14
    assert mixed_test_code([4, 2]) == 24
    assert mixed_test_code([3]) == 3
    assert mixed_test_code([0, 1]) == 10  # not 1 (Down)
    assert mixed_test_code([2, 0]) == 20


@pytest.fixture(scope="module")
def reports(tmp_path_factory, reference_report):
    """The reference report and the own-run report of the published re-test rows."""
    root = tmp_path_factory.mktemp("reports")
    files = [EUROGP / f"data{n}.csv" for n in ("OneObstacle", "MultiObstacle", "BodyChanged")]
    write_run_report([], root / "own", retests=files)
    return reference_report[0], root / "own"


@needs_reference
@pytest.mark.parametrize("name", ["fig6_transfer_raw.csv", "fig6_transfer_normalised.csv",
                                  "fig3_body_size.csv"])
def test_published_retests_through_the_own_run_path(reports, name):
    reference, own = reports
    assert (own / name).read_bytes() == (reference / name).read_bytes()


@needs_reference
def test_table1_and_best_agent_through_the_own_run_path(reports):
    reference, own = reports
    ref = pd.read_csv(reference / "table1_mixed.csv")
    mine = pd.read_csv(own / "table1_mixed.csv")
    assert set(mine["obstacleTrain"].astype(str)) == {"1423"} or \
        set(mine["obstacleTrain"].astype(str)) == {"01423"}
    pd.testing.assert_frame_equal(mine.drop(columns="obstacleTrain"), ref)
    best = pd.read_csv(own / "table1_best_agent.csv")
    best = best[best["folder"] == "naive_lexicase_matpg"].set_index("obstacle")
    published = pd.read_csv(reference / "table1_best_agent.csv").set_index("obstacle")
    assert (best["training_seed"] == 1).all()
    np.testing.assert_array_equal(best.loc[published.index, "normalised_score"],
                                  published["normalised_score"])
    # Independently: seed 1's mean Stairs score / 795 (DATA.md 3c: 0.771).
    multi = read_results_csv(EUROGP / "dataMultiObstacle.csv")
    rows = multi[(multi["folder"] == "naive_lexicase_matpg") & (multi["seedTraining"] == 1)
                 & (multi["obstacleTest"] == 3)]
    assert best.loc["Stairs", "normalised_score"] == pytest.approx(rows["score"].mean() / 795.0)


def _all_data_runs(root: Path, group: str = "twoTasks") -> tuple[list[Path], pd.DataFrame]:
    """The original's two-obstacle logs written as matpg run folders (one per seed)."""
    df = read_results_csv(EUROGP / "all_data.csv")
    df = df[(df["Type"] == "Naive") & (df["taskGroup"] == group)]
    obstacles = [0, 1] if group == "twoTasks" else [0, 1, 4]
    mixed = "ValidationScoreObs" + "".join(map(str, sorted(obstacles)))
    dirs = []
    for (folder, seed), part in df.groupby(["folder", "seed"]):
        algorithm, method = LABELS[folder]
        run = root / f"{folder}_s{seed}"
        run.mkdir(parents=True)
        config = {"name": folder, "seed": int(seed), "generations": 2000,
                  "env": {"id": "Obstacles/HalfCheetahObstacles-v0", "obstacles": obstacles},
                  "graph": {"algorithm": algorithm}, "selection": {"method": method}}
        (run / "config.yaml").write_text(yaml.safe_dump(config))
        metrics = {"generation": part["Gen"].to_numpy(),
                   "train_max": part["MaxTrainingScore"].to_numpy(),
                   "env_steps": np.full(len(part), 1000), "eval_seconds": part["T_eval"]}
        for k in obstacles:
            metrics[f"valid_{CASES[k]}"] = part[f"ValidationScoreObs{k}"].to_numpy()
            metrics[f"valid_sections_{CASES[k]}"] = part[f"ValidationSuccessObs{k}"].to_numpy()
        metrics["valid_mixed"] = part[mixed].to_numpy()
        metrics["valid_sections_mixed"] = part[mixed.replace("Score", "Success")].to_numpy()
        pd.DataFrame(metrics).to_csv(run / "metrics.csv", index=False)
        dirs.append(run)
    return dirs, df


@pytest.fixture(scope="module")
def two_tasks(tmp_path_factory):
    root = tmp_path_factory.mktemp("all_data")
    dirs, df = _all_data_runs(root / "runs")
    write_run_report(dirs, root / "report", reference_dir=REFERENCE, curves=False)
    return root / "report", df, dirs


def _finals(df: pd.DataFrame, column: str) -> dict[str, np.ndarray]:
    last = df.sort_values("Gen").groupby(["folder", "seed"]).last().reset_index()
    return {f: last.loc[last["folder"] == f, column].to_numpy() for f in LABELS}


@needs_reference
def test_welch_table_from_the_original_logs(two_tasks):
    report, df, _ = two_tasks
    welch = pd.read_csv(report / "welch.csv").set_index("other")
    finals = _finals(df, "ValidationScoreObs01")
    a = finals["Lexi.MATPG"]
    for folder, label in [("Tourn.MAPLE", "Tourn. MAPLE"), ("Tourn.MATPG", "Tourn. MATPG"),
                          ("Lexi.MAPLE", "Lexi. MAPLE")]:
        b = finals[folder]
        t, p = sps.ttest_ind(a, b, equal_var=False)
        d = (a.mean() - b.mean()) / np.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2)
        row = welch.loc[label]
        assert row["t"] == pytest.approx(t, rel=1e-12)
        assert row["p"] == pytest.approx(p, rel=1e-10)
        assert row["d"] == pytest.approx(d, rel=1e-12)
        # The Fig. 8a two-obstacle means and sds read from the figure (DATA.md 3d).
        mean, sd, n = FIG8A_FINAL_STATS[2][label]
        assert (round(row["mean"], 1), round(row["sd"], 1), row["n"]) == (mean, sd, n)
    mean, sd, _ = FIG8A_FINAL_STATS[2]["Lexi. MATPG"]
    assert round(welch["mean_ref"].iloc[0], 1) == mean and round(welch["sd_ref"].iloc[0], 1) == sd


def test_t1_labels_put_the_algorithm_and_what_it_observes_before_the_selection():
    assert t1_label("Tourn. MAPLE") == "MAPLE Tourn."
    assert t1_label("Lexi. MATPG (structure)") == "MATPG (structure) Lexi."
    assert t1_label("Lexi. ep. MATPG") == "MATPG Lexi. ep."
    assert t1_label("SAC") == "SAC"


@needs_reference
def test_table1_first_half_and_original_comparison_from_the_original_logs(two_tasks):
    report, df, _ = two_tasks
    t1 = pd.read_csv(report / "table1_population.csv").set_index("configuration")
    for k, name, column in [(0, "Wall", "ValidationScoreObs0"), (1, "Down", "ValidationScoreObs1")]:
        finals = _finals(df, column)
        for folder, label in [("Lexi.MATPG", "Lexi. MATPG"), ("Tourn.MAPLE", "Tourn. MAPLE")]:
            v = finals[folder] / PUBLISHED_DENOMINATORS[k]
            assert t1.loc[label, f"{name}_mean"] == pytest.approx(v.mean(), rel=1e-12)
            assert t1.loc[label, f"{name}_sd"] == pytest.approx(v.std(ddof=1), rel=1e-12)
            assert t1.loc[label, f"{name}_n"] == 10
    comparison = pd.read_csv(report / "original_comparison.csv")
    assert len(comparison) == 4 * 41 * 3 and comparison["inside"].all()
    np.testing.assert_allclose(comparison["matpg_mean"], comparison["original_mean"],
                               rtol=1e-12)


@needs_reference
def test_difficulty_auc_of_runs_equals_the_recipe_on_the_logs(tmp_path):
    """Tournament MAPLE's Wall and Down validation curves of the two-obstacle logs, written as
    single-obstacle runs: the own-run AUC and D equal numpy's on the logs."""
    dirs, df = _all_data_runs(tmp_path / "runs")
    single = []
    for run in dirs:
        if not run.name.startswith("Tourn.MAPLE"):
            continue
        metrics = pd.read_csv(run / "metrics.csv")
        config = yaml.safe_load((run / "config.yaml").read_text())
        for k in (0, 1):
            folder = tmp_path / "single" / f"{run.name}_{k}"
            folder.mkdir(parents=True)
            cfg = {**config, "env": {**config["env"], "obstacles": [k]}}
            (folder / "config.yaml").write_text(yaml.safe_dump(cfg))
            keep = ["generation", "train_max", "env_steps", f"valid_{CASES[k]}",
                    f"valid_sections_{CASES[k]}"]
            metrics[keep].to_csv(folder / "metrics.csv", index=False)
            single.append(folder)
    runs = load_runs(single)
    table = difficulty_table(single_obstacle_logs(runs))
    logs = df[df["folder"] == "Tourn.MAPLE"]
    for k in (0, 1):
        curves = logs.pivot(index="seed", columns="Gen", values=f"ValidationScoreObs{k}")
        mu, sd = curves.mean().to_numpy(), curves.std(ddof=1).to_numpy()
        assert table.loc[k, "auc"] == pytest.approx(((mu - sd) / mu[-1]).sum(), rel=1e-12)
        assert table.loc[k, "D"] == pytest.approx(mu[-1], rel=1e-12)
        assert table.loc[k, "n_seeds"] == 10 and table.loc[k, "n_points"] == 41
    assert table["coefficient"].max() == 1.0
    # The report uses these D in place of the published ones (three seeds: quicker).
    out = tmp_path / "report"
    few = [run for run in single if run.name.split("_s")[1].split("_")[0] in "012"]
    write_run_report(few, out, curves=False)
    d = pd.read_csv(out / "denominators.csv").set_index("obstacle")
    assert d.loc[0, "source"] == "matpg" and d.loc[2, "source"] == "published"
    few_table = difficulty_table(single_obstacle_logs(load_runs(few)))
    assert d.loc[0, "D"] == few_table.loc[0, "D"] and few_table.loc[0, "n_seeds"] == 3
    assert (out / "fig5_single_obstacle.png").is_file()
    assert "Ranking, easiest first" in (out / "report.md").read_text()


def test_difficulty_table_hand_case_and_unfinished_runs():
    log = pd.DataFrame({"run": ["a"] * 3 + ["b"] * 3 + ["c"] * 2,
                        "Gen": [0, 5, 9, 0, 5, 9, 0, 5],
                        "ValidationScoreObs2": [1.0, 2.0, 4.0, 3.0, 4.0, 6.0, 2.0, 3.0]})
    table = difficulty_table({2: log})
    # Run c stopped at generation 5: the generations every run logged are 0 and 5.
    mu = np.array([2.0, 3.0])
    sd = np.array([1.0, 1.0])
    assert table.loc[2, "auc"] == pytest.approx(((mu - sd) / mu[-1]).sum())
    assert table.loc[2, "last_generation"] == 5 and table.loc[2, "D"] == 3.0


def test_sample_efficiency_hand_case():
    rows = []
    for conf, run, steps, scores in [("SAC", "s0", 10, [1.0, 2.0]), ("SAC", "s1", 30, [3.0, 4.0]),
                                     ("Tourn. MAPLE", "m0", 1000, [5.0, 8.0])]:
        for g in range(2):
            rows.append({"run": run, "configuration": conf, "n_obstacles": 1, "obstacles": "1",
                         "generation": g, "env_steps": steps, "eval_seconds": 2.0,
                         "valid_seconds": 1.0, "valid_down": scores[g]})
    table = sample_efficiency(pd.DataFrame(rows), {1: 2.0})
    sac = table[table["configuration"] == "SAC"].set_index("generation")
    assert sac.loc[1, "env_steps"] == 40.0 and sac.loc[1, "seconds"] == 6.0
    assert sac.loc[1, "mean"] == 1.5 and sac.loc[1, "sd"] == pytest.approx(np.std([1, 2], ddof=1))
    maple = table[table["configuration"] == "Tourn. MAPLE"].set_index("generation")
    assert maple.loc[0, "mean"] == 2.5 and maple.loc[1, "env_steps"] == 2000.0


def test_sample_efficiency_counts_no_seconds_for_an_unvalidated_generation():
    """``valid_seconds`` is empty where a generation was not validated: it adds 0 s there."""
    rows = [{"run": "m0", "configuration": "Tourn. MAPLE", "n_obstacles": 1, "obstacles": "1",
             "generation": g, "env_steps": 10, "eval_seconds": 2.0,
             "valid_seconds": np.nan if g == 1 else 1.0,
             "valid_down": np.nan if g == 1 else 4.0} for g in range(3)]
    table = sample_efficiency(pd.DataFrame(rows), {1: 2.0}).set_index("generation")
    assert list(table.index) == [0, 2]
    assert table.loc[0, "seconds"] == 3.0 and table.loc[2, "seconds"] == 8.0
