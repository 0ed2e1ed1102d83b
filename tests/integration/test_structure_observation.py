"""Agents that observe the obstacle's structure (``env.kwargs.observation: structure``, issue
36 part 2): a tiny run trains, and every command that reads its champion follows the layout
it was trained with; a bad value is one line."""

import json
import re

import numpy as np
import pandas as pd
import pytest

from obstacles.structure import FEATURES
from tests.helpers import cli_ok as _ok
from tests.helpers import one_line_error
from tests.helpers import run_cli as _run

CONFIG = """
name: tiny_structure
generations: 2
env: {id: Obstacles/HalfCheetahObstacles-v0, obstacles: [wall, down], max_steps: 20,
      kwargs: {ctrl_cost_weight: 0.0, observation: structure}}
graph: {algorithm: matpg, n_roots: 6}
selection: {method: lexicase}
evaluation: {episodes: 1, sims_per_worker: 8}
validation: {every: 1, episodes: 1}
"""
GENERIC = re.compile(r"\bo\d+\b")  # Names.generic's inputs




@pytest.fixture(scope="module")
def structure_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("structure")
    (folder / "config.yaml").write_text(CONFIG)
    _ok("train", folder / "config.yaml", "--out", folder / "run", "--no-progress")
    return folder


def test_a_structure_run_trains_on_22_observations(structure_run):
    from matpg.core.champion import load_champion

    run = structure_run / "run"
    assert pd.read_csv(run / "metrics.csv")["generation"].max() == 1
    champ = load_champion(run / "champion.npz")
    assert champ.config.env.observation == "structure"
    assert champ.population.pp.n_obs == champ.policy.n_obs == 22


def test_its_champion_in_every_command(structure_run, tmp_path):
    run = structure_run / "run"
    champion = run / "champion.npz"
    shown = _ok("show", champion, "--usage", "2").output
    assert not GENERIC.search(shown), shown
    usage = shown.split("which action vertex acts")[1]
    assert re.search(r"^\s+[01]\s", usage, re.M), usage  # keyed by the section's obstacle
    _ok("export", champion, "--out", tmp_path / "agent.py")
    agent = (tmp_path / "agent.py").read_text()
    inputs = re.search(r"^INPUTS = (\(.*\))$", agent, re.M).group(1)
    assert "'obstacle_id'" not in inputs and "'obstacle_distance'" in inputs
    assert all(f"'{name}'" in inputs for name in FEATURES)
    trace = tmp_path / "trace.csv"
    _ok("show", champion, "--trace", trace, "--obstacles", "down")
    table = pd.read_csv(trace)
    assert set(table["obstacle"]) == {1} and (table["distance"] > 3).all()
    result = _ok("evaluate", run, "--tests", "0,1,mixed,plain", "--episodes", "1", "--json")
    rows = json.loads(result.output.splitlines()[0])
    assert sorted(str(r["obstacleTest"]) for r in rows) == ["-", "0", "1", "10"]
    # Its obstacles re-tested on one it never trained on, and its runs told apart in stats
    # and in the re-tests' T1 rows.
    _ok("evaluate", champion, "--obstacles", "maze", "--episodes", "1",
        "--out", tmp_path / "maze.csv")
    assert set(pd.read_csv(tmp_path / "maze.csv")["folder"]) == {
        "naive_lexicase_matpg_structure"}
    from matpg.analysis.tables import load_runs

    assert set(load_runs([run])["configuration"]) == {"Lexi. MATPG (structure)"}


def test_formulas_name_the_new_inputs():
    from matpg.core.population import GraphParams, Population
    from matpg.core.program import ProgramParams
    from matpg.interpret.export import to_text
    from matpg.interpret.formulas import Names

    pop = Population(ProgramParams(n_obs=22, init_max_lines=30),
                     GraphParams(n_actions=6, n_roots=30, team_ratio=0.25))
    pop.initialise(np.random.default_rng(5))
    names = Names.for_env("Obstacles/HalfCheetahObstacles-v0", 22, 6, "structure")
    text = "\n".join(to_text(pop, int(r), names) for r in pop.roots())
    assert all(name in text for name in FEATURES) and "obstacle_distance" in text
    assert not GENERIC.search(text) and "obstacle_id" not in text


@pytest.mark.parametrize("value", ["foo", "[index]"])
def test_a_bad_observation_is_one_line(tmp_path, value):
    (tmp_path / "config.yaml").write_text(CONFIG)
    one_line_error(_run("train", tmp_path / "config.yaml", "--out", tmp_path / "run", "--set",
                        f"env.kwargs.observation={value}"),
                   "env.kwargs.observation", "must be one of index, structure, both")
    assert not (tmp_path / "run").exists()
    study = tmp_path / "study.yaml"
    study.write_text(f"name: s\nconfigs: [{tmp_path / 'config.yaml'}]\nseeds: [0]\n"
                     f"set: {{env.kwargs.observation: {value}}}\nout: {tmp_path / 's'}\n")
    one_line_error(_run("ablate", study, "--dry-run"), "env.kwargs.observation")


def test_the_benchmark_loops_refuse_another_layout():
    """``matpg bench``'s floor loops write the default observation: another layout is
    refused rather than measured with the wrong observation."""
    from matpg.bench.loops import bench_env

    with pytest.raises(ValueError, match="default observation"):
        bench_env("Obstacles/HalfCheetahObstacles-v0", 10, {"observation": "structure"})
