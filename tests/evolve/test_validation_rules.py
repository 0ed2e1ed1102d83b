"""The rules of training's tasks, validation cases, validation rows and champion files
(``matpg.evolve.train``; ``matpg.core.champion`` as training uses it), each stated with a
hand-made expectation. Runs use a physics-free stand-in evaluator whose returns are a
function of (agent, seed, task) defined here, so the expected validation follows from it.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from matpg import rng as streams
from matpg.config import dump_config, load_config
from matpg.core.champion import load_champion, reachable
from matpg.evaluate.jobs import Results
from matpg.evolve import train as train_module
from matpg.evolve.train import (
    METRIC_COLUMNS,
    Run,
    Task,
    episode_cases,
    make_tasks,
    per_task_lexicase,
    train,
)
from matpg.kernels.constants import TEAM_VERTEX

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "obstacles" / "smoke_lexi_matpg.yaml"
HURDLE = ROOT / "experiments" / "obstacles" / "hurdle.yaml"

# The metrics.csv columns every run has, in order (the module docstring's METRIC_COLUMNS).
BASE_COLUMNS = [
    "generation", "train_min", "train_mean", "train_max", "n_roots", "n_team_roots",
    "n_vertices", "n_programs", "n_evaluated", "eval_seconds", "other_seconds",
    "env_steps", "n_episodes", "n_played", "sim_steps", "steps_per_s", "physics_seconds",
    "mutated_programs", "mutation_rounds", "archive_rejections", "archive_cap_hits",
]


def _obstacles(obstacles, **sets):
    return load_config(SMOKE, {"env.obstacles": obstacles, **sets})


def _single(o):
    return {"obstacles": [o]}


# ------------------------------------------------------------------------ tasks, cases
def test_a_plain_env_trains_and_validates_on_one_main_task_without_options(tiny):
    """Other envs: one task, ``main``, no reset options; validation the same one case."""
    tasks, cases = make_tasks(load_config(tiny))
    assert tasks == [Task("main", None)] and cases == [Task("main", None)]


def test_lexicase_trains_one_task_per_obstacle_in_config_order_named_by_the_registry():
    """Lexicase on tasks: one task per obstacle, in the config's order (not sorted), each
    named by the registry's name of its index (not its position) with that obstacle alone;
    validation: those cases, then ``mixed`` (all of them, in config order) last."""
    tasks, cases = make_tasks(_obstacles([4, 0, 2]))
    assert tasks == [Task("maze", _single(4)), Task("wall", _single(0)),
                     Task("jump", _single(2))]
    assert cases == [*tasks, Task("mixed", {"obstacles": [4, 0, 2]})]
    for t in cases:  # the reset options hold plain lists
        assert type(t.options["obstacles"]) is list


def test_user_obstacles_are_named_by_the_registry_after_the_built_in_ones():
    """A user obstacle (index 5, after the five built-in ones) is named by its file."""
    cfg = _obstacles(["hurdle", "down"], **{"env.obstacle_file": str(HURDLE)})
    tasks, cases = make_tasks(cfg)
    assert tasks == [Task("hurdle", _single(5)), Task("down", _single(1))]
    assert [c.name for c in cases] == ["hurdle", "down", "mixed"]
    assert cases[-1].options == {"obstacles": [5, 1]}


@pytest.mark.parametrize("sets", [{"selection.method": "lexicase"},
                                  {"selection.method": "tournament"},
                                  {"selection.method": "lexicase", "selection.cases": "episodes"}])
def test_one_obstacle_has_its_single_case_and_no_mixed_case(sets):
    """With one obstacle validation has that obstacle's case alone (no ``mixed``)."""
    tasks, cases = make_tasks(_obstacles([3], **sets))
    assert cases == [Task("stairs", _single(3))]
    if sets == {"selection.method": "lexicase"}:
        assert tasks == [Task("stairs", _single(3))]
    else:  # one mixed task of the one obstacle
        assert tasks == [Task("mixed", _single(3))]


@pytest.mark.parametrize("sets", [{"selection.method": "tournament"},
                                  {"selection.method": "lexicase", "selection.cases": "episodes"}])
