"""The paper's studies at smoke scale, from nothing to their tables and figures, through the
commands the Makefile's fig3 fig5 fig6 fig7 table1 table2 targets run (slow: minutes)."""

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
STUDIES = ROOT / "experiments" / "ablations"


def _matpg(cwd: Path, *args) -> str:
    proc = subprocess.run([sys.executable, "-m", "matpg", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


@pytest.mark.slow
def test_smoke_studies_end_to_end(tmp_path):
    single = tmp_path / "results/smoke_single_obstacle"
    plain = tmp_path / "results/smoke_plain_maple"
    figs = tmp_path / "figures"
    _matpg(tmp_path, "ablate", STUDIES / "smoke_single_obstacle.yaml", "--no-progress")
    _matpg(tmp_path, "ablate", STUDIES / "smoke_plain_maple.yaml", "--no-progress")
    _matpg(tmp_path, "ablate", STUDIES / "smoke_grid.yaml", "--only", "5obs", "--no-progress")
    assert len(list(single.glob("*/champion.npz"))) == 10
    # Fig. 3
    _matpg(tmp_path, "evaluate", plain, "--body", "all", "--episodes", 2, "--out",
           tmp_path / "body.csv")
    _matpg(tmp_path, "stats", tmp_path / "body.csv", "--out", figs / "fig3")
    ratios = pd.read_csv(figs / "fig3" / "fig3_body_size.csv", index_col=0)
    assert len(ratios) == 9 and ratios.loc["classic", "ratio"] == 1.0
    assert ratios["n"].eq(4).all()  # 2 seeds x 2 episodes
    # Fig. 5 and 6
    _matpg(tmp_path, "evaluate", single, plain, "--tests", "0,1,2,3,4", "--episodes", 2,
           "--out", tmp_path / "one.csv")
    _matpg(tmp_path, "stats", single, tmp_path / "one.csv", "--out", figs / "fig6")
    difficulty = pd.read_csv(figs / "fig6" / "fig5_difficulty.csv", index_col=0)
    assert sorted(difficulty.index) == [0, 1, 2, 3, 4] and difficulty["n_seeds"].eq(2).all()
    raw = pd.read_csv(figs / "fig6" / "fig6_transfer_raw.csv", index_col=0)
    assert list(raw.columns) == ["Wall", "Down", "Jump", "Stairs", "Maze", "None"]
    assert (figs / "fig6" / "fig5_single_obstacle.png").is_file()
    assert (figs / "fig6" / "fig6_transfer.png").is_file()
    # Table 1 and 2
    grid = sorted((tmp_path / "results/smoke_grid").glob("*_5obs_s*"))
    assert len(grid) == 8
    _matpg(tmp_path, "evaluate", *grid, "--tests", "0,1,2,3,4,01234", "--episodes", 2,
           "--out", tmp_path / "multi.csv")
    _matpg(tmp_path, "stats", single, *grid, tmp_path / "multi.csv", "--out", figs / "table1")
    mixed = pd.read_csv(figs / "table1" / "table1_mixed.csv")
    assert mixed["Algo Sel."].tolist() == ["MAPLE Tourn.", "MATPG Tourn.", "MAPLE Lexi.",
                                           "MATPG Lexi."]
    assert mixed["Wall_n"].eq(4).all()
    population = pd.read_csv(figs / "table1" / "table1_population.csv")
    assert population["n_seeds"].eq(2).all() and len(population) == 4
    welch = pd.read_csv(figs / "table1" / "welch.csv")
    assert welch["other"].tolist() == ["Tourn. MAPLE", "Tourn. MATPG", "Lexi. MAPLE"]
    denominators = pd.read_csv(figs / "table1" / "denominators.csv")
    assert denominators["source"].eq("matpg").all()
    # Fig. 7 (with the sac extra)
    if pytest.importorskip("stable_baselines3"):
        for seed in (0, 1):
            _matpg(tmp_path, "sac", ROOT / "experiments/sac/smoke_sac.yaml", "--seed", seed,
                   "--out", tmp_path / f"results/smoke_sac/s{seed}", "--no-progress")
        _matpg(tmp_path, "stats", single, tmp_path / "results/smoke_sac", "--out", figs / "fig7")
        table = pd.read_csv(figs / "fig7" / "fig7_sac.csv")
        assert set(table["configuration"]) == {"SAC", "Tourn. MAPLE"}
        assert set(table["obstacle"]) == {0}
