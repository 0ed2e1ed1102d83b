"""matpg sac: a few hundred steps of stable-baselines3's SAC into a matpg run folder (skipped
without the sac extra), read by matpg stats as one more configuration."""

import sys

import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from matpg.analysis.tables import load_runs
from matpg.cli import app

TINY_SAC = """
name: tiny_sac
seed: 2
generations: 3
steps_per_generation: 60
env: {id: Obstacles/HalfCheetahObstacles-v0, obstacles: [1], max_steps: 25}
sac: {learning_starts: 140, batch_size: 16, net_arch: [16], buffer_size: 1000}
validation: {every: 2, episodes: 2}
"""


@pytest.fixture(scope="module")
def sac_run(tmp_path_factory):
    pytest.importorskip("stable_baselines3")
    root = tmp_path_factory.mktemp("sac")
    config = root / "tiny_sac.yaml"
    config.write_text(TINY_SAC)
    out = root / "tiny_sac_s2"
    result = CliRunner().invoke(app, ["sac", str(config), "--out", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    return config, out


def test_sac_writes_a_run_folder(sac_run):
    from stable_baselines3 import SAC

    config, out = sac_run
    metrics = pd.read_csv(out / "metrics.csv")
    assert metrics["generation"].tolist() == [0, 1, 2]
    assert (metrics["env_steps"] == 60).all()
    # 25-step episodes (if none falls before), 180 steps: 7 ended; 40 gradient steps.
    assert metrics["n_episodes"].sum() == 180 // 25
    assert metrics["valid_down"].notna().tolist() == [True, False, True]
    assert metrics["valid_sections_down"].notna().tolist() == [True, False, True]
    assert {"train_min", "train_mean", "train_max", "eval_seconds", "valid_seconds"} <= set(metrics)
    assert yaml.safe_load((out / "config.yaml").read_text())["sac"]["net_arch"] == [16]
    model = SAC.load(out / "sac_model.zip", device="cpu")
    assert model.num_timesteps == 180 and model._n_updates == 40
    runs = load_runs([out])
    assert set(runs["configuration"]) == {"SAC"} and set(runs["obstacles"]) == {"1"}


def test_finished_sac_run_is_kept_and_another_config_refused(sac_run, tmp_path):
    config, out = sac_run
    before = (out / "metrics.csv").read_bytes()
    result = CliRunner().invoke(app, ["sac", str(config), "--out", str(out), "--no-progress"])
    assert result.exit_code == 0 and (out / "metrics.csv").read_bytes() == before
    result = CliRunner().invoke(app, ["sac", str(config), "--out", str(out), "--seed", "5"])
    assert result.exit_code == 2
    assert "another configuration (seed: 2 there, 5 here)" in result.output


def test_stats_draws_sac_next_to_maple(sac_run, tmp_path):
    _, out = sac_run
    maple = tmp_path / "maple_s0"
    maple.mkdir()
    (maple / "config.yaml").write_text(yaml.safe_dump({
        "name": "m", "seed": 0, "env": {"id": "Obstacles/HalfCheetahObstacles-v0",
                                        "obstacles": [1]},
        "graph": {"algorithm": "maple"}, "selection": {"method": "tournament"}}))
    pd.DataFrame({"generation": [0, 1, 2], "train_max": [1.0, 2.0, 3.0],
                  "env_steps": [1000, 1000, 1000], "eval_seconds": [1.0, 1.0, 1.0],
                  "valid_down": [10.0, np.nan, 40.0],
                  "valid_sections_down": [0, np.nan, 1]}).to_csv(maple / "metrics.csv",
                                                                  index=False)
    report = tmp_path / "report"
    result = CliRunner().invoke(app, ["stats", str(out), str(maple), "--out", str(report)])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(report / "fig7_sac.csv")
    assert set(table["configuration"]) == {"SAC", "Tourn. MAPLE"}
    # D of Down is MAPLE's own final mean (40), so MAPLE ends at 1.
    maple_rows = table[table["configuration"] == "Tourn. MAPLE"]
    assert maple_rows["mean"].tolist() == [0.25, 1.0]
    assert maple_rows["env_steps"].tolist() == [1000, 3000]
    sac = table[table["configuration"] == "SAC"]
    assert sac["env_steps"].tolist() == [60, 180]
    assert (report / "fig7_sac.png").is_file()
    assert "SAC next to MAPLE" in (report / "report.md").read_text()


def test_missing_extra_is_one_line(tmp_path, monkeypatch):
    config = tmp_path / "tiny_sac.yaml"
    config.write_text(TINY_SAC)
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails
    result = CliRunner().invoke(app, ["sac", str(config), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        "error: matpg sac needs stable-baselines3 and PyTorch (stable_baselines3 is missing): "
        "pip install 'matpg[sac]'"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY_SAC.replace("batch_size: 16", "batch_size: 0"))
    result = CliRunner().invoke(app, ["sac", str(bad)])
    assert result.exit_code == 2 and "sac.batch_size" in result.output