def test_tournament_and_label_free_lexicase_train_one_mixed_task(sets):
    """Tournament and ``selection.cases: episodes`` train on one mixed task of every
    obstacle (config order); validation is unchanged: singles, then mixed."""
    tasks, cases = make_tasks(_obstacles([1, 0], **sets))
    assert tasks == [Task("mixed", {"obstacles": [1, 0]})]
    assert cases == [Task("down", _single(1)), Task("wall", _single(0)),
                     Task("mixed", {"obstacles": [1, 0]})]


@pytest.mark.parametrize("sets, want", [
    ({"selection.method": "lexicase"}, True),
    ({"selection.method": "lexicase", "selection.cases": "tasks"}, True),
    ({"selection.method": "lexicase", "selection.cases": "episodes"}, False),
    ({"selection.method": "tournament"}, False),
])
def test_per_task_lexicase_is_lexicase_on_task_cases_only(sets, want):
    assert per_task_lexicase(_obstacles([0, 1], **sets)) is want


def test_episode_cases_are_root_major_rows_of_float64():
    """(n_roots, n_episodes) float64, row r holding root r's returns in job order."""
    got = episode_cases(np.arange(12, dtype=np.int64), 3)
    assert got.dtype == np.float64 and got.shape == (3, 4)
    assert got.tolist() == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]
    assert episode_cases(np.array([2.5, -1.0]), 1).tolist() == [[2.5, -1.0]]


# ------------------------------------------------------------------------ metrics columns
def test_metric_columns_of_a_plain_run(tiny, tmp_path):
    """The base columns, then value and sections of the one case, then valid_seconds."""
    run = Run(load_config(tiny), tmp_path / "run")
    assert METRIC_COLUMNS == BASE_COLUMNS
    assert run.metric_columns == [*BASE_COLUMNS, "valid_main", "valid_sections_main",
                                  "valid_seconds"]


def test_metric_columns_with_several_tasks_add_each_tasks_best_then_each_case(tmp_path):
    run = Run(_obstacles([1, 0]), tmp_path / "run")
    assert run.metric_columns == [
        *BASE_COLUMNS, "train_max_down", "train_max_wall",
        "valid_down", "valid_sections_down", "valid_wall", "valid_sections_wall",
        "valid_mixed", "valid_sections_mixed", "valid_seconds"]


def test_metric_columns_with_one_training_task_have_no_per_task_best(tmp_path):
    """One (mixed) training task: no train_max_<task> column, all validation cases."""
    run = Run(_obstacles([1, 0], **{"selection.method": "tournament"}), tmp_path / "run")
    assert run.metric_columns == [
        *BASE_COLUMNS, "valid_down", "valid_sections_down", "valid_wall",
        "valid_sections_wall", "valid_mixed", "valid_sections_mixed", "valid_seconds"]


# ------------------------------------------------------------------------ _validate alone
# Three candidates (not in id order) on three cases of three episodes. Returns and sections
# per case, candidate, episode; the means (hand-computed): wall 2, 3, 2 (best 4); down
# 5, 5, 0 (tie: 9, the first); mixed 1, 2, 2 (tie: 4, the first of 4 and 7).
CANDIDATES = [9, 4, 7]
RETURNS = {"wall": {9: [1, 2, 3], 4: [0, 0, 9], 7: [3, 3, 0]},
           "down": {9: [5, 5, 5], 4: [6, 4, 5], 7: [0, 0, 0]},
           "mixed": {9: [1, 1, 1], 4: [2, 2, 2], 7: [2, 1, 3]}}
SECTIONS = {"wall": {9: [4, 4, 4], 4: [1, 2, 2], 7: [4, 4, 4]},
            "down": {9: [0, 1, 0], 4: [4, 4, 4], 7: [4, 4, 4]},
            "mixed": {9: [4, 4, 4], 4: [3, 0, 0], 7: [4, 4, 4]}}


