"""Rules of the re-test report (``matpg.evaluate.retest`` and ``matpg evaluate``) that
``test_retest_rules`` does not state: the columns themselves, each identity column of a
champion, each row's values and types, which environments count sections, and what the
command prints and writes. The playing is replaced by a recorder whose episode ``seed`` of
task ``t`` returns ``1000 * seed + t``, lasts ``seed + 1`` steps and passes ``t + 1``
sections, so every expected value below is computed by hand."""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from matpg.cli import app
from matpg.config import config_from_dict, load_config
from matpg.core.champion import save_champion
from matpg.core.population import Population, build_params
from matpg.evaluate import retest as retest_module
from matpg.evaluate.jobs import Results
from matpg.evaluate.retest import (
    COLUMNS,
    MIXED,
    PLAIN,
    SectionCounter,
    champion_identity,
    parse_tests,
    retest,
)
from tests.helpers import TINY

ROOT = Path(__file__).resolve().parents[2]
OBSTACLES = ROOT / "experiments" / "obstacles"
VARIANTS = ["classic", "torso,big", "torso,small", "thigh,big", "thigh,small", "shin,big",
            "shin,small", "foot,big", "foot,small"]


# --------------------------------------------------------------------------- constants
def test_columns_are_the_published_files_then_matpgs_own():
    """COLUMNS: dataMultiObstacle.csv's columns (with obstacleTrain and bodyChanged) in
    their order, then bodyScale, steps, run and generation."""
    assert COLUMNS == ["environment", "tasksTrained", "folder", "obstacleTrain",
                       "obstacleTest", "seedTraining", "seedTesting", "score", "success",
                       "bodyChanged", "bodyScale", "steps", "run", "generation"]


def test_the_named_tests_are_plain_and_mixed():
    """--tests names: ``plain`` and ``mixed``, exactly as the help text spells them."""
    assert (PLAIN, MIXED) == ("plain", "mixed")
    assert parse_tests("plain,mixed") == ["plain", "mixed"]
    assert parse_tests("mixed,plain") == ["mixed", "plain"]


def test_parse_tests_strips_tokens_and_names_the_bad_one():
    """Tokens are stripped; digits up to 9 parse (checked when played); a bad token is
    named, quoted, in the error."""
    assert parse_tests(" 3 ,\t12 ,9") == [(3,), (1, 2), (9,)]
    assert parse_tests("007") == [(0, 7)]
    assert parse_tests("21,4102") == [(2, 1), (4, 1, 0, 2)]  # digits in the order given
    with pytest.raises(ValueError, match=r"^--tests: .*found 'wal'$"):
        parse_tests("0,wal")
    with pytest.raises(ValueError, match="found '-1'"):
        parse_tests("-1")


# ------------------------------------------------------------------- champion_identity
def _cfg(obstacles=(0, 1), method="tournament", cases="obstacles", algorithm="maple",
         observation="index", env_id="Obstacles/HalfCheetahObstacles-v0", seed=3):
    env = SimpleNamespace(obstacles=list(obstacles), observation=observation, id=env_id)
    return SimpleNamespace(env=env, selection=SimpleNamespace(method=method, cases=cases),
                           graph=SimpleNamespace(algorithm=algorithm), seed=seed)


@pytest.mark.parametrize("n,group", [(0, "none"), (1, "oneTask"), (2, "twoTasks"),
                                     (3, "threeTasks"), (4, "fourTasks"), (5, "fiveTasks"),
                                     (6, "6Tasks")])
def test_tasks_trained_counts_the_trained_obstacles(n, group):
    """tasksTrained: none, oneTask .. fiveTasks by the number of trained obstacles (more:
    ``<n>Tasks``)."""
    ident = champion_identity(_cfg(obstacles=range(n)), Path("r/champion.npz"), 0)
    assert ident["tasksTrained"] == group
    assert ident["obstacleTrain"] == ("none" if n == 0 else "012345"[:n])


