"""Study rules (``matpg.evolve.study``): the grid and its folder names, which runs are chosen
and where they play, and the study's bookkeeping of its runs."""

import threading
from pathlib import Path
from types import SimpleNamespace

import pytest

from matpg.config import ConfigError
from matpg.evolve import study
from matpg.evolve.study import (
    StudyProgress,
    chosen_runs,
    default_runs_at_once,
    load_study,
    run_study,
)
from tests.helpers import TINY

OBSTACLES = Path(__file__).resolve().parents[2] / "experiments" / "obstacles"


def _study(tmp_path, text, name="grid"):
    (tmp_path / "tiny.yaml").write_text(TINY)
    (tmp_path / "other.yaml").write_text(TINY.replace("name: tiny", "name: other"))
    (tmp_path / "obst.yaml").write_text(
        f"base: {OBSTACLES / 'smoke_tourn_maple.yaml'}\nname: obst\n")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def test_runs_are_configs_then_subsets_then_seeds_with_their_folder_names(tmp_path):
    path = _study(tmp_path, "name: g\nconfigs: [tiny.yaml, other.yaml]\nseeds: [0, 2]\n"
                            "out: res/g\n")
    name, runs, out = load_study(path)
    assert name == "g" and out == Path("res/g")
    assert [r.out for r in runs] == [Path("res/g") / n for n in
                                     ("tiny_s0", "tiny_s2", "other_s0", "other_s2")]
    assert [(r.config.name, r.config.seed) for r in runs] == [
        ("tiny", 0), ("tiny", 2), ("other", 0), ("other", 2)]


def test_obstacle_subsets_of_other_sizes_are_named_by_their_size(tmp_path):
    path = _study(tmp_path, "configs: [obst.yaml]\nobstacles: [[0, 1], [0, 1, 4]]\n"
                            "seeds: [1, 0]\n")
    name, runs, out = load_study(path)
    assert name == "grid" and out == Path("results") / "grid"  # the file's stem
    assert [r.out.name for r in runs] == ["obst_2obs_s1", "obst_2obs_s0", "obst_3obs_s1",
                                          "obst_3obs_s0"]
    assert [list(r.config.env.obstacles) for r in runs] == [[0, 1]] * 2 + [[0, 1, 4]] * 2


def test_obstacle_subsets_of_one_size_are_named_by_their_indices(tmp_path):
    path = _study(tmp_path, "configs: [obst.yaml]\nobstacles: [[0, 1], [4, 2], [0, 1, 3]]\n"
                            "seeds: [5]\n")
    _, runs, _ = load_study(path)
    assert [r.out.name for r in runs] == ["obst_obs01_s5", "obst_obs42_s5", "obst_obs013_s5"]
    single = _study(tmp_path, "configs: [obst.yaml]\nobstacles: [[3], [0]]\nseeds: [0]\n",
                    "single")
    assert [r.out.name for r in load_study(single)[1]] == ["obst_obs3_s0", "obst_obs0_s0"]


def test_the_set_overrides_reach_every_run_and_the_seeds_win(tmp_path):
    path = _study(tmp_path, "configs: [tiny.yaml]\nseeds: [4, 6]\n"
                            "set: {graph.n_roots: 14, seed: 99, evaluation.workers: 0}\n")
    _, runs, _ = load_study(path)
    assert [(r.config.seed, r.config.graph.n_roots, r.config.evaluation.workers)
            for r in runs] == [(4, 14, 0), (6, 14, 0)]
    assert [r.out.name for r in runs] == ["tiny_s4", "tiny_s6"]


@pytest.mark.parametrize("text,words", [
    ("configs: [tiny.yaml]\nseeds: [0]\nextra: 1\n", "extra: unknown key"),
    ("configs: []\nseeds: [0]\n", "configs: expected a non-empty list"),
    ("configs: tiny.yaml\nseeds: [0]\n", "configs: expected a non-empty list"),
    ("configs: [tiny.yaml]\n", "seeds: expected a non-empty list"),
    ("configs: [tiny.yaml]\nseeds: [0]\nobstacles: []\n", "obstacles: expected a list"),
    ("configs: [tiny.yaml]\nseeds: [0]\nset: {graph.n_roots: -3}\n", "(tiny.yaml): "),
])
def test_a_bad_study_file_names_itself_and_its_key(tmp_path, text, words):
    path = _study(tmp_path, text)
    with pytest.raises(ConfigError) as e:
        load_study(path)
    assert str(e.value).startswith(str(path)) and words in str(e.value)


def test_a_missing_config_file_is_named(tmp_path):
    path = _study(tmp_path, "configs: [missing.yaml]\nseeds: [0]\n")
    with pytest.raises(ConfigError, match="missing.yaml: no such config file"):
        load_study(path)


# ------------------------------------------------------------------------ where runs play
def _runs(*executors):
    return [SimpleNamespace(config=SimpleNamespace(evaluation=SimpleNamespace(executor=e)),
                            out=Path(f"r{i}")) for i, e in enumerate(executors)]


@pytest.mark.parametrize("executors,executor,pool,on_ray", [
    (("ray", "ray"), None, None, True),
    (("ray", "processes"), None, None, False),
    (("processes",), None, None, False),
    (("processes",), "ray", None, True),
    (("ray", "ray"), "processes", None, False),
    (("processes",), "processes", object(), True),   # a pool is Ray-style
])
def test_a_study_plays_on_ray_when_told_or_when_every_config_says_so(executors, executor,
                                                                     pool, on_ray):
    assert study._on_ray(_runs(*executors), executor, pool) is on_ray