@pytest.fixture
def validated(tmp_path, monkeypatch):
    """``(run, jobs seen, row, best)`` of ``_validate`` on CANDIDATES, with the play
    replaced by the tables above (looked up by the job's seed and task)."""
    cfg = _obstacles([0, 1], seed=7, **{"validation.episodes": 3, "evaluation.episodes": 2})
    run = Run(cfg, tmp_path / "run")
    seeds = streams.episode_seeds(7, "validation", 0, 3, 3)
    assert len(set(seeds.ravel().tolist())) == 9
    where = {int(seeds[c, e]): (c, e) for c in range(3) for e in range(3)}
    names = ["wall", "down", "mixed"]
    seen = []

    def play(evaluator, policy, jobs):
        seen.append(jobs)
        ret, sec = [], []
        for root, seed, task in zip(jobs.roots, jobs.seeds, jobs.tasks, strict=True):
            c, e = where[int(seed)]
            assert task == 2 + c  # the case's options follow the two training tasks
            ret.append(RETURNS[names[c]][int(root)][e])
            sec.append(SECTIONS[names[c]][int(root)][e])
        n = len(jobs)
        return Results(np.array(ret, float), np.ones(n, np.int32), np.full((n, 19), np.nan),
                       np.array(sec, np.int32)), {}

    monkeypatch.setattr(run, "_play", play)
    row, best = run._validate(None, None, np.array(CANDIDATES))
    return run, seen, row, best


def test_validation_plays_every_candidate_on_each_cases_validation_seeds(validated):
    """One play: per case, every candidate root-major on the case's row of the validation
    stream's generation-0 seeds (validation.episodes of them, not evaluation's), task index
    after the training tasks, no capture."""
    run, seen, _, _ = validated
    (jobs,) = seen
    seeds = streams.episode_seeds(7, "validation", 0, 3, 3)
    assert jobs.roots.tolist() == [r for _ in range(3) for r in CANDIDATES for _ in range(3)]
    assert jobs.seeds.tolist() == [s for c in range(3) for _ in CANDIDATES for s in seeds[c]]
    assert jobs.tasks.tolist() == [2 + c for c in range(3) for _ in range(9)]
    assert jobs.capture.tolist() == [-1] * 27


def test_validation_row_holds_the_best_mean_and_its_sections_of_each_case(validated):
    """Each case: the highest mean return over the candidates and the mean sections of
    that root (not the most sections); nothing else in the row."""
    _, _, row, _ = validated
    assert row == {"valid_wall": 3.0, "valid_sections_wall": pytest.approx(5 / 3),
                   "valid_down": 5.0, "valid_sections_down": pytest.approx(1 / 3),
                   "valid_mixed": 2.0, "valid_sections_mixed": 1.0}
    assert all(type(v) is float for v in row.values())


def test_validation_best_is_a_root_id_per_case_ties_to_the_first_candidate(validated):
    """best maps each case (in case order) to a root id; ties go to the earlier
    candidate in the order given (9 before 4 on down, 4 before 7 on mixed)."""
    _, _, _, best = validated
    assert list(best.items()) == [("wall", 4), ("down", 9), ("mixed", 4)]
    assert all(type(v) is int for v in best.values())


# ------------------------------------------------------------------------ runs
def _obs(seeds, tasks, n_obs):
    k = np.arange(n_obs)
    return np.sin(np.outer(np.asarray(seeds) % 1000, k + 1) * 0.01 + np.asarray(tasks)[:, None])


def stand_in_outcome(policy, roots, seeds, tasks, n_obs):
    """The stand-in's (returns, sections): the agent's action component ``task %
    n_actions`` on an observation made of the seed and task; sections (seed + task) % 5."""
    roots = np.asarray(roots, np.int32)
    tasks = np.asarray(tasks)
    if len(roots) == 0:
        return np.zeros(0), np.zeros(0, np.int32)
    acts = policy.act(roots, _obs(seeds, tasks, n_obs))
    picked = acts[np.arange(len(roots)), tasks % acts.shape[1]]
    returns = np.where(np.isfinite(picked), picked, 0.0)
    return returns, ((np.asarray(seeds) + tasks) % 5).astype(np.int32)