@pytest.mark.parametrize("method,cases,algorithm,observation,folder", [
    ("tournament", "obstacles", "maple", "index", "naive_tournament_maple"),
    ("tournament", "episodes", "matpg", "index", "naive_tournament_matpg"),
    ("lexicase", "obstacles", "maple", "index", "naive_lexicase_maple"),
    ("lexicase", "episodes", "maple", "index", "naive_lexicase_maple_episodes"),
    ("tournament", "obstacles", "matpg", "none", "naive_tournament_matpg_none"),
    ("lexicase", "episodes", "matpg", "structure", "naive_lexicase_matpg_episodes_structure"),
])
def test_folder_names_selection_algorithm_then_the_suffixes(method, cases, algorithm,
                                                            observation, folder):
    """folder: naive_<selection>_<algorithm>, ``_episodes`` only for lexicase on episode
    cases, then ``_<observation>`` for any observation but ``index``."""
    cfg = _cfg(method=method, cases=cases, algorithm=algorithm, observation=observation)
    assert champion_identity(cfg, Path("r/champion.npz"), 0)["folder"] == folder


@pytest.mark.parametrize("env_id,environment", [
    ("Obstacles/HalfCheetahObstacles-v0", "half_cheetah"),
    ("HalfCheetah-v5", "half_cheetah"),
    ("HalfCheetah-v4", "HalfCheetah-v4"),
    ("Hopper-v5", "Hopper-v5"),
])
def test_environment_is_half_cheetah_for_both_cheetah_envs_only(env_id, environment):
    """environment: ``half_cheetah`` (the published name) for the obstacle env and
    HalfCheetah-v5, any other environment by its id."""
    ident = champion_identity(_cfg(env_id=env_id), Path("r/champion.npz"), 0)
    assert ident["environment"] == environment


def test_run_is_the_folder_of_a_champion_npz_else_the_files_stem():
    """run: the run folder's name for ``champion.npz``, the file's stem otherwise; the
    seed and the generation are plain ints."""
    cfg = _cfg(seed=np.int64(17))
    ident = champion_identity(cfg, Path("study/lexi_2obs_s4/champion.npz"), np.int64(9))
    assert ident["run"] == "lexi_2obs_s4"
    assert champion_identity(cfg, Path("study/champion_gen9.npz"), 9)["run"] == "champion_gen9"
    assert champion_identity(cfg, Path("study/x.champion.npz"), 9)["run"] == "x.champion"
    assert (ident["seedTraining"], ident["generation"]) == (17, 9)
    assert type(ident["seedTraining"]) is int and type(ident["generation"]) is int
    assert list(ident) == ["environment", "tasksTrained", "folder", "obstacleTrain",
                           "seedTraining", "run", "generation"]


# ------------------------------------------------------------------------ SectionCounter
class _Envs:
    """Gymnasium-like environments whose ``unwrapped.data.qpos[0]`` is the torso x."""

    n_sims, n_obs, max_steps = 2, 4, 5

    def __init__(self):
        self.envs = [SimpleNamespace(unwrapped=SimpleNamespace(
            data=SimpleNamespace(qpos=np.zeros(3)))) for _ in range(2)]
        self.calls = []

    def reset(self, sim, seed, options=None):
        self.calls.append(("reset", sim, seed, options))
        self.envs[sim].unwrapped.data.qpos[0] = 0.0

    def observations(self):
        return np.arange(8.0).reshape(2, 4)

    def step(self, actions, active=None):
        self.calls.append(("step", active))
        for e, a in zip(self.envs, actions[:, 0], strict=True):
            e.unwrapped.data.qpos[0] += a
        return "stepped"


def test_section_counter_reads_gymnasium_envs_and_passes_calls_through():
    """SectionCounter on Gymnasium MuJoCo envs: x is each env's qpos[0]; reset, step and
    observations are the wrapped env's."""
    inner = _Envs()
    counter = SectionCounter(inner)
    counter.reset(0, 11, {"obstacles": [2]})
    counter.reset(1, 12)
    assert inner.calls == [("reset", 0, 11, {"obstacles": [2]}), ("reset", 1, 12, None)]
    assert counter.step(np.array([[25.0], [9.99]]), "mask") == "stepped"
    assert inner.calls[-1] == ("step", "mask")
    counter.step(np.array([[-20.0], [0.02]]))
    assert counter.observations().tolist() == inner.observations().tolist()
    assert [counter.episode_info(0), counter.episode_info(1)] == [2, 1]  # 25 m, 10.01 m


