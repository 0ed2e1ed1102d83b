"""The GECCO agents' re-evaluation table (matpg gecco-agents)."""

from pathlib import Path

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from matpg.cli import app
from matpg.interop.gecco import gecco_table, plot_table, read_log
from tests.helpers import one_line_error

DATA = Path(__file__).resolve().parents[1] / "data" / "gegelati"
HEADER_UR = ("   Gen   NbVert   NbActR  NbTeamR    U_Min    U_Avg    U_Max    R_Min    R_Avg    "
             "R_Max    U_Min    U_Avg    U_Max    R_Min    R_Avg    R_Max  T_mutat   T_eval  "
             "T_valid  T_decim  T_total")
HEADER = ("   Gen   NbVert   NbActR  NbTeamR      Min      Avg      Max      Min      Avg      "
          "Max  T_mutat   T_eval  T_valid  T_decim  T_total")


def _log(path: Path, header: str, rows: list[str]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(["          Train          Valid", header, *rows]) + "\n")
    return path


def test_read_log_takes_the_last_validated_generation(tmp_path):
    ur = _log(tmp_path / "a.std", HEADER_UR, [
        "0 1 1 0 1 2 3 4 5 6 7 8 9 10 11 12 0.1 0.2 0.3 0.4 0.5",
        "1 1 1 0 1 2 3 4 5 6 0.1 0.2 0.3 0.4 0.5",  # no validation block
        "2 1 1 0 1 2 3 4 5 6 70 80 1939.62 100 110 1070.82 0.1 0.2 0.3 0.4 0.5",
        "3 1 1 0 1 2 3 4 5 6 0.1 0.2 0.3 0.4 0.5"])
    assert read_log(ur) == {"generation": 2, "valid_avg": 80.0, "valid_max": 1939.62,
                            "train_max": 3.0}
    plain = _log(tmp_path / "b.std", HEADER, [
        "1999 1000 1000 0 -1581.81 791.26 2795.59 -729.01 1872.10 2760.60 0.59 10.61 25.66 "
        "0.50 23381.78"])
    assert read_log(plain) == {"generation": 1999, "valid_avg": 1872.10, "valid_max": 2760.60,
                               "train_max": 2795.59}


def test_table_ratio():
    episodes = pd.DataFrame({"task": ["hopper"] * 2, "algorithm": ["MAPLE"] * 2, "seed": [0, 0],
                             "episode": [0, 1], "return": [90.0, 110.0], "steps": [10, 20]})
    logged = pd.DataFrame({"task": ["hopper"], "algorithm": ["MAPLE"], "seed": [0],
                           "logged_generation": [1999], "logged_validation_score": [200.0],
                           "logged_training_score": [400.0]})
    row = gecco_table(episodes, logged).iloc[0]
    assert row["matpg_mean_return"] == 100.0 and row["ratio"] == 0.5 and row["episodes"] == 2
    assert row["ratio_training"] == 0.25


def test_command_on_one_agent(tmp_path):
    agents = tmp_path / "agents" / "MATPG" / "inverted_double_pendulum"
    agents.mkdir(parents=True)
    (agents / "out_best.0.dot").write_text((DATA / "matpg_inverted_double_pendulum_0.dot")
                                           .read_text())
    _log(tmp_path / "logs" / "MATPG" / "inverted_double_pendulum" /
         "out.0.p0.inverted_double_pendulum.std", HEADER,
         ["499 1000 667 333 1 2 3 4 5 9360.00 0.5 1.5 10.7 0.1 2074.16"])
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["gecco-agents", str(tmp_path / "agents"), "--logs",
                                      str(tmp_path / "logs"), "--task",
                                      "inverted_double_pendulum", "--episodes", "2", "--out",
                                      str(out)])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "table.csv")
    assert len(table) == 1 and table["logged_validation_score"][0] == 9360.0
    assert table["ratio"][0] == table["matpg_mean_return"][0] / 9360.0
    assert "median ratio" in (out / "README.md").read_text()
    assert len(pd.read_csv(out / "episodes.csv")) == 2


def test_command_errors(tmp_path):
    result = CliRunner().invoke(app, ["gecco-agents", str(tmp_path), "--logs", str(tmp_path),
                                      "--task", "pong"])
    one_line_error(result, "--task")
    result = CliRunner().invoke(app, ["gecco-agents", str(tmp_path / "none"), "--logs",
                                      str(tmp_path)])
    one_line_error(result, "no such folder")


def test_no_logs_is_one_line_and_agents_without_a_log_are_left_out_of_the_figure(tmp_path):
    agents = tmp_path / "agents" / "MATPG" / "inverted_double_pendulum"
    agents.mkdir(parents=True)
    (agents / "out_best.0.dot").write_text((DATA / "matpg_inverted_double_pendulum_0.dot")
                                           .read_text())
    result = CliRunner().invoke(app, ["gecco-agents", str(tmp_path / "agents"), "--task",
                                      "inverted_double_pendulum", "--episodes", "1"])
    one_line_error(result, "no run log of inverted_double_pendulum")
    rows = [{"task": "hopper", "algorithm": "MAPLE", "seed": s, "matpg_mean_return": 10.0 + s,
             "logged_validation_score": float("nan") if s == 0 else 12.0 + s} for s in range(9)]
    fig = plot_table(pd.DataFrame(rows))
    points = fig.axes[0].collections[0].get_offsets()
    assert len(points) == 8 and np.isfinite(points).all()
