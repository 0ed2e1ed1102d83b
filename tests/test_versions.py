"""The versions that ran a run: recorded in versions.csv, a resume under another physics
refused with one line naming both, or recorded at the generation where it happened."""

from importlib import metadata

import pandas as pd
from typer.testing import CliRunner

from matpg import versions
from matpg.cli import app
from tests.helpers import one_line_error


def _train(*args):
    return CliRunner().invoke(app, ["train", *map(str, args), "--no-progress"])


def _set_mujoco(run, version: str) -> None:
    """Pretend the run's recorded stretches ran under MuJoCo ``version``."""
    table = pd.read_csv(run / versions.FILE, dtype=str, keep_default_na=False)
    table["mujoco"] = version
    table.to_csv(run / versions.FILE, index=False)


def test_a_run_records_the_versions_that_ran_it(tiny, tmp_path, monkeypatch):
    # matpg's commit is read from git, which a commit made meanwhile would change.
    monkeypatch.setattr(versions, "matpg_revision", lambda: "abc123")
    run = tmp_path / "run"
    assert _train(tiny, "--out", run, "--generations", "1").exit_code == 0
    table = pd.read_csv(run / versions.FILE, dtype=str, keep_default_na=False)
    assert list(table.columns) == list(versions.COLUMNS)
    assert len(table) == 1 and table["from_generation"].iloc[0] == "0"
    for lib in ("mujoco", "numpy", "numba", "gymnasium"):
        assert table[lib].iloc[0] == metadata.version(lib)
    assert table["matpg"].iloc[0]  # a commit, or the package's version
    # Extended under the same versions: nothing new to record.
    assert _train(tiny, "--out", run, "--generations", "2").exit_code == 0
    assert len(pd.read_csv(run / versions.FILE)) == 1


def test_a_resume_under_another_mujoco_is_refused_unless_allowed(tiny, tmp_path):
    run = tmp_path / "run"
    assert _train(tiny, "--out", run, "--generations", "1").exit_code == 0
    _set_mujoco(run, "3.0.0")
    before = (run / "checkpoint.npz").read_bytes()
    one_line_error(_train(tiny, "--out", run, "--generations", "2"),
                   "mujoco 3.0.0", f"mujoco {metadata.version('mujoco')}",
                   "--allow-version-change")
    assert (run / "checkpoint.npz").read_bytes() == before  # nothing was run
    assert len(pd.read_csv(run / "metrics.csv")) == 1
    ok = _train(tiny, "--out", run, "--generations", "2", "--allow-version-change")
    assert ok.exit_code == 0, ok.output
    table = pd.read_csv(run / versions.FILE, dtype=str, keep_default_na=False)
    assert list(table["from_generation"]) == ["0", "1"]  # the change, where it happened
    assert list(table["mujoco"]) == ["3.0.0", metadata.version("mujoco")]


def test_record_keeps_stretches_before_the_resume_and_ignores_matpg_alone(tmp_path):
    now = versions.current()
    versions.record(tmp_path, 0, now=now)
    versions.record(tmp_path, 5, now={**now, "matpg": "abc"})  # new code: recorded, allowed
    assert [r["from_generation"] for r in versions.read(tmp_path)] == ["0", "5"]
    # Resumed from generation 3 (a later stretch was lost with its checkpoint): only the
    # stretches before it stand.
    versions.record(tmp_path, 3, now=now)
    assert [r["from_generation"] for r in versions.read(tmp_path)] == ["0"]
    assert versions.changes(now, {**now, "numpy": "0.1"}) == [
        ("numpy", now["numpy"], "0.1")]