def test_section_counter_counts_exactly_ten_metres_as_a_section():
    """A section is passed at x = 10 m exactly (floor of x / 10)."""
    inner = _Envs()
    counter = SectionCounter(inner)
    counter.reset(0, 0)
    counter.reset(1, 0)
    counter.step(np.array([[10.0], [9.999]]))
    assert [counter.episode_info(0), counter.episode_info(1)] == [1, 0]


def test_first_observations_gives_the_policy_the_leading_columns_only():
    """A plain HalfCheetah champion on obstacles acts on the first 17 observations, a
    contiguous copy."""
    seen = []
    policy = SimpleNamespace(n_actions=6, act=lambda roots, obs: seen.append(obs) or "acted")
    wrapped = retest_module._FirstObservations(policy, 17)
    assert wrapped.n_actions == 6 and wrapped.n_obs == 17
    obs = np.arange(2 * 19, dtype=float).reshape(2, 19)
    assert wrapped.act(np.zeros(2, np.int32), obs) == "acted"
    assert seen[0].tolist() == obs[:, :17].tolist() and seen[0].flags.c_contiguous


# ----------------------------------------------------------------------------- retest rows
def _champion(folder: Path, name: str, cfg, n_obs: int) -> Path:
    pp, gp = build_params(cfg, n_obs, 6)
    pop = Population(pp, gp)
    pop.initialise(np.random.default_rng(5))
    run = folder / name
    run.mkdir()
    save_champion(run / "champion.npz", pop, int(pop.roots()[1]), cfg, 7, n_obs, 6)
    return run / "champion.npz"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Champions in one study folder: ``obstacles_s0`` (tournament MAPLE on 0, 1, seed
    3), ``three_s0`` (lexicase MATPG on 4, 0, 2) and ``plain_s0`` (plain HalfCheetah)."""
    import yaml

    folder = tmp_path_factory.mktemp("report_rules")
    obst = load_config(OBSTACLES / "smoke_tourn_maple.yaml",
                       {"env.obstacles": [0, 1], "seed": 3})
    three = load_config(OBSTACLES / "smoke_lexi_matpg.yaml", {"env.obstacles": [4, 0, 2]})
    plain = config_from_dict(yaml.safe_load(TINY))
    return {"study": folder,
            "obstacles": _champion(folder, "obstacles_s0", obst, 19),
            "three": _champion(folder, "three_s0", three, 19),
            "plain": _champion(folder, "plain_s0", plain, 17)}


class _Recorder:
    """``make_batch_env`` and ``rollout`` stand-ins; ``env_attrs`` are set on every env."""

    def __init__(self):
        self.played = []
        self.env_attrs = {}

    def make(self, spec, n_sims, backend="auto"):
        return SimpleNamespace(n_sims=n_sims, n_obs=19, max_steps=10, spec=spec,
                               **self.env_attrs)

    def rollout(self, env, policy, jobs, options):
        self.played.append(SimpleNamespace(env=env, policy=policy, jobs=jobs,
                                           options=options))
        return Results(1000.0 * jobs.seeds + jobs.tasks, (jobs.seeds + 1).astype(np.int32),
                       np.full((len(jobs), 1), np.nan), (jobs.tasks + 1).astype(np.int32))


@pytest.fixture
def recorder(monkeypatch):
    rec = _Recorder()
    monkeypatch.setattr("matpg.envs.batch.make_batch_env", rec.make)
    monkeypatch.setattr(retest_module, "rollout", rec.rollout)
    return rec


def test_obstacle_test_codes_are_the_published_encoding(files, recorder):
    """obstacleTest: the sorted indices as one integer, a pair with wall written the other
    way round; the digits' order does not matter."""
    tests = [(1, 0), (0, 3), (4, 1, 0), (0, 1, 2, 3, 4), (3,), (2, 4)]
    table = retest([files["obstacles"]], tests=tests, episodes=1)
    assert table["obstacleTest"].tolist() == [10, 30, 14, 1234, 3, 24]
    assert recorder.played[0].options == [{"obstacles": list(t)} for t in tests]