class StandIn:
    """An evaluator without physics (see :func:`stand_in_outcome`); it records its jobs."""

    last_run: dict = {}

    def __init__(self, n_obs, options):
        self.n_obs, self.options, self.jobs = n_obs, options, []

    def run(self, policy, jobs):
        self.jobs.append(jobs)
        n = len(jobs)
        returns, sections = stand_in_outcome(policy, jobs.roots, jobs.seeds, jobs.tasks,
                                             self.n_obs)
        return Results(returns, np.full(n, 5, np.int32), np.full((n, self.n_obs), np.nan),
                       sections, np.full(n, 5, np.int64))

    def close(self):
        pass


PROBE = np.random.default_rng(5).normal(size=(16, 19)) * 3


@pytest.fixture
def spied(monkeypatch):
    """Patch the run's evaluator (StandIn), selection and validation to record what they
    see; validations[i]: generation, candidates, row, best, the hand expectation, each
    candidate's actions on PROBE and the selection outcome of that generation."""
    from matpg.envs.batch import env_sizes

    made, outcomes, validations = [], [], []

    def make(spec, options, *args, **kwargs):
        made.append(StandIn(env_sizes(spec)[0], list(options)))
        return made[-1]

    real_select, real_validate = train_module.select, Run._validate

    def select(cfg, pop, roots, scores, rng):
        out = real_select(cfg, pop, roots, scores, rng)
        g = pop.graph
        n = g.n_vertices
        outcomes.append({"generation": pop.generation, "roots": roots.copy(), "outcome": out,
                         "kind": g.kind[:n].copy(), "n_edges": g.n_edges[:n].copy(),
                         "edge_target": g.edge_target[:n].copy(),
                         "edge_program": g.edge_program[:n].copy()})
        return out

    def validate(self, evaluator, policy, candidates):
        candidates = np.array(candidates, copy=True)
        row, best = real_validate(self, evaluator, policy, candidates)
        validations.append({
            "generation": self.pop.generation, "candidates": candidates, "row": row,
            "best": best, "expected": _expected(self.cfg, policy, candidates,
                                                len(self.tasks), [c.name for c in self.cases],
                                                self.n_obs),
            "acts": {int(c): policy.act(np.full(len(PROBE), c, np.int32),
                                        PROBE[:, :self.n_obs]) for c in candidates},
            "reachable": {name: reachable(self.pop, root).tolist()
                          for name, root in best.items()},
            "scores": {int(c): (self.pop.score_sum[c].copy(), int(self.pop.score_count[c]))
                       for c in candidates},
            "selection": outcomes[-1]})
        return row, best

    monkeypatch.setattr(train_module, "make_evaluator", make)
    monkeypatch.setattr(train_module, "select", select)
    monkeypatch.setattr(Run, "_validate", validate)
    return {"made": made, "validations": validations}


def _expected(cfg, policy, candidates, n_tasks, case_names, n_obs):
    """The validation row and best roots the stand-in implies, by hand: each case c plays
    the validation stream's generation-0 seeds of row c as task n_tasks + c."""
    n_ep = cfg.validation.episodes
    seeds = streams.episode_seeds(cfg.seed, "validation", 0, len(case_names), n_ep)
    row, best = {}, {}
    for c, name in enumerate(case_names):
        means, sections = [], []
        for root in candidates:
            r, s = stand_in_outcome(policy, [root] * n_ep, seeds[c], [n_tasks + c] * n_ep,
                                    n_obs)
            means.append(sum(r.tolist()) / n_ep)
            sections.append(sum(s.tolist()) / n_ep)
        b = max(range(len(candidates)), key=lambda i: (means[i], -i))  # first of the best
        row[f"valid_{name}"], row[f"valid_sections_{name}"] = means[b], sections[b]
        best[name] = int(candidates[b])
    return row, best


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _same_agent(path, validation, case, n_obs):
    """The champion file reloads to an agent acting as the validation's expected best
    root of ``case`` on PROBE, with that root's recorded score."""
    root = validation["expected"][1][case]
    champ = load_champion(path)
    got = champ.policy.act(np.full(len(PROBE), champ.root, np.int32), PROBE[:, :n_obs])
    np.testing.assert_array_equal(got, validation["acts"][root])
    score_sum, score_count = validation["scores"][root]
    assert champ.population.score_sum[champ.root].tolist() == score_sum.tolist()
    assert int(champ.population.score_count[champ.root]) == score_count > 0


