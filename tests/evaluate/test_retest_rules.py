"""Re-test rules (``matpg.evaluate.retest``): which champions, which environments, which
episode each row is, and what each row says (the playing itself replaced by a recorder)."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from matpg.analysis.tables import mixed_test_code
from matpg.config import config_from_dict, load_config
from matpg.core.champion import save_champion
from matpg.core.population import Population, build_params
from matpg.envs.batch import EnvSpec, env_spec
from matpg.envs.obstacle_batch import ENV_ID
from matpg.evaluate import retest as retest_module
from matpg.evaluate.jobs import Results
from matpg.evaluate.retest import (
    COLUMNS,
    MIXED,
    PLAIN,
    SectionCounter,
    champion_identity,
    find_champions,
    parse_tests,
    retest,
)
from tests.helpers import TINY

ROOT = Path(__file__).resolve().parents[2]
OBSTACLES = ROOT / "experiments" / "obstacles"


def _obstacle_config(name="smoke_tourn_maple", **sets):
    return load_config(OBSTACLES / f"{name}.yaml", {"env.obstacles": [0, 1], **sets})


def _plain_config(**sets):
    import yaml

    return config_from_dict(yaml.safe_load(TINY), sets)


# ------------------------------------------------------------------------ parse_tests
@pytest.mark.parametrize("text,tests", [
    (None, [MIXED]),
    ("001", [(0, 1)]),                   # a digit once, in its first place
    ("0,00", [(0,)]),                    # the same test once
    (" plain ,mixed,mixed", [PLAIN, MIXED]),
    ("43", [(4, 3)]),
    ("2", [(2,)]),
])
def test_parse_tests_keeps_each_test_once_in_order(text, tests):
    assert parse_tests(text) == tests


# ---------------------------------------------------------------------- find_champions
def test_find_champions_from_files_run_folders_and_folders_of_runs(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "champion.npz").write_bytes(b"")
    (run / "child").mkdir()  # a run folder's own champion wins over its subfolders'
    (run / "child" / "champion.npz").write_bytes(b"")
    study = tmp_path / "study"
    for name in ("b_s1", "a_s0", "c_empty"):
        (study / name).mkdir(parents=True)
    for name in ("b_s1", "a_s0"):
        (study / name / "champion.npz").write_bytes(b"")
    loose = tmp_path / "elsewhere.npz"  # not a folder: taken as a champion file
    assert find_champions([loose, run, study]) == [
        loose, run / "champion.npz", study / "a_s0" / "champion.npz",
        study / "b_s1" / "champion.npz"]
    assert find_champions([str(study / "a_s0")]) == [study / "a_s0" / "champion.npz"]
    with pytest.raises(ValueError, match="no champion.npz") as e:
        find_champions([study / "c_empty"])
    assert str(study / "c_empty") in str(e.value)


# ------------------------------------------------------------------- champion_identity
@pytest.mark.parametrize("cfg,folder,train,tasks,environment", [
    (lambda: _obstacle_config(), "naive_tournament_maple", "01", "twoTasks", "half_cheetah"),
    (lambda: _obstacle_config("smoke_lexi_matpg", **{"env.obstacles": [4, 0, 2]}),
     "naive_lexicase_matpg", "402", "threeTasks", "half_cheetah"),
    (lambda: _obstacle_config("smoke_lexi_matpg", **{"selection.cases": "episodes"}),
     "naive_lexicase_matpg_episodes", "01", "twoTasks", "half_cheetah"),
    (lambda: _obstacle_config("smoke_lexi_matpg",
                              **{"env.kwargs": {"ctrl_cost_weight": 0.0,
                                                "observation": "structure"}}),
     "naive_lexicase_matpg_structure", "01", "twoTasks", "half_cheetah"),
    (lambda: _obstacle_config(**{"env.obstacles": [3]}), "naive_tournament_maple", "3",
     "oneTask", "half_cheetah"),
    (lambda: _plain_config(), "naive_tournament_maple", "none", "none", "half_cheetah"),
    (lambda: _plain_config(**{"env.id": "Pendulum-v1", "env.kwargs": {}}),
     "naive_tournament_maple", "none", "none", "Pendulum-v1"),
], ids=["tourn", "lexi-three", "episodes", "structure", "one", "plain", "pendulum"])
def test_champion_identity_names_the_configuration_as_the_published_files(
        cfg, folder, train, tasks, environment):
    cfg = cfg()
    ident = champion_identity(cfg, Path("study/run_s7/champion.npz"), 12)
    assert ident == {"environment": environment, "tasksTrained": tasks, "folder": folder,
                     "obstacleTrain": train, "seedTraining": cfg.seed, "run": "run_s7",
                     "generation": 12}
    assert champion_identity(cfg, Path("study/best_gen4.npz"), 4)["run"] == "best_gen4"


def test_five_obstacles_are_five_tasks():
    cfg = _obstacle_config(**{"env.obstacles": [0, 1, 4, 2, 3]})
    assert champion_identity(cfg, Path("r/champion.npz"), 0)["tasksTrained"] == "fiveTasks"
    assert champion_identity(cfg, Path("r/champion.npz"), 0)["obstacleTrain"] == "01423"


# ------------------------------------------------------------------------- _groups
def _champ(cfg):
    return SimpleNamespace(config=cfg, policy=SimpleNamespace(n_actions=6))


def test_an_obstacle_champion_plays_plain_on_flat_ground_and_its_obstacles_first():
    cfg = _obstacle_config()
    champ = _champ(cfg)
    groups = retest_module._groups(champ, [(4,), PLAIN, MIXED, (0,), PLAIN, (0, 1)], None)
    plain, obstacle = groups
    assert plain.tests == [PLAIN] and plain.policy is champ.policy
    want = env_spec(cfg)
    assert plain.spec == EnvSpec(want.env_id, {**want.kwargs, "obstacles": []}, want.max_steps)
    # mixed is the trained obstacles in their order: the same test as (0, 1)
    assert obstacle.tests == [(4,), (0, 1), (0,)]
    assert obstacle.spec.env_id == want.env_id and obstacle.spec.max_steps == want.max_steps
    assert obstacle.spec.kwargs == {**want.kwargs, "obstacles": [0, 1, 4]}
    assert obstacle.policy is champ.policy
    only_mixed = retest_module._groups(champ, [MIXED], None)
    assert len(only_mixed) == 1 and only_mixed[0].tests == [(0, 1)]


def test_a_body_variant_reaches_every_environment_of_a_champion():
    scales = {"foot": 1.2}
    for cfg in (_obstacle_config(), _plain_config()):
        groups = retest_module._groups(_champ(cfg), [PLAIN, (2,)], scales)
        assert len(groups) == 2
        assert all(g.spec.kwargs["body"] == scales for g in groups)
        assert all("body" not in g.spec.kwargs
                   for g in retest_module._groups(_champ(cfg), [PLAIN, (2,)], None))


def test_a_plain_half_cheetah_champion_plays_obstacles_through_its_17_observations():
    cfg = _plain_config()
    champ = _champ(cfg)
    assert [g.tests for g in retest_module._groups(champ, [MIXED], None)] == [[PLAIN]]
    (plain,) = retest_module._groups(champ, [MIXED, PLAIN], None)
    assert plain.spec == env_spec(cfg) and plain.policy is champ.policy
    plain, obstacle = retest_module._groups(champ, [PLAIN, (3,), (0, 3)], None)
    assert obstacle.tests == [(3,), (0, 3)]
    assert obstacle.spec == EnvSpec(ENV_ID, {"obstacles": [3, 0]}, cfg.env.max_steps)
    policy = obstacle.policy
    assert policy.policy is champ.policy and policy.n_obs == 17


def test_groups_refuse_what_a_champion_cannot_play():
    with pytest.raises(ValueError, match="no obstacle 5"):
        retest_module._groups(_champ(_obstacle_config()), [(0, 5)], None)
    pendulum = _champ(_plain_config(**{"env.id": "Pendulum-v1", "env.kwargs": {}}))
    assert retest_module._groups(pendulum, [MIXED], None)[0].tests == [PLAIN]
    with pytest.raises(ValueError, match="cannot be tested on obstacles"):
        retest_module._groups(pendulum, [(0,)], None)
    with pytest.raises(ValueError, match="body-size variants"):
        retest_module._groups(pendulum, [PLAIN], {"foot": 1.2})


def test_a_champions_own_obstacles_follow_the_built_in_ones():
    cfg = load_config(OBSTACLES / "smoke_hurdle.yaml")
    assert list(cfg.env.obstacles) == [0, 5]
    (group,) = retest_module._groups(_champ(cfg), [(5,), MIXED, (3,)], None)
    assert group.tests == [(5,), (0, 5), (3,)]
    assert group.spec.kwargs["obstacles"] == [0, 5, 3]


# ------------------------------------------------------------------------ SectionCounter
class _Torso:
    """A batched env whose torso x (``qpos[:, 0]``) moves by the first action."""

    n_sims, n_obs, max_steps = 2, 3, 10

    def __init__(self, start):
        self.start = start
        self.qpos = np.zeros((2, 2))

    def reset(self, sim, seed, options=None):
        self.qpos[sim, 0] = self.start

    def observations(self):
        return np.zeros((2, 3))

    def step(self, actions, active=None):
        self.qpos[:, 0] += actions[:, 0]
        return np.zeros(2), np.zeros(2, bool)


def test_section_counter_counts_the_10m_sections_of_the_furthest_x():
    counter = SectionCounter(_Torso(start=3.0))
    assert (counter.n_sims, counter.n_obs, counter.max_steps) == (2, 3, 10)
    counter.reset(0, 1)
    counter.reset(1, 1)
    for move in ([5.0, 1.0], [4.0, -30.0], [-6.0, 1.0]):  # slot 0: 8, 12 then 6
        counter.step(np.array([[move[0]], [move[1]]]))
    assert counter.episode_info(0) == 1  # its furthest x, 12 m: one section
    assert counter.episode_info(1) == 0  # never past its start, 4 m
    counter.env.start = -25.0
    counter.reset(1, 2)
    assert counter.episode_info(1) == 0  # behind the start: no negative count
    counter.env.start = 39.9
    counter.reset(0, 3)
    assert counter.episode_info(0) == 3  # the start counts too


def test_section_counter_fits_a_model_with_a_torso_x_only():
    data = SimpleNamespace(unwrapped=SimpleNamespace(data=object()))
    assert SectionCounter.fits(_Torso(0.0))
    assert SectionCounter.fits(SimpleNamespace(envs=[data, data]))
    assert not SectionCounter.fits(SimpleNamespace(envs=[]))
    assert not SectionCounter.fits(SimpleNamespace(envs=[data, SimpleNamespace(
        unwrapped=SimpleNamespace())]))
    assert not SectionCounter.fits(SimpleNamespace())


# ----------------------------------------------------------------------------- retest rows
@pytest.fixture(scope="module")
def champion_files(tmp_path_factory):
    """An obstacle champion (tournament MAPLE on 0, 1) and a plain HalfCheetah one."""
    folder = tmp_path_factory.mktemp("retest_rules")
    out = {}
    for name, cfg, n_obs in [("obstacles", _obstacle_config(), 19),
                             ("plain", _plain_config(), 17)]:
        pp, gp = build_params(cfg, n_obs, 6)
        pop = Population(pp, gp)
        pop.initialise(np.random.default_rng(5))
        run = folder / f"{name}_s0"
        run.mkdir()
        save_champion(run / "champion.npz", pop, int(pop.roots()[2]), cfg, 7, n_obs, 6)
        out[name] = run / "champion.npz"
    return out


class _Recorder:
    """Stands for ``make_batch_env`` and ``rollout``: records what each would make and
    play; an episode's return is ``1000 * seed + task index``, its sections ``task index
    + 1`` and its length ``seed + 1``."""

    def __init__(self):
        self.envs, self.played = [], []

    def make(self, spec, n_sims, backend="auto"):
        self.envs.append((spec, n_sims))
        return SimpleNamespace(n_sims=n_sims, spec=spec)

    def rollout(self, env, policy, jobs, options):
        self.played.append((env.spec, jobs, options))
        n = len(jobs)
        return Results(1000.0 * jobs.seeds + jobs.tasks, (jobs.seeds + 1).astype(np.int32),
                       np.full((n, 1), np.nan), (jobs.tasks + 1).astype(np.int32))


@pytest.fixture
def recorder(monkeypatch):
    rec = _Recorder()
    monkeypatch.setattr("matpg.envs.batch.make_batch_env", rec.make)
    monkeypatch.setattr(retest_module, "rollout", rec.rollout)
    return rec


def test_every_test_plays_the_same_episodes_seed_plus_e_one_row_each(champion_files,
                                                                    recorder):
    table = retest([champion_files["obstacles"]], tests=[(2,), MIXED, PLAIN], episodes=3,
                   seed=40, bodies=("classic", "foot,big"), sims=4)
    assert list(table.columns) == COLUMNS
    # per body: the plain group (1 test), then the obstacle group (2 tests)
    assert len(recorder.played) == 4 and len(table) == 2 * 3 * 3
    for k, (spec, jobs, options) in enumerate(recorder.played):
        assert spec.kwargs["obstacles"] == ([] if k % 2 == 0 else [0, 1, 2])
        assert spec.kwargs.get("body") == (None if k < 2 else {"foot": 1.2})
        n_tests = len(options)
        assert jobs.seeds.tolist() == [40, 41, 42] * n_tests
        assert jobs.tasks.tolist() == [t for t in range(n_tests) for _ in range(3)]
        assert (jobs.roots == jobs.roots[0]).all() and (jobs.capture == -1).all()
    assert [options for _, _, options in recorder.played[:2]] == [
        [None], [{"obstacles": [2]}, {"obstacles": [0, 1]}]]
    assert [n for _, n in recorder.envs] == [3, 4, 3, 4]  # min(sims, jobs)
    for row in table.itertuples():
        task = int(row.score) % 1000
        assert row.score == 1000.0 * row.seedTesting + task
        assert row.success == task + 1 and row.steps == row.seedTesting + 1
    for body in ("classic", "foot,big"):
        rows = table[table["bodyChanged"] == body]
        assert rows["obstacleTest"].isna().tolist() == [True] * 3 + [False] * 6  # plain
        assert rows["obstacleTest"].tolist()[3:] == [2] * 3 + [mixed_test_code((0, 1))] * 3
        assert rows["seedTesting"].tolist() == [40, 41, 42] * 3
        assert rows["score"].tolist() == [40000.0, 41000.0, 42000.0] * 2 + [40001.0, 41001.0,
                                                                            42001.0]
    assert table["bodyScale"].tolist() == [1.0] * 9 + [1.2] * 9
    assert (table["run"] == "obstacles_s0").all() and (table["generation"] == 7).all()
    assert (table["folder"] == "naive_tournament_maple").all()


def test_each_champion_gets_its_own_rows_in_the_order_given(champion_files, recorder):
    table = retest([champion_files["plain"], champion_files["obstacles"]],
                   tests=[(0,)], episodes=2, seed=0)
    assert table["run"].tolist() == ["plain_s0"] * 2 + ["obstacles_s0"] * 2
    assert table["obstacleTrain"].tolist() == ["none", "none", "01", "01"]
    plain_spec = recorder.played[0][0]
    assert plain_spec.env_id == ENV_ID and plain_spec.kwargs["obstacles"] == [0]
    assert table["obstacleTest"].tolist() == [0, 0, 0, 0]
    assert table["seedTesting"].tolist() == [0, 1, 0, 1]