def test_mixed_is_the_trained_obstacles_in_training_order(files, recorder):
    """mixed: sections among the trained obstacles in their training order (4, 0, 2:
    obstacleTest 24), the row identity that of a three-obstacle lexicase MATPG."""
    table = retest([files["three"]], tests=[MIXED], episodes=2, seed=5)
    (played,) = recorder.played
    assert played.options == [{"obstacles": [4, 0, 2]}]
    assert played.env.spec.kwargs["obstacles"] == [4, 0, 2]
    assert table["obstacleTest"].tolist() == [24, 24]
    assert table["obstacleTrain"].tolist() == ["402", "402"]
    assert set(table["tasksTrained"]) == {"threeTasks"}
    assert set(table["folder"]) == {"naive_lexicase_matpg"}
    assert table["seedTesting"].tolist() == [5, 6]


def test_every_episode_plays_the_champions_root(files, recorder, monkeypatch):
    """Each job of a champion's episodes starts at its champion root, none captured."""
    import matpg.core.champion as champion_module

    real = champion_module.load_champion
    roots = {"obstacles_s0": 3, "plain_s0": 8}

    def load(path):  # the same champion, told its root is another vertex
        champ = real(path)
        return SimpleNamespace(config=champ.config, policy=champ.policy,
                               generation=champ.generation, root=roots[Path(path).parent.name])
    monkeypatch.setattr(champion_module, "load_champion", load)
    retest([files["obstacles"], files["plain"]], tests=[PLAIN, (1,)], episodes=2)
    assert [p.jobs.roots.tolist() for p in recorder.played] == [[3, 3], [3, 3], [8, 8], [8, 8]]
    assert all(p.jobs.capture.tolist() == [-1, -1] for p in recorder.played)


def test_an_obstacle_the_champion_lacks_names_the_first_and_the_known_ones(files, recorder):
    """--tests with an index past the champion's obstacles: the first one missing, and
    every index with its name."""
    with pytest.raises(ValueError, match=r"^--tests: no obstacle 7 for this champion "
                                         r"\(indices 0\.\.4: wall, down, jump, stairs, "
                                         r"maze\)$"):
        retest([files["obstacles"]], tests=[(0,), (7, 8)], episodes=1)
    assert recorder.played == []


def test_rows_hold_the_episodes_values_with_their_types(files, recorder):
    """score (float), success (int: sections), steps (int: episode length) and
    seedTesting are the episode's own; the identity columns are the champion's."""
    table = retest([files["obstacles"]], tests=[(3,), (2,)], episodes=2, seed=10)
    assert table["score"].tolist() == [10000.0, 11000.0, 10001.0, 11001.0]
    assert table["success"].tolist() == [1, 1, 2, 2]
    assert table["steps"].tolist() == [11, 12, 11, 12]
    assert table["seedTesting"].tolist() == [10, 11, 10, 11]
    assert table["obstacleTest"].tolist() == [3, 3, 2, 2]
    assert str(table["score"].dtype) == "float64"
    for col in ("success", "steps", "seedTesting", "seedTraining", "generation"):
        assert str(table[col].dtype) == "int64", col
    assert set(table["seedTraining"]) == {3} and set(table["generation"]) == {7}
    assert set(table["environment"]) == {"half_cheetah"}
    assert set(table["run"]) == {"obstacles_s0"}


def test_plain_rows_have_no_obstacle_test_an_integer_column_otherwise(files, recorder):
    """obstacleTest is empty (NA) for the plain environment; the column is a nullable
    integer, so obstacle codes stay integers beside it."""
    table = retest([files["obstacles"]], tests=[PLAIN, (4,)], episodes=1)
    assert str(table["obstacleTest"].dtype) == "Int64"
    assert table["obstacleTest"].isna().tolist() == [True, False]
    assert table["obstacleTest"].iloc[1] == 4
    assert recorder.played[0].options == [None]
    assert recorder.played[0].env.spec.kwargs["obstacles"] == []