@pytest.mark.parametrize("every, generations, at", [(1, 3, [0, 1, 2]), (2, 4, [0, 2, 3]),
                                                    (4, 6, [0, 4, 5]), (9, 2, [0, 1])])
def test_validation_runs_at_every_vth_generation_from_0_and_at_the_last(
        tiny, tmp_path, spied, monkeypatch, every, generations, at):
    """Validation (and a champion) at generations g % every == 0 and the last; other
    rows have empty valid_* cells and valid_seconds 0."""
    saved = []
    real = train_module.save_champion
    monkeypatch.setattr(train_module, "save_champion",
                        lambda path, pop, root, cfg, gen, *a: (
                            saved.append((Path(path).name, gen)),
                            real(path, pop, root, cfg, gen, *a)))
    cfg = load_config(tiny, {"generations": generations, "validation.every": every})
    train(cfg, tmp_path / "run", progress=False)
    assert [v["generation"] for v in spied["validations"]] == at
    assert saved == [("champion.npz", g) for g in at]
    rows = _csv(tmp_path / "run" / "metrics.csv")
    assert [int(r["generation"]) for r in rows] == list(range(generations))
    for r in rows:
        if int(r["generation"]) in at:
            assert r["valid_main"] != "" and r["valid_sections_main"] != ""
            assert float(r["valid_seconds"]) >= 0
        else:
            assert (r["valid_main"], r["valid_sections_main"]) == ("", "")
            assert float(r["valid_seconds"]) == 0.0


def test_a_stop_before_the_last_generation_is_no_last_validation(tiny, tmp_path, spied):
    """The last generation is the config's, not the last of a call: a run stopped after
    generation 1 of 4 (every 10) validates at 0, then at 3 when resumed."""
    cfg = load_config(tiny, {"generations": 4, "validation.every": 10})
    out = tmp_path / "run"
    train(cfg, out, progress=False, stop_after=2)
    assert [v["generation"] for v in spied["validations"]] == [0]
    with np.load(out / "champion.npz") as z:
        assert int(z["generation"]) == 0
    train(cfg, out, progress=False)
    assert [v["generation"] for v in spied["validations"]] == [0, 3]
    rows = _csv(out / "metrics.csv")
    assert [r["valid_main"] != "" for r in rows] == [True, False, False, True]


def test_a_plain_runs_validation_is_the_stand_ins_best_and_its_champion_that_root(
        tiny, tmp_path, spied):
    """Each validation's row and best are those computed by hand from the stand-in; the
    metrics row holds them; champion.npz (and no champions/ folder: one case) reloads to
    the best root's agent of the last validation, with the run's sizes, generation and
    config, and no behavioural archive."""
    cfg = load_config(tiny, {"generations": 3, "validation.every": 2,
                             "validation.episodes": 3})
    out = tmp_path / "run"
    train(cfg, out, progress=False)
    vals = spied["validations"]
    assert [v["generation"] for v in vals] == [0, 2]
    rows = _csv(out / "metrics.csv")
    for v in vals:
        want_row, want_best = v["expected"]
        assert v["best"] == want_best
        assert v["row"] == pytest.approx(want_row, rel=1e-12, abs=1e-12)
        written = rows[v["generation"]]
        for k, value in want_row.items():
            assert float(written[k]) == pytest.approx(value, rel=1e-12, abs=1e-12), k
    last = vals[-1]
    assert not (out / "champions").exists()
    _same_agent(out / "champion.npz", last, "main", 17)
    with np.load(out / "champion.npz") as z:
        assert (int(z["generation"]), int(z["n_obs"]), int(z["n_actions"])) == (2, 17, 6)
        assert str(z["config_yaml"]) == (out / "config.yaml").read_text() == dump_config(cfg)
        assert not [k for k in z.files if k.startswith("archive_")]
    champ = load_champion(out / "champion.npz")
    assert champ.generation == 2 and champ.config == cfg


def test_the_evaluator_gets_the_training_tasks_then_the_validation_cases(tmp_path, spied):
    cfg = _obstacles([0, 1], generations=1)
    train(cfg, tmp_path / "run", progress=False, share=False)
    (standin,) = spied["made"]
    assert standin.options == [_single(0), _single(1), _single(0), _single(1),
                               {"obstacles": [0, 1]}]


