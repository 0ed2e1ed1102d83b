"""The command line: training runs, determinism, resume, and one-line errors for mistakes."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from matpg.cli import app
from matpg.evolve.train import TIMING_COLUMNS
from matpg.rng import episode_seeds
from tests.helpers import TINY, one_line_error

ROOT = Path(__file__).resolve().parents[2]




def _train(args):
    result = CliRunner().invoke(app, ["train", *map(str, args), "--no-progress"])
    assert result.exit_code == 0, result.output
    return result


def _metrics(folder):
    df = pd.read_csv(folder / "metrics.csv")
    return df.drop(columns=[c for c in TIMING_COLUMNS if c in df])


def test_two_generation_training_writes_a_run_folder(tiny, tmp_path):
    out = tmp_path / "run"
    _train([tiny, "--out", out])
    df = pd.read_csv(out / "metrics.csv")
    assert df["generation"].tolist() == [0, 1]
    assert {"train_min", "train_mean", "train_max", "valid_main", "n_roots", "n_vertices",
            "eval_seconds", "env_steps", "steps_per_s"} <= set(df.columns)
    assert (df["env_steps"] == 12 * 2 * 40).all()
    # The workers' time in the physics (summed): within their time in the evaluation.
    from matpg.evaluate.processes import default_workers

    physics, limit = df["physics_seconds"], default_workers() * df["eval_seconds"]
    assert ((physics > 0) & (physics <= limit)).all()
    assert (out / "config.yaml").exists() and (out / "champion.npz").exists()
    assert np.load(out / "scores" / "gen_00001.npy").shape == (12, 1)


def test_same_seed_twice_gives_identical_metrics(tiny, tmp_path):
    _train([tiny, "--out", tmp_path / "a"])
    # Two worker processes whatever the cores this test may use (the CLI refuses more
    # workers than cores): the library call takes any count.
    from matpg.config import load_config
    from matpg.evolve.train import train

    train(load_config(tiny), tmp_path / "b", workers=2, progress=False)
    pd.testing.assert_frame_equal(_metrics(tmp_path / "a"), _metrics(tmp_path / "b"))
    _train([tiny, "--out", tmp_path / "c", "--seed", "4"])
    assert not _metrics(tmp_path / "a").equals(_metrics(tmp_path / "c"))


def test_resumed_run_equals_uninterrupted_run(tiny, tmp_path):
    from matpg.config import load_config
    from matpg.evolve.train import train

    cfg = load_config(tiny, {"generations": 4})
    train(cfg, tmp_path / "full", progress=False)
    train(cfg, tmp_path / "part", progress=False, stop_after=2)
    assert len(pd.read_csv(tmp_path / "part" / "metrics.csv")) == 2
    train(cfg, tmp_path / "part", progress=False)
    pd.testing.assert_frame_equal(_metrics(tmp_path / "full"), _metrics(tmp_path / "part"))
    with np.load(tmp_path / "full" / "checkpoint.npz") as a, \
            np.load(tmp_path / "part" / "checkpoint.npz") as b:
        for k in a.files:
            assert np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f"), k


def test_champion_replays_its_validation_score(tiny, tmp_path):
    out = tmp_path / "run"
    _train([tiny, "--out", out, "--set", "generations=1"])
    from matpg.core.champion import load_champion
    from matpg.envs.batch import EnvSpec, MujocoBatchEnv
    from matpg.evaluate.jobs import Jobs
    from matpg.evaluate.rollout import rollout
    from matpg.rng import episode_seeds

    champ = load_champion(out / "champion.npz")
    seeds = episode_seeds(3, "validation", 0, 1, 2)[0]
    env = MujocoBatchEnv(EnvSpec("HalfCheetah-v5", {"ctrl_cost_weight": 0.5}, 40), 2)
    jobs = Jobs(np.full(2, champ.root, np.int32), seeds, np.zeros(2, np.int32),
                np.full(2, -1, np.int32))
    replay = rollout(env, champ.policy, jobs).returns.mean()
    assert replay == pd.read_csv(out / "metrics.csv")["valid_main"].iloc[0]
    result = CliRunner().invoke(app, ["show", str(out / "champion.npz")])
    assert result.exit_code == 0 and "action vertex" in result.output


@pytest.mark.parametrize("patch, key", [
    ("graph: {algorithm: maple, n_roots: 12, colour: red}", "graph.colour"),
    ("graph: {algorithm: maple, n_roots: -5}", "graph.n_roots"),
    ("graph: {algorithm: maple, n_roots: twelve}", "graph.n_roots"),
    ("evaluation: {episodes: 2.5}", "evaluation.episodes"),
    ("selection: {method: roulette}", "selection.method"),
])
def test_bad_config_exits_2_with_one_line(tmp_path, patch, key):
    lines = [ln for ln in TINY.strip().splitlines() if not ln.startswith(patch.split(":")[0])]
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines + [patch]) + "\n")
    result = CliRunner().invoke(app, ["train", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    message = result.output.strip()
    assert len(message.splitlines()) == 1 and key in message
    assert "Traceback" not in message


def test_missing_config_file_and_bad_override(tmp_path, tiny):
    result = CliRunner().invoke(app, ["train", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2 and "no such config file" in result.output
    result = CliRunner().invoke(app, ["train", str(tiny), "--set", "seed"])
    assert result.exit_code == 2 and "dotted.key=value" in result.output


def test_console_script_reports_errors_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("generations: 0\n")
    proc = subprocess.run([sys.executable, "-m", "matpg", "train", str(bad)],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["error: generations: must be >= 1, found 0"]


def test_bench_rejects_an_unknown_environment():
    result = CliRunner().invoke(app, ["bench", "--env", "Nope-v0", "--seconds", "0.1"])
    assert result.exit_code == 2 and "Nope-v0" in result.output


def test_bench_ground_is_checked():
    result = CliRunner().invoke(app, ["bench", "--ground", "planar"])
    assert result.exit_code == 2 and "expected one of reference, merged, plane" in result.output
    result = CliRunner().invoke(app, ["bench", "--env", "HalfCheetah-v5", "--ground", "plane"])
    assert result.exit_code == 2 and "only for the obstacle env" in result.output
    result = CliRunner().invoke(app, ["bench", "--env", "HalfCheetah-v5", "--single-model"])
    assert result.exit_code == 2 and "--single-model: only for the obstacle env" in result.output


OBSTACLE_TINY = """
name: tiny_obstacles
generations: 1
env: {id: Obstacles/HalfCheetahObstacles-v0, obstacles: [0, 1], max_steps: 20}
graph: {algorithm: maple, n_roots: 4}
evaluation: {episodes: 1, sims_per_worker: 8}
validation: {every: 1, episodes: 1}
"""




def test_evaluate_rejects_obstacles_that_do_not_exist(tiny, tmp_path):
    _train([tiny, "--out", tmp_path / "plain", "--set", "generations=1"])
    plain = str(tmp_path / "plain" / "champion.npz")
    one_line_error(CliRunner().invoke(app, ["evaluate", plain, "--obstacles", "0,9"]),
                    "--obstacles", "HalfCheetah-v5 has no obstacles")
    config = tmp_path / "obstacles.yaml"
    config.write_text(OBSTACLE_TINY)
    _train([config, "--out", tmp_path / "obs"])
    champion = str(tmp_path / "obs" / "champion.npz")
    for bad, words in [("0,9", ["no obstacle 9"]), ("-1", ["no obstacle -1"]),
                       ("walls", ["comma-separated indices or names"]), ("", ["indices"])]:
        one_line_error(CliRunner().invoke(app, ["evaluate", champion, "--obstacles", bad]),
                        "--obstacles", *words)
    # An obstacle the champion never trained on joins the model: a valid question.
    result = CliRunner().invoke(app, ["evaluate", champion, "--obstacles", "2",
                                      "--episodes", "1", "--json"])
    assert result.exit_code == 0, result.output
    # Its own obstacles are played in its own model: its validation episode, replayed.
    seed = episode_seeds(0, "validation", 0, 3, 1)[2, 0]  # cases wall, down, mixed
    result = CliRunner().invoke(app, ["evaluate", champion, "--obstacles", "0,1", "--episodes",
                                      "1", "--seed", str(seed), "--json"])
    mixed = pd.read_csv(tmp_path / "obs" / "metrics.csv")["valid_mixed"].iloc[0]
    assert result.exit_code == 0 and json.loads(result.output)["mean"] == mixed


def test_evaluate_names_a_file_that_is_no_champion(tiny, tmp_path):
    _train([tiny, "--out", tmp_path / "run", "--set", "generations=1"])
    for name, words in [("metrics.csv", ["not a readable .npz archive"]),
                        ("checkpoint.npz", ["no 'root' array"]),
                        ("nothing.npz", ["no such champion file"])]:
        one_line_error(CliRunner().invoke(app, ["evaluate", str(tmp_path / "run" / name)]),
                       name, "champion file", *words)


def test_stats_on_a_folder_without_runs_fails_and_writes_nothing(tmp_path):
    (tmp_path / "empty").mkdir()
    for folder, words in [(tmp_path / "empty", ["no run folder"]),
                          (tmp_path / "missing", ["no such run folder"])]:
        out = tmp_path / "report"
        result = CliRunner().invoke(app, ["stats", str(folder), "--out", str(out)])
        one_line_error(result, str(folder), *words)
        assert not out.exists()


def test_unwritable_outputs_are_one_line(tiny, tmp_path):
    _train([tiny, "--out", tmp_path / "run", "--set", "generations=1"])
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    result = CliRunner().invoke(app, ["show", str(tmp_path / "run" / "champion.npz"),
                                      "--dot", str(blocker / "g.dot")])
    one_line_error(result, "cannot use", "g.dot")
    result = CliRunner().invoke(app, ["stats", str(tmp_path / "run"), "--out",
                                      str(blocker / "report")])
    one_line_error(result, "cannot use", "report")


def test_ablate_and_train_check_their_executor_options(tiny, tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(f"name: s\nconfigs: [{tiny}]\nseeds: [0]\nout: {tmp_path / 's'}\n")
    runner = CliRunner()
    for args, words in [
        (["ablate", study, "--executor", "threads"], ["--executor", "processes or ray"]),
        (["ablate", study, "--executor", "processes", "--address", "auto"], ["--address"]),
        (["ablate", study, "--executor", "ray", "--runs-at-once", "0"], ["--runs-at-once"]),
        (["train", tiny, "--executor", "mpi"], ["--executor"]),
    ]:
        one_line_error(runner.invoke(app, [str(a) for a in args]), *words)
    assert not (tmp_path / "s").exists()


def test_the_obstacles_option_takes_the_registrys_indices_only(tmp_path, capsys):
    """``--obstacles`` indices run over the champion's registry (0..4 for the built-in
    obstacles): 5, one past the last, is refused in one line like any unknown index."""
    import typer

    from matpg.cli.common import obstacle_list
    from matpg.config import load_config

    config = tmp_path / "obstacles.yaml"
    config.write_text(OBSTACLE_TINY)
    cfg = load_config(config)
    assert obstacle_list("0, down,4", cfg) == [0, 1, 4]
    with pytest.raises(typer.Exit) as exit_:
        obstacle_list("5", cfg)
    assert exit_.value.exit_code == 2
    assert "error: --obstacles: no obstacle 5 (indices 0..4:" in capsys.readouterr().err