def test_a_plain_champions_mixed_and_plain_are_one_test(files, recorder):
    """A champion of an obstacle-free env plays mixed and plain as one test: its rows once."""
    table = retest([files["plain"]], tests=[MIXED, PLAIN], episodes=3)
    assert len(table) == 3 and table["obstacleTest"].isna().all()
    assert set(table["obstacleTrain"]) == {"none"} and set(table["tasksTrained"]) == {"none"}


def test_body_scale_is_the_variants_factor_with_the_given_size_factors(files, recorder):
    """bodyChanged is the label; bodyScale its linear factor from ``factors`` (or a
    number in the label), 1 for the classic body; the env gets the part -> factor map."""
    bodies = ("classic", "torso,small", "thigh,big", "foot,2.5")
    table = retest([files["obstacles"]], tests=[(0,)], episodes=1, bodies=bodies,
                   factors={"big": 1.5, "small": 0.5})
    assert table["bodyChanged"].tolist() == list(bodies)
    assert table["bodyScale"].tolist() == [1.0, 0.5, 1.5, 2.5]
    assert [p.env.spec.kwargs.get("body") for p in recorder.played] == [
        None, {"torso": 0.5}, {"thigh": 1.5}, {"foot": 2.5}]


def test_body_scale_defaults_to_big_1_2_and_small_0_8(files, recorder):
    """Without ``factors``: big is 1.2, small 0.8 (``obstacles.body.SIZE_FACTORS``)."""
    table = retest([files["obstacles"]], tests=[(0,)], episodes=1,
                   bodies=("shin,big", "foot,small"))
    assert table["bodyScale"].tolist() == [1.2, 0.8]


def test_every_body_label_is_checked_before_any_champion_is_loaded(tmp_path):
    """A bad body label is the error even when a champion file is missing too."""
    with pytest.raises(ValueError, match="unknown part 'tail'"):
        retest([tmp_path / "missing.npz"], bodies=("classic", "tail,big"))


@pytest.mark.parametrize("attrs,tests,counted", [
    ({"qpos": np.zeros((1, 9))}, [PLAIN], True),       # a batched MuJoCo model
    ({"qpos": np.zeros((1, 9))}, [(0,)], False),        # the obstacle env counts its own
    ({"qpos": np.zeros((1, 9)), "episode_info": lambda sim: 0}, [PLAIN], False),
    ({}, [PLAIN], False),                                 # no torso x (Pendulum-v1)
])
def test_sections_are_counted_on_a_plain_env_without_its_own_count(files, recorder, attrs,
                                                                   tests, counted):
    """Only the plain environment, when it has a torso x and no episode_info of its own,
    is wrapped in a SectionCounter."""
    recorder.env_attrs = attrs
    retest([files["obstacles"]], tests=tests, episodes=1)
    env = recorder.played[0].env
    assert isinstance(env, SectionCounter) is counted
    if counted:
        assert env.env.spec.kwargs["obstacles"] == []


def test_a_plain_champion_on_obstacles_acts_on_its_17_observations(files, recorder):
    """A plain HalfCheetah champion plays obstacles through its first 17 observations;
    its plain episodes with its own policy."""
    retest([files["plain"]], tests=[PLAIN, (2,)], episodes=1)
    plain, obstacle = recorder.played
    assert not isinstance(plain.policy, retest_module._FirstObservations)
    assert isinstance(obstacle.policy, retest_module._FirstObservations)
    assert obstacle.policy.n_obs == 17
    assert obstacle.env.spec.kwargs == {"obstacles": [2]}


# --------------------------------------------------------------- matpg evaluate (the report)
def _evaluate(*args):
    result = CliRunner().invoke(app, ["evaluate", *map(str, args)])
    assert result.exit_code == 0, result.output
    return result


def test_grid_summary_is_the_mean_per_run_test_and_body_in_played_order(files, recorder):
    """The grid's summary: one record per (run, obstacleTest, body) in the order played
    (champions as given, plain ``-`` first), mean score and sections, episode count."""
    out = _evaluate(files["plain"], files["obstacles"], "--tests", "3,1,plain",
                    "--episodes", "2", "--json").output
    records = json.loads(out)
    want = []
    for run in ("plain_s0", "obstacles_s0"):
        want += [{"run": run, "obstacleTest": "-", "bodyChanged": "classic", "score": 500.0,
                  "success": 1.0, "episodes": 2},
                 {"run": run, "obstacleTest": "3", "bodyChanged": "classic", "score": 500.0,
                  "success": 1.0, "episodes": 2},
                 {"run": run, "obstacleTest": "1", "bodyChanged": "classic", "score": 501.0,
                  "success": 2.0, "episodes": 2}]
    assert records == want