def test_validation_seeds_are_the_same_fixed_episodes_at_every_validation(tiny, tmp_path,
                                                                          spied):
    """Every validation plays the validation stream's generation-0 seeds (fixed), the one
    case as task 1 (after the one training task)."""
    cfg = load_config(tiny, {"generations": 3, "validation.every": 1,
                             "validation.episodes": 3})
    train(cfg, tmp_path / "run", progress=False, share=False)
    (standin,) = spied["made"]
    valid = [j for j in standin.jobs if len(j) and (j.tasks >= 1).all()]
    train_jobs = [j for j in standin.jobs if len(j) and (j.tasks == 0).all()]
    assert len(valid) == 3 and len(train_jobs) == 3
    want = streams.episode_seeds(3, "validation", 0, 1, 3)[0].tolist()
    for j, v in zip(valid, spied["validations"], strict=True):
        assert j.seeds.tolist() == want * len(v["candidates"])
        assert (j.tasks == 1).all() and (j.capture == -1).all()


def test_tournament_validation_candidates_are_the_elites_and_winners(tiny, tmp_path, spied):
    """The tiny MAPLE tournament run validates the roots left once the deleted roots (the
    losers) are gone: elites and winners (the parents), ascending, fewer than all roots."""
    train(load_config(tiny, {"generations": 2}), tmp_path / "run", progress=False)
    for v in spied["validations"]:
        out = v["selection"]["outcome"]
        parents = np.unique(np.concatenate(list(out.parent_pool.values())))
        assert v["candidates"].tolist() == parents.tolist()
        assert 0 < len(parents) < len(v["selection"]["roots"])
        assert not set(v["candidates"].tolist()) & (set(out.removed.tolist())
                                                     - set(parents.tolist()))


def _left_after(sel) -> list[int]:
    """By hand: the vertices with no edge from a team that is not removed, among the
    roots and the teams, the removed ones excepted."""
    removed = set(sel["outcome"].removed.tolist())
    kind, n_edges, targets = sel["kind"], sel["n_edges"], sel["edge_target"]
    n = len(kind)
    before, after = np.zeros(n, int), np.zeros(n, int)
    for v in range(n):
        if kind[v] == TEAM_VERTEX:
            for t in targets[v, :n_edges[v]]:
                before[t] += 1
                after[t] += v not in removed
    return [v for v in range(n) if v not in removed and after[v] == 0
            and (before[v] == 0 or kind[v] == TEAM_VERTEX)]


def _reached(sel, root) -> tuple[list[int], int]:
    """By hand: the vertices below ``root`` (ascending) and how many distinct programs
    their edges hold."""
    kind, n_edges, targets, programs = (sel["kind"], sel["n_edges"], sel["edge_target"],
                                        sel["edge_program"])
    seen, todo = {root}, [root]
    while todo:
        v = todo.pop()
        if kind[v] == TEAM_VERTEX:
            for t in targets[v, :n_edges[v]].tolist():
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
    used = {p for v in seen for p in programs[v, :n_edges[v]].tolist()}
    return sorted(seen), len(used)


def _obstacle_run(tmp_path, spied, obstacles, **sets):
    cfg = _obstacles(obstacles, seed=7, **{"generations": 2, "validation.every": 1,
                                           "validation.episodes": 3, "graph.n_roots": 18,
                                           "selection.survivor_fraction": 0.5, **sets})
    out = tmp_path / "run"
    train(cfg, out, progress=False, share=False)
    return out, spied["validations"]


