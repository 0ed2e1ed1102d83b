"""Gegelati parameter files as matpg configs (matpg config from-gegelati)."""


import pytest
import yaml
from typer.testing import CliRunner

from matpg.cli import app
from matpg.config import load_config
from matpg.interop.gegelati_params import config_from_params, read_params, strip_json_comments
from tests.helpers import NO_REFERENCE, one_line_error
from tests.helpers import REFERENCE as REFERENCE_DIR

REFERENCE = REFERENCE_DIR / "gecco2025"
MAPLE = REFERENCE / "exported_params.half_cheetah.MAPLE.json"
MATPG = REFERENCE / "exported_params.half_cheetah.MATPG.json"

SAMPLE = """{
    // a comment with "quotes" : 1,
    "activationFunction" : "tanh", /* "nbThreads" : 0,*/
    "archivingProbability" : 0.0005,
    "mutation" : { "prog" : { "pAdd" : 0.9, "maxConstValue" : 1.0 },
                   "tpg" : { "ratioTeamsOverActions" : 0.333, "nbRoots" : 1500,
                             "probaContextOverActionProgram" : 0.1,
                             "teamAccessAllActions" : false } },
    "nbRegisters" : 13,
    "ratioDeletedRoots" : 0.95,
    "url" : "http://example.org//x",
    "useTournamentSelection" : true
}"""


def test_comments_are_removed_but_not_inside_strings():
    assert "http://example.org//x" in strip_json_comments(SAMPLE)
    assert "quotes" not in strip_json_comments(SAMPLE)


def test_mapping_and_keys_without_counterpart(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(SAMPLE)
    data, left_out = config_from_params(read_params(path), "hopper")
    assert data["program"] == {"p_add": 0.9, "constant_high": 1.0}
    assert data["graph"] == {"algorithm": "matpg", "team_ratio": 0.333, "n_roots": 1500,
                             "p_clone_action_vertex": 0.9}
    assert data["selection"] == {"survivor_fraction": 0.05, "method": "tournament"}
    assert data["env"] == {"id": "matpg.envs.gegelati_app:GegelatiApp/Hopper-v0",
                           "kwargs": {"capsule_inertia": "mujoco210"}}
    keys = sorted(line.split(" ")[0] for line in left_out)
    assert keys == ["archivingProbability", "nbRegisters", "url"]
    assert all(len(line.splitlines()) == 1 for line in left_out)


@pytest.mark.skipif(not MAPLE.is_file(), reason=NO_REFERENCE)
@pytest.mark.parametrize("path,algorithm", [(MAPLE, "maple"), (MATPG, "matpg")])
def test_published_parameters_make_a_config(tmp_path, path, algorithm):
    out = tmp_path / "config.yaml"
    result = CliRunner().invoke(app, ["config", "from-gegelati", str(path), "--out", str(out),
                                      "--task", "half_cheetah"])
    assert result.exit_code == 0, result.output
    cfg = load_config(out)
    assert cfg.graph.algorithm == algorithm and cfg.generations == 2000
    assert cfg.graph.n_roots == 1000  # the GECCO MATPG runs: 1000 roots, ratio 0.333
    assert cfg.graph.resolved_team_ratio == (0.0 if algorithm == "maple" else 0.333)
    assert cfg.selection.survivor_fraction == 0.05 and cfg.selection.tournament_size == 3
    assert cfg.evaluation.episodes == 3 and cfg.evaluation.max_evaluations == 20
    assert cfg.validation.episodes == 20 and cfg.validation.every == 50
    assert cfg.program.max_lines == 10000 and cfg.program.init_max_lines == 100
    assert cfg.env.id.endswith("GegelatiApp/HalfCheetah-v0")
    lines = [line for line in result.output.splitlines() if line.startswith("left out:")]
    assert {line.split(": ")[2].split(" =")[0] for line in lines} == \
        {"archivingProbability", "nbProgramConstant"}
    assert yaml.safe_load(out.read_text())["graph"]["archive_size"] == 50


@pytest.mark.skipif(not MAPLE.is_file(), reason=NO_REFERENCE)
def test_strict_fails_with_one_line_per_key(tmp_path):
    out = tmp_path / "config.yaml"
    result = CliRunner().invoke(app, ["config", "from-gegelati", str(MAPLE), "--out", str(out),
                                      "--strict"])
    assert result.exit_code == 2 and not out.exists()
    assert len(result.output.strip().splitlines()) == 2
    assert all(line.startswith("error: ") for line in result.output.strip().splitlines())


def test_not_a_parameter_file(tmp_path):
    path = tmp_path / "p.json"
    path.write_text("[1, 2")
    result = CliRunner().invoke(app, ["config", "from-gegelati", str(path), "--out",
                                      str(tmp_path / "c.yaml")])
    one_line_error(result, "not a Gegelati parameter file")