def test_grid_summary_text_has_two_decimals_and_one_line_per_group(files, recorder):
    """Without --json the summary is a table with two decimals (header + one line per
    group); --out adds ``N episodes written to PATH``."""
    out = files["study"].parent / "summary.csv"
    text = _evaluate(files["obstacles"], "--tests", "2", "--body", "classic",
                     "--body", "foot,big", "--episodes", "3", "--out", out).output
    lines = text.strip().splitlines()
    assert lines[0].split() == ["run", "obstacleTest", "bodyChanged", "score", "success",
                                "episodes"]
    assert lines[1].split() == ["obstacles_s0", "2", "classic", "1000.00", "1.00", "3"]
    assert lines[2].split() == ["obstacles_s0", "2", "foot,big", "1000.00", "1.00", "3"]
    assert lines[3] == f"6 episodes written to {out}"
    assert len(lines) == 4


def test_out_writes_one_row_per_episode_with_the_columns(files, recorder, tmp_path):
    """--out: the CSV of every episode, COLUMNS in order, plain obstacleTest empty."""
    out = tmp_path / "retest.csv"
    _evaluate(files["obstacles"], "--tests", "plain,10", "--episodes", "2", "--seed", "4",
              "--out", out)
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(COLUMNS)
    table = pd.read_csv(out, dtype={"obstacleTrain": str})
    assert table["obstacleTest"].isna().tolist() == [True, True, False, False]
    assert table["obstacleTest"].tolist()[2:] == [10, 10]
    assert table["seedTesting"].tolist() == [4, 5, 4, 5]
    assert table["score"].tolist() == [4000.0, 5000.0, 4000.0, 5000.0]
    assert table["obstacleTrain"].tolist() == ["01"] * 4
    assert lines[1].split(",")[COLUMNS.index("obstacleTest")] == ""


def test_out_suffix_is_csv_in_any_case(files, recorder, tmp_path):
    """--out R.CSV is a CSV file too."""
    out = tmp_path / "R.CSV"
    _evaluate(files["obstacles"], "--episodes", "1", "--out", out)
    assert out.read_text().splitlines()[0] == ",".join(COLUMNS)


def test_one_champion_without_grid_options_prints_each_episode(files, recorder):
    """One champion, no --tests/--body/--out: each episode's seed, return and steps,
    then the mean return (its trained obstacles, the validation case)."""
    text = _evaluate(files["obstacles"], "--episodes", "2", "--seed", "1").output
    assert text.splitlines() == ["seed 1: return 1000.000 (2 steps)",
                                 "seed 2: return 2000.000 (3 steps)",
                                 "mean return 1500.000"]
    assert recorder.played[0].options == [{"obstacles": [0, 1]}]


def test_one_champion_json_gives_returns_mean_lengths_sections(files, recorder):
    """--json of the single mode: returns, mean, lengths and sections of each episode."""
    data = json.loads(_evaluate(files["obstacles"], "--episodes", "3", "--json").output)
    assert data == {"returns": [0.0, 1000.0, 2000.0], "mean": 1000.0, "lengths": [1, 2, 3],
                    "sections": [1, 1, 1]}


@pytest.mark.parametrize("args", [["--tests", "mixed"], ["--body", "classic"]])
def test_tests_or_body_make_a_grid(files, recorder, args):
    """--tests or --body, even with one champion, print the grid's summary."""
    records = json.loads(_evaluate(files["obstacles"], *args, "--episodes", "1",
                                   "--json").output)
    assert records == [{"run": "obstacles_s0", "obstacleTest": "10", "bodyChanged": "classic",
                        "score": 0.0, "success": 1.0, "episodes": 1}]