@pytest.fixture
def checked(monkeypatch):
    calls = []
    monkeypatch.setattr("matpg.evaluate.pool.check_local_workers",
                        lambda workers, key="--workers": calls.append((workers, key)))
    return calls


def test_chosen_runs_filter_by_folder_name_and_check_local_workers(tmp_path, checked):
    path = _study(tmp_path, "configs: [tiny.yaml, other.yaml]\nseeds: [0, 1]\n"
                            "set: {evaluation.workers: 2}\n")
    _, runs, _ = load_study(path)
    assert [r.out.name for r in chosen_runs(path, runs, only="_s1")] == ["tiny_s1", "other_s1"]
    assert checked == [(2, "tiny_s1: evaluation.workers"), (2, "other_s1: evaluation.workers")]
    checked.clear()
    assert len(chosen_runs(path, runs, workers=1)) == 4
    assert checked == [(1, "--workers")]
    checked.clear()
    chosen_runs(path, runs, executor="ray", workers=99)  # a cluster counts its own
    assert checked == []
    with pytest.raises(ConfigError, match=r"--only '9obs': matches none of the 4 run folders"
                       ) as e:
        chosen_runs(path, runs, only="9obs")
    assert "tiny_s0" in str(e.value)


def test_a_local_study_trains_the_chosen_runs_one_after_the_other(tmp_path, monkeypatch):
    path = _study(tmp_path, "configs: [tiny.yaml, other.yaml]\nseeds: [0, 1]\n"
                            f"out: {tmp_path / 'out'}\n")
    calls = []

    def train(cfg, out, **kwargs):
        calls.append((cfg.name, cfg.seed, out.name, kwargs))
        return out

    monkeypatch.setattr("matpg.evolve.train.train", train)
    got = run_study(path, workers=1, progress=False, only="other", share=False,
                    executor="processes", allow_version_change=True)
    assert got == [tmp_path / "out" / "other_s0", tmp_path / "out" / "other_s1"]
    assert [c[:3] for c in calls] == [("other", 0, "other_s0"), ("other", 1, "other_s1")]
    assert calls[0][3] == {"workers": 1, "progress": False, "share": False,
                           "executor": "processes", "allow_version_change": True}
    assert run_study(path, only="nothing", progress=False) == []


@pytest.mark.parametrize("actors,runs,at_once", [
    (1, 5, 2), (8, 5, 2), (16, 5, 2), (17, 5, 3), (24, 10, 3), (64, 5, 5), (64, 1, 1),
    (0, 3, 2), (100, 20, 13)])
def test_runs_at_once_are_one_per_8_actors_at_least_2_at_most_the_runs(actors, runs,
                                                                       at_once):
    assert default_runs_at_once(actors, runs) == at_once


# ------------------------------------------------------------------------ StudyProgress
def _run(name, generations=3, cases=("wall", "mixed")):
    return SimpleNamespace(out=Path("study") / name, cfg=SimpleNamespace(generations=generations),
                           cases=[SimpleNamespace(name=c) for c in cases])


def test_the_study_display_counts_runs_done_and_running_and_the_best_scores():
    runs = [SimpleNamespace(out=Path(n), config=SimpleNamespace(generations=3))
            for n in ("a", "b", "c")]
    pool = SimpleNamespace(steps=0, busy_s=0.0, capacity_s=0.0, utilization=0.5,
                           n_workers=4, counts={"lost": 0, "requeued": 0})
    display = StudyProgress("s", runs, pool, at_once=2, enabled=False)
    a, b, c = _run("a"), _run("b"), _run("c")
    display.start(c, 3)   # c is finished already
    display.start(a, 0)
    display.start(b, 1)
    assert display.finished == {"c"} and display.running == {"a", "b"}
    assert display.peak_running == 2 and display.done == {"c": 3, "a": 0, "b": 1}
    display.generation(a, {"generation": 0, "train_max": 5.0, "valid_mixed": 1.0,
                           "valid_wall": 9.0})
    display.generation(a, {"generation": 1, "train_max": 4.0})
    display.generation(b, {"generation": 1, "train_max": 7.0, "valid_mixed": 3.0})
    display.generation(b, {"generation": 2, "train_max": 6.0, "valid_mixed": 2.0})
    assert display.best_train == {"a": 5.0, "b": 7.0}
    assert display.best_valid == {"a": 1.0, "b": 3.0}  # the last case's (mixed)
    assert display.done == {"c": 3, "a": 2, "b": 3}
    assert display.finished == {"b", "c"} and display.running == {"a"}
    s = display.summary()
    assert (s["runs"], s["finished"], s["at_once"], s["peak_running"], s["actors"]) == (
        3, 2, 2, 2, 4)


def test_a_stopped_study_stops_each_run_after_its_generation():
    runs = [SimpleNamespace(out=Path("a"), config=SimpleNamespace(generations=3))]
    pool = SimpleNamespace(steps=0, busy_s=0.0, capacity_s=0.0)
    stop = threading.Event()
    display = StudyProgress("s", runs, pool, at_once=1, enabled=False).watching(stop)
    a = _run("a")
    display.start(a, 0)
    display.generation(a, {"generation": 0, "train_max": 1.0})
    stop.set()
    with pytest.raises(study._Stopped):
        display.generation(a, {"generation": 1, "train_max": 1.0})
    assert display.done["a"] == 2  # counted before it stops