def test_two_obstacles_champions_are_each_cases_best_and_champion_npz_the_mixed_one(
        tmp_path, spied):
    """Lexicase MATPG on two obstacles: each validation is the stand-in's hand-computed
    one on the cases wall, down, mixed; the candidates are the roots left after removal
    (survivors and teams left without incoming edges); champions/<case>.npz reload to
    each case's best root of the last validation, champion.npz to the mixed case's."""
    out, vals = _obstacle_run(tmp_path, spied, [0, 1])
    assert [v["generation"] for v in vals] == [0, 1]
    rows = _csv(out / "metrics.csv")
    for v in vals:
        want_row, want_best = v["expected"]
        assert list(v["best"]) == ["wall", "down", "mixed"]
        assert v["best"] == want_best
        assert v["row"] == pytest.approx(want_row, rel=1e-12, abs=1e-12)
        for k, value in want_row.items():
            assert float(rows[v["generation"]][k]) == pytest.approx(value, rel=1e-12), k
        assert v["candidates"].tolist() == _left_after(v["selection"])
        assert set(v["selection"]["outcome"].survivors.tolist()) <= set(
            v["candidates"].tolist())
    last = vals[-1]
    acts, best = last["acts"], last["expected"][1]
    # the bests act differently, so each file tells which root it holds
    assert not np.array_equal(acts[best["mixed"]], acts[best["wall"]])
    assert not np.array_equal(acts[best["mixed"]], acts[best["down"]])
    assert sorted(p.name for p in (out / "champions").iterdir()) == [
        "down.npz", "mixed.npz", "wall.npz"]
    for case in ("wall", "down", "mixed"):
        _same_agent(out / "champions" / f"{case}.npz", last, case, 19)
        vertices, n_programs = _reached(last["selection"], best[case])
        assert last["reachable"][case] == vertices
        with np.load(out / "champions" / f"{case}.npz") as z:
            assert (int(z["generation"]), int(z["n_obs"]), int(z["n_actions"])) == (1, 19, 6)
            assert len(z["vertex_kind"]) == len(vertices)  # the agent's vertices alone
            assert len(z["program_start"]) == n_programs  # and their programs
    assert max(len(_reached(last["selection"], b)[0]) for b in best.values()) > 1
    _same_agent(out / "champion.npz", last, "mixed", 19)


def test_two_obstacles_train_max_per_task_is_each_tasks_best_score(tmp_path, spied):
    """train_max_<task>: the best root's score on that task (the score file's column)."""
    out, _ = _obstacle_run(tmp_path, spied, [0, 1], generations=1)
    (row,) = _csv(out / "metrics.csv")
    scores = np.load(out / "scores" / "gen_00000.npy")
    assert scores.shape[1] == 2 and scores[:, 0].max() != scores[:, 1].max()
    assert float(row["train_max_wall"]) == scores[:, 0].max()
    assert float(row["train_max_down"]) == scores[:, 1].max()


def test_one_obstacle_champion_is_its_cases_best_and_there_is_no_champions_folder(
        tmp_path, spied):
    out, vals = _obstacle_run(tmp_path, spied, [1], generations=1)
    (v,) = vals
    assert list(v["best"]) == ["down"] and v["best"] == v["expected"][1]
    assert not (out / "champions").exists()
    _same_agent(out / "champion.npz", v, "down", 19)
    (row,) = _csv(out / "metrics.csv")
    assert "valid_mixed" not in row
    assert float(row["valid_down"]) == pytest.approx(v["expected"][0]["valid_down"],
                                                     rel=1e-12)


class _Rows:
    """An observer keeping each generation's row."""

    def __init__(self):
        self.rows = []

    def start(self, run, first):
        pass

    def generation(self, run, row):
        self.rows.append(dict(row))


@pytest.mark.parametrize("obstacles", [None, [0, 1]])
def test_a_generations_row_holds_the_metric_columns_valid_cases_only_when_validated(
        tiny, tmp_path, spied, obstacles):
    """The row of a generation holds exactly the metrics.csv columns, without the
    valid_<case> ones on a generation without validation (one task: no train_max_*)."""
    sets = {"generations": 3, "validation.every": 2}
    cfg = load_config(tiny, sets) if obstacles is None else _obstacles(obstacles, **sets)
    run, seen = Run(cfg, tmp_path / "run", share=False), _Rows()
    run.run(progress=False, observer=seen)
    columns = run.metric_columns
    per_case = {c for c in columns if c.startswith("valid_") and c != "valid_seconds"}
    assert [set(r) for r in seen.rows] == [set(columns), set(columns) - per_case,
                                           set(columns)]