def test_two_champions_make_a_grid(files, recorder):
    """Two champions, no other grid option: the grid's summary, one record each."""
    records = json.loads(_evaluate(files["three"], files["plain"], "--episodes", "1",
                                   "--json").output)
    assert [(r["run"], r["obstacleTest"]) for r in records] == [("three_s0", "24"),
                                                                 ("plain_s0", "-")]


def test_a_folder_of_runs_is_every_champion_in_name_order(files, recorder):
    """A folder of run folders: each run's champion, by folder name; several champions
    make a grid."""
    records = json.loads(_evaluate(files["study"], "--episodes", "1", "--json").output)
    assert [r["run"] for r in records] == ["obstacles_s0", "plain_s0", "three_s0"]
    assert [r["obstacleTest"] for r in records] == ["10", "-", "24"]


def test_obstacles_option_is_one_test_each_obstacle_once(files, recorder):
    """--obstacles (names in any case, indices) is one test, each obstacle once, in the
    order given; the single mode still."""
    text = _evaluate(files["obstacles"], "--obstacles", "down, WALL,1,maze", "--episodes",
                     "1").output
    assert recorder.played[0].options == [{"obstacles": [1, 0, 4]}]
    assert text.splitlines()[-1] == "mean return 0.000"


def test_repeated_bodies_play_once_and_all_is_the_nine_variants(files, recorder, tmp_path):
    """--body repeated plays once; --body all is classic then the 8 part,size variants."""
    out = tmp_path / "b.csv"
    _evaluate(files["obstacles"], "--body", "foot,big", "--body", "classic", "--body",
              "foot,big", "--episodes", "1", "--out", out)
    assert pd.read_csv(out)["bodyChanged"].tolist() == ["foot,big", "classic"]
    _evaluate(files["obstacles"], "--body", "all", "--episodes", "1", "--out", out)
    table = pd.read_csv(out)
    assert table["bodyChanged"].tolist() == VARIANTS
    assert table["bodyScale"].tolist() == [1.0] + [1.2, 0.8] * 4


def test_big_and_small_options_set_the_factors(files, recorder, tmp_path):
    """--big and --small are the linear factors of the big and small variants."""
    out = tmp_path / "f.csv"
    _evaluate(files["obstacles"], "--body", "torso,big", "--body", "shin,small", "--big",
              "1.5", "--small", "0.6", "--episodes", "1", "--out", out)
    assert pd.read_csv(out)["bodyScale"].tolist() == [1.5, 0.6]
    assert [p.env.spec.kwargs["body"] for p in recorder.played] == [{"torso": 1.5},
                                                                    {"shin": 0.6}]


def test_a_damaged_champion_is_a_one_line_error(tmp_path):
    """evaluate of a file that is no champion: one line naming it, exit code 2."""
    from tests.helpers import one_line_error, run_cli

    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    one_line_error(run_cli("evaluate", bad, "--episodes", "1"), "bad.npz")


def _own_obstacles_champion(folder: Path, name: str, own: list[str]) -> Path:
    """A champion on wall whose obstacle file adds ``own`` (5, 6, ...)."""
    import yaml

    hurdle = yaml.safe_load((OBSTACLES / "hurdle.yaml").read_text())["obstacles"][0]
    file = folder / f"{name}.yaml"
    file.write_text(yaml.safe_dump({"obstacles": [dict(hurdle, name=n) for n in own]}))
    cfg = load_config(OBSTACLES / "smoke_tourn_maple.yaml",
                      {"env.obstacle_file": str(file), "env.obstacles": [0]})
    return _champion(folder, name, cfg, 19)


def test_obstacle_names_are_each_champions_own(tmp_path, recorder):
    """--obstacles hurdle with two champions whose obstacle files number hurdle 5 and 6:
    each plays its own hurdle."""
    a = _own_obstacles_champion(tmp_path, "a_s0", ["hurdle", "ramp"])
    b = _own_obstacles_champion(tmp_path, "b_s0", ["ramp", "hurdle"])
    _evaluate(a, b, "--obstacles", "hurdle", "--episodes", "1", "--json")
    assert [p.options for p in recorder.played] == [[{"obstacles": [5]}],
                                                    [{"obstacles": [6]}]]
