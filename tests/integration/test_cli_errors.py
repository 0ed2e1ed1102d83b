"""The CLI's one-line errors that no other test reached: each bad input stops the command
with exit code 2 and one line naming what was wrong."""

import pytest

from tests.helpers import one_line_error
from tests.helpers import run_cli as _run


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_a_damaged_champion_exported_for_gegelati_is_one_line(here):
    (here / "bad.npz").write_bytes(b"not a zip file")
    one_line_error(_run("export", "bad.npz", "--format", "gegelati", "--out", "a.dot"),
                   "bad.npz")
    assert not (here / "a.dot").exists()


def test_import_writes_only_a_champion_file(here):
    (here / "agent.dot").write_text("digraph{}")
    one_line_error(_run("import", "agent.dot", "--task", "half_cheetah", "--out", "a.txt"),
                   "--out: a champion file ends in .npz", "a.txt")


def test_config_from_gegelati_names_its_tasks(here):
    (here / "exported_params.json").write_text("{}")
    one_line_error(_run("config", "from-gegelati", "exported_params.json", "--out", "c.yaml",
                        "--task", "walker"), "--task: expected one of", "'walker'")
    assert not (here / "c.yaml").exists()


def test_gecco_agents_names_a_missing_or_empty_folder(here):
    one_line_error(_run("gecco-agents", "none", "--out", "t"), "none: no such folder of agents")
    (here / "agents").mkdir()
    one_line_error(_run("gecco-agents", "agents", "--logs", "nologs", "--out", "t"),
                   "--logs nologs: no such folder")
    (here / "logs").mkdir()
    one_line_error(_run("gecco-agents", "agents", "--logs", "logs", "--out", "t"),
                   "--logs logs: no run log of half_cheetah")


def test_stats_needs_run_folders_or_the_reference(here):
    one_line_error(_run("stats", "--out", "r"), "give run folders, or --reference")
    (here / "empty").mkdir()
    one_line_error(_run("stats", "empty", "--out", "r"),
                   "no run folder (with metrics.csv) in empty")
    assert not (here / "r").exists()


def test_reference_fetch_of_no_registered_file_is_one_line(here):
    one_line_error(_run("reference", "fetch", "--dest", "ref", "--only", "no_such_file",
                        "--base-url", "http://127.0.0.1:9"),
                   "--only 'no_such_file': no file of the registry matches")
