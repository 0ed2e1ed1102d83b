"""How the CLI reads the names a user gives (``matpg.cli``): obstacle names and indices,
file suffixes, formats, grounds, executors, tasks, --only selectors and run folder
names. Each rule: what is accepted (in any case, with spaces, in order, once), and the
one-line error with exit code 2 that names what was expected. The expensive work behind
a command (training, benchmarks, rendering, reports) is replaced by recorders."""

import json
import os
from pathlib import Path

import pandas as pd
import pytest
import typer

from matpg.cli.common import check_executor, fail, obstacle_list, run_errors, user_errors
from matpg.config import ConfigError, config_from_dict, load_config
from matpg.run_folder import RunFolderError
from tests.helpers import TINY, cli_ok, one_line_error
from tests.helpers import run_cli as _run

ROOT = Path(__file__).resolve().parents[2]
OBSTACLES = ROOT / "experiments" / "obstacles"
HURDLE = OBSTACLES / "hurdle.yaml"
KNOWN = "0 wall, 1 down, 2 jump, 3 stairs, 4 maze"


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _obstacle_cfg():
    return config_from_dict({"env": {"id": "Obstacles/HalfCheetahObstacles-v0",
                                     "obstacles": [0, 1]}})


def _exit(call, capsys):
    """The exit code of ``call()`` (which must exit) and what it wrote on stderr."""
    with pytest.raises(typer.Exit) as e:
        call()
    return e.value.exit_code, capsys.readouterr().err


# ---------------------------------------------------------------- one-line errors (common)
def test_fail_prints_error_colon_message_and_exits_2(capsys):
    """fail: ``error: MESSAGE`` on stderr, exit code 2."""
    assert _exit(lambda: fail("--x: bad"), capsys) == (2, "error: --x: bad\n")


@pytest.mark.parametrize("error,line", [
    (ConfigError("seed: expected an integer"), "error: seed: expected an integer\n"),
    (RunFolderError("r: another configuration"), "error: r: another configuration\n"),
    (OSError(13, "Permission denied", "out/x.csv"),
     "error: cannot use out/x.csv: Permission denied\n"),
    (OSError("disk gone"), "error: disk gone\n"),
])
def test_user_errors_turn_user_mistakes_into_one_line(error, line, capsys):
    """user_errors: a config or run-folder error is its message; an OSError names the
    file and the reason (or is its message without a file)."""
    def call():
        with user_errors():
            raise error
    assert _exit(call, capsys) == (2, line)


def test_run_errors_say_how_to_resume_lost_workers_with_exit_1(capsys):
    """run_errors: lost workers exit with 1 and say to run the command again; a user
    mistake is still exit code 2."""
    from matpg.evaluate.processes import WorkerError

    def lost():
        with run_errors():
            raise WorkerError("every worker died")

    def mistake():
        with run_errors():
            raise ConfigError("bad")
    assert _exit(lost, capsys) == (
        1, "error: every worker died; run the same command again to resume\n")
    assert _exit(mistake, capsys) == (2, "error: bad\n")


def test_other_errors_are_not_swallowed():
    """user_errors catches user mistakes only: a bug stays an exception."""
    with pytest.raises(KeyError), user_errors():
        raise KeyError("bug")


# ---------------------------------------------------------------------------- executors
@pytest.mark.parametrize("executor,address,chosen", [
    (None, None, None), ("processes", None, "processes"), ("ray", None, "ray"),
    (None, "10.0.0.1:6379", "ray"), ("ray", "10.0.0.1:6379", "ray")])
def test_executor_is_processes_or_ray_and_an_address_means_ray(executor, address, chosen):
    """--executor: processes or ray (None: the config's); --address alone means Ray."""
    assert check_executor(executor, address) == chosen


@pytest.mark.parametrize("executor,address,words", [
    ("threads", None, "--executor: must be processes or ray, found 'threads'"),
    ("", None, "found ''"),
    ("processes", "10.0.0.1:6379", "--address: a Ray cluster's address needs --executor ray"),
])
def test_an_unknown_executor_or_an_address_for_processes_is_refused(executor, address, words,
                                                                    capsys):
    """An executor not named processes or ray, or an address for processes: exit 2."""
    code, err = _exit(lambda: check_executor(executor, address), capsys)
    assert code == 2 and words in err and len(err.splitlines()) == 1


# ------------------------------------------------------------------------ obstacle_list
@pytest.mark.parametrize("text,indices", [
    ("wall", [0]), ("MAZE", [4]), ("Stairs,jump", [3, 2]), ("4", [4]), ("0", [0]),
    ("\tdown ,  2 ", [1, 2]), ("1,wall,4", [1, 0, 4]), ("04", [4]),
])
def test_obstacle_list_takes_names_in_any_case_and_indices(text, indices):
    """--obstacles: comma-separated names (any case, spaces around) or indices 0..n-1, in
    the order given."""
    assert obstacle_list(text, _obstacle_cfg()) == indices


@pytest.mark.parametrize("text,words", [
    ("wall,tree", f"--obstacles: expected comma-separated indices or names ({KNOWN}), "
                  "found 'wall,tree'"),
    ("0,,1", "found '0,,1'"),
    ("wal", "found 'wal'"),
    ("5", f"--obstacles: no obstacle 5 (indices 0..4: {KNOWN})"),
    ("-1", "no obstacle -1 (indices 0..4"),
    ("2,9", "no obstacle 9"),
])
def test_obstacle_list_names_the_known_obstacles_when_refusing(text, words, capsys):
    """An unknown name or an index outside 0..n-1: one line naming every known obstacle."""
    code, err = _exit(lambda: obstacle_list(text, _obstacle_cfg()), capsys)
    assert code == 2 and words in err and len(err.splitlines()) == 1


def test_a_champions_own_obstacles_are_named_after_the_built_in_ones(capsys):
    """A config's obstacle file adds names at 5, 6, ...: taken by name or index."""
    cfg = load_config(OBSTACLES / "smoke_hurdle.yaml")
    assert obstacle_list("Hurdle, 5,wall", cfg) == [5, 5, 0]
    code, err = _exit(lambda: obstacle_list("6", cfg), capsys)
    assert code == 2 and f"no obstacle 6 (indices 0..5: {KNOWN}, 5 hurdle)" in err


def test_obstacles_of_a_champion_without_obstacles_are_refused(capsys):
    """--obstacles for a plain environment's champion: its env has no obstacles."""
    import yaml

    cfg = config_from_dict(yaml.safe_load(TINY))
    code, err = _exit(lambda: obstacle_list("0", cfg), capsys)
    assert code == 2
    assert err == "error: --obstacles: the champion's environment HalfCheetah-v5 has no " \
                  "obstacles\n"


@pytest.mark.parametrize("command", [
    ["evaluate", "{c}", "--episodes", "1"],
    ["show", "{c}"],
    ["render", "{c}", "--out", "v.mp4"],
    ["obstacles", "compare-ground", "{c}", "--episodes", "2"],
])
def test_every_command_reads_obstacles_the_same_way(command, champions, here):
    """evaluate, show, render and compare-ground check --obstacles against the champion's
    obstacles, with the same one-line error."""
    args = [a.format(c=champions["matpg"]) for a in command]
    one_line_error(_run(*args, "--obstacles", "wall,Tree"),
                   "--obstacles: expected comma-separated indices or names", KNOWN,
                   "'wall,Tree'")
    one_line_error(_run(*args, "--obstacles", "WALL,5"), "--obstacles: no obstacle 5")


def test_compare_ground_plays_the_obstacles_and_ground_named(champions, here, monkeypatch):
    """compare-ground: --obstacles by name or index, and --ground merged or plane."""
    import matpg.bench.ground_check as ground_check

    played = []

    def play(policy, root, spec, chosen, episodes, seed, other):
        played.append((chosen, episodes, seed, other))
        return pd.DataFrame({"x": [1]})
    monkeypatch.setattr(ground_check, "play_grounds", play)
    monkeypatch.setattr(ground_check, "compare_grounds", lambda rows: rows)
    monkeypatch.setattr(ground_check, "comparison_markdown", lambda table, source: source)
    result = cli_ok("obstacles", "compare-ground", champions["matpg"], "--obstacles",
                    " Maze,1 ,STAIRS", "--ground", "plane", "--episodes", "3", "--seed", "4")
    assert played == [([4, 1, 3], 3, 4, "plane")]
    assert "generation 3" in result.output
    cli_ok("obstacles", "compare-ground", champions["matpg"], "--episodes", "2")
    assert played[-1] == ([0, 1, 2, 3, 4], 2, 0, "merged")  # the defaults
    for ground in ("reference", "Plane", "flat"):
        one_line_error(_run("obstacles", "compare-ground", champions["matpg"], "--ground",
                            ground), "--ground: expected merged or plane", repr(ground))


# ----------------------------------------------------------------------- obstacles render
@pytest.fixture
def rendered(monkeypatch, here):
    """Calls of ``render_obstacles`` (catalogue names, indices) instead of drawing."""
    import obstacles.render

    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL", "egl"))
    calls = []

    def render(out, width, height, catalogue, indices):
        calls.append(([o.name for o in catalogue], indices))
        return [Path(out) / "x.png"]
    monkeypatch.setattr(obstacles.render, "render_obstacles", render)
    return calls


def test_obstacles_render_takes_names_in_any_case_and_indices(rendered):
    """obstacles render --obstacles: names (any case, spaces around) or indices; none
    given: every obstacle."""
    cli_ok("obstacles", "render", "--obstacles", " WALL ,3, Maze")
    cli_ok("obstacles", "render")
    cli_ok("obstacles", "render", "--obstacles", "4")
    assert [indices for _, indices in rendered] == [[0, 3, 4], None, [4]]
    assert rendered[0][0] == ["wall", "down", "jump", "stairs", "maze"]


def test_obstacles_render_adds_an_obstacle_files_names_from_5(rendered):
    """--obstacle-file's obstacles are named and numbered after the five built-in ones."""
    cli_ok("obstacles", "render", "--obstacle-file", HURDLE, "--obstacles", "HURDLE,5,down")
    assert rendered == [(["wall", "down", "jump", "stairs", "maze", "hurdle"], [5, 5, 1])]
    one_line_error(_run("obstacles", "render", "--obstacle-file", HURDLE, "--obstacles", "6"),
                   "--obstacles: no obstacle '6'", f"(known: {KNOWN}, 5 hurdle)")


@pytest.mark.parametrize("text,token", [("tree", "'tree'"), ("wall,-1", "'-1'"),
                                        ("1,,2", "''"), ("Wall,Trees ", "'trees'")])
def test_obstacles_render_names_the_bad_token_and_the_known_ones(rendered, text, token):
    """An unknown token (as read: stripped, lower case) is named with every known
    obstacle; nothing is drawn."""
    one_line_error(_run("obstacles", "render", "--obstacles", text),
                   f"--obstacles: no obstacle {token} (known: {KNOWN})")
    assert rendered == []


# ----------------------------------------------------------------------------- bench
@pytest.fixture
def benched(monkeypatch):
    import matpg.bench.throughput as throughput

    calls = []

    def bench(env, workers, seconds, sims, env_kwargs, single_model):
        calls.append((env, env_kwargs, single_model))
        return {"ok": 1}
    monkeypatch.setattr(throughput, "run_bench", bench)
    return calls


def test_bench_ground_is_one_of_the_obstacle_envs_grounds(benched):
    """bench --ground: reference, merged or plane, for the obstacle env (by default or by
    its id) only."""
    for ground in ("reference", "merged", "plane"):
        assert json.loads(cli_ok("bench", "--ground", ground, "--json").output) == {"ok": 1}
    cli_ok("bench", "--env", "Obstacles/HalfCheetahObstacles-v0", "--ground", "plane",
           "--single-model", "--json")
    assert benched == [(None, {"ground": g}, False) for g in ("reference", "merged", "plane")] \
        + [("Obstacles/HalfCheetahObstacles-v0", {"ground": "plane"}, True)]
    one_line_error(_run("bench", "--ground", "flat"),
                   "--ground: expected one of reference, merged, plane, found 'flat'")
    one_line_error(_run("bench", "--env", "HalfCheetah-v5", "--ground", "merged"),
                   "--ground: only for the obstacle env (Obstacles/HalfCheetahObstacles-v0), "
                   "not HalfCheetah-v5")
    one_line_error(_run("bench", "--env", "HalfCheetah-v5", "--single-model"),
                   "--single-model: only for the obstacle env")
    one_line_error(_run("bench", "--episodes", "3"), "--episodes: only with --instructions")
    cli_ok("bench", "--env", "HalfCheetah-v5", "--json")
    assert benched[-1] == ("HalfCheetah-v5", {}, False)


def test_bench_workers_0_is_all_cores_and_a_bad_env_is_one_line(monkeypatch):
    """bench --workers 0: every core this process may use; an env run_bench cannot make:
    ``--env ID: first line of the reason``."""
    import matpg.bench.throughput as throughput

    workers = []

    def bench(env, n, **kwargs):
        workers.append(n)
        if env == "Nope-v0":
            raise ValueError("no such env\nmore")
        return {}
    monkeypatch.setattr(throughput, "run_bench", bench)
    cli_ok("bench", "--workers", "0", "--json")
    cli_ok("bench", "--workers", "1", "--json")
    assert workers == [len(os.sched_getaffinity(0)), 1]
    result = _run("bench", "--env", "Nope-v0")
    one_line_error(result, "--env Nope-v0: no such env")
    assert "more" not in result.output


# ------------------------------------------------------------------- file names by suffix
def test_export_format_follows_the_suffix_in_any_case(champions, here):
    """export: --format python or c, else by --out's suffix (.py, .c, any case)."""
    cli_ok("export", champions["maple"], "--out", "A.PY")
    assert "def act" in (here / "A.PY").read_text()
    cli_ok("export", champions["maple"], "--out", "agent.C")
    assert "matpg_act" in (here / "agent.C").read_text()
    cli_ok("export", champions["maple"], "--out", "agent.txt", "--format", "c")
    assert "matpg_act" in (here / "agent.txt").read_text()
    cli_ok("export", champions["maple"], "--out", "b.c", "--format", "python")
    assert "def act" in (here / "b.c").read_text()


def test_export_format_gegelati_writes_a_graph_file(champions, here):
    """export --format gegelati: a Gegelati graph file, whatever --out's suffix."""
    result = cli_ok("export", champions["maple"], "--out", "agent.py", "--format", "gegelati")
    assert "Gegelati graph file" in result.output
    assert "def act" not in (here / "agent.py").read_text()


@pytest.mark.parametrize("args,found", [
    (["--out", "agent.txt"], "'agent.txt'"),
    (["--out", "a.py", "--format", "rust"], "'rust'"),
    (["--out", "a.py", "--format", "Python"], "'Python'"),
])
def test_export_names_the_formats_it_knows(champions, here, args, found):
    """An unknown format (or suffix): one line listing python, c, gegelati."""
    one_line_error(_run("export", champions["maple"], *args),
                   "--format: expected one of python, c, gegelati", found)


SUFFIXES = [  # (accepted, the later error it stops at, refused, its error, the file named)
    (["render", "none.npz", "--out", "V.MP4", "--steps", "0"], "--steps",
     ["render", "none.npz", "--out", "v.webm"], "--out: the video must end in .mp4 or .gif",
     "v.webm"),
    (["render", "none.npz", "--out", "v.Gif", "--steps", "0"], "--steps",
     ["render", "none.npz", "--out", "v.gif.txt"], "--out: the video", "v.gif.txt"),
    (["show", "none.npz", "--trace", "T.CSV", "--graph", "g.pdf"], "--graph",
     ["show", "none.npz", "--trace", "t.tsv"], "--trace: the decision trace is a CSV file",
     "t.tsv"),
    (["show", "none.npz", "--graph", "G.SVG"], "none.npz",
     ["show", "none.npz", "--graph", "g.pdf"], "--graph: the picture must end", "g.pdf"),
    (["show", "none.npz", "--graph", "g.Png"], "none.npz",
     ["show", "none.npz", "--graph", "g.jpg"], "--graph: the picture must end", "g.jpg"),
    (["import", "none.dot", "--task", "hopper", "--out", "A.NPZ"], "none.dot",
     ["import", "none.dot", "--task", "hopper", "--out", "a.npy"],
     "--out: a champion file ends in .npz", "a.npy"),
    (["evaluate", "none.npz", "--out", "r.Csv"], "none.npz",
     ["evaluate", "none.npz", "--out", "r.csv.gz"], "--out: the re-test table is a CSV",
     "r.csv.gz"),
]


@pytest.mark.parametrize("ok,later,bad,words,name", SUFFIXES,
                         ids=[f"{s[0][0]}-{s[4]}" for s in SUFFIXES])
def test_file_suffixes_are_read_in_any_case(here, ok, later, bad, words, name):
    """A suffix is checked in any case: the upper-case one passes its check (the command
    stops at a later one), another suffix is refused naming the file."""
    result = _run(*ok)
    one_line_error(result, later)
    assert words not in result.output, result.output
    one_line_error(_run(*bad), words, name)


# ----------------------------------------------------------------- tasks and inertia names
def test_config_from_gegelati_finds_the_task_in_the_file_or_folder_name(here):
    """from-gegelati: --task, else a task named in the file (``.hopper.``) or its folder."""
    (here / "walker2d").mkdir()
    for name in ("exported_params.hopper.json", "walker2d/exported_params.json",
                 "exported_params.json", "hopper_params.json"):
        (here / name).write_text("{}")
    cli_ok("config", "from-gegelati", "exported_params.hopper.json", "--out", "a.yaml")
    cli_ok("config", "from-gegelati", "walker2d/exported_params.json", "--out", "b.yaml")
    cli_ok("config", "from-gegelati", "exported_params.hopper.json", "--task", "ant",
           "--out", "c.yaml")
    plain = cli_ok("config", "from-gegelati", "hopper_params.json", "--out", "d.yaml")
    assert "no task named" in plain.output
    import yaml

    names = [yaml.safe_load((here / f).read_text())["name"]
             for f in ("a.yaml", "b.yaml", "c.yaml", "d.yaml")]
    assert names == ["gegelati_maple_hopper", "gegelati_maple_walker2d", "gegelati_maple_ant",
                     "gegelati_maple_task"]
    assert "Hopper" in yaml.safe_load((here / "a.yaml").read_text())["env"]["id"]


def test_gecco_agents_checks_every_task_and_the_inertia_name(here):
    """gecco-agents: every --task is one of the application's tasks; --capsule-inertia
    exact or mujoco210. Both good, the command goes on to the agents' folder."""
    one_line_error(_run("gecco-agents", "none", "--task", "hopper", "--task", "Walker2d"),
                   "--task: expected one of half_cheetah, hopper, walker2d", "'Walker2d'")
    one_line_error(_run("gecco-agents", "none", "--capsule-inertia", "mujoco200"),
                   "--capsule-inertia: expected one of exact, mujoco210, found 'mujoco200'")
    for inertia in ("exact", "mujoco210"):
        one_line_error(_run("gecco-agents", "none", "--task", "hopper", "--task", "ant",
                            "--capsule-inertia", inertia), "none: no such folder of agents")


# --------------------------------------------------------------------------------- stats
@pytest.fixture
def reported(monkeypatch):
    import matpg.analysis.report as report

    calls = []

    def write(folders, out, against, retests):
        calls.append(([str(f) for f in folders], str(out), against, [str(t) for t in retests]))
        return [Path(out) / "summary.md"]
    monkeypatch.setattr(report, "write_run_report", write)
    return calls


def test_stats_tells_tables_from_run_folders(here, reported):
    """stats: a .csv file (any case) is a re-test table; a folder with metrics.csv is a
    run, a folder of runs each of its runs by name; --against is passed on."""
    runs = ["study/c_s2", "study/a_s0", "study/d_s3", "study/b_s1"]  # made in no order
    for run in [*runs, "study/empty", "single"]:
        (here / run).mkdir(parents=True)
    for run in [*runs, "single"]:
        (here / run / "metrics.csv").write_text("")
    (here / "RETEST.CSV").write_text("")
    (here / "t.csv").write_text("")
    (here / "run.txt").write_text("")  # a file, not a table: given to the report as a run
    out = cli_ok("stats", "study", "RETEST.CSV", "single", "t.csv", "run.txt", "--out", "rep",
                 "--against", "Tourn. MAPLE").output
    assert reported == [(sorted(runs) + ["single", "run.txt"], "rep", "Tourn. MAPLE",
                         ["RETEST.CSV", "t.csv"])]
    assert out.splitlines() == [str(Path("rep") / "summary.md")]
    cli_ok("stats", "t.csv")
    assert reported[-1] == ([], "results/report", "Lexi. MATPG", ["t.csv"])


@pytest.mark.parametrize("error,code,line", [
    (ValueError("'t.csv: no column score'"), 2, "error: t.csv: no column score"),
    (KeyError("score"), 1, "error: the report failed: no key 'score'"),
])
def test_stats_report_failures_are_one_line(here, monkeypatch, error, code, line):
    """A bad table is exit code 2 with its message (quotes stripped); a KeyError is exit
    code 1 naming the key."""
    import matpg.analysis.report as report

    def write(*args, **kwargs):
        raise error
    monkeypatch.setattr(report, "write_run_report", write)
    (here / "t.csv").write_text("")
    result = _run("stats", "t.csv")
    assert result.exit_code == code and len(result.output.strip().splitlines()) == 1
    assert result.output.startswith(line), result.output


def test_stats_names_the_first_missing_path(here, reported):
    """A path that does not exist: one line naming the first one missing."""
    (here / "t.csv").write_text("")
    one_line_error(_run("stats", "t.csv", "gone", "gone2"), "gone: no such run folder")
    assert reported == []


# ----------------------------------------------------------------- run folders and --only
@pytest.fixture
def trained(monkeypatch, here):
    import matpg.evolve.train as train_module

    calls = []

    def train(cfg, out, **kwargs):
        calls.append((cfg.name, cfg.seed, cfg.generations, str(out)))
    monkeypatch.setattr(train_module, "train", train)
    (here / "tiny.yaml").write_text(TINY)
    return calls


def test_train_names_its_run_folder_after_the_config_and_seed(trained):
    """train: the run folder is results/<name>_s<seed> after --seed, --generations and
    --set (--seed wins over --set seed=; 0 is a value too), or --out."""
    assert cli_ok("train", "tiny.yaml", "--workers", "1").output.strip() == \
        f"run written to {Path('results/tiny_s3')}"
    cli_ok("train", "tiny.yaml", "--workers", "1", "--seed", "9", "--generations", "1",
           "--set", "name=other", "--set", "seed=4")
    cli_ok("train", "tiny.yaml", "--workers", "1", "--set", " seed = 5", "--out", "mine")
    cli_ok("train", "tiny.yaml", "--workers", "1", "--seed", "0")
    assert trained == [("tiny", 3, 2, "results/tiny_s3"), ("other", 9, 1, "results/other_s9"),
                       ("tiny", 5, 2, "mine"), ("tiny", 0, 2, "results/tiny_s0")]
    one_line_error(_run("train", "tiny.yaml", "--generations", "0"),
                   "generations: must be >= 1, found 0")  # 0 is applied too
    one_line_error(_run("train", "tiny.yaml", "--set", "seed"),
                   "--set seed: expected dotted.key=value")
    one_line_error(_run("train", "tiny.yaml", "--executor", "thread"),
                   "--executor: must be processes or ray, found 'thread'")
    assert len(trained) == 4


def _study(here):
    (here / "study.yaml").write_text(
        f"name: st\nconfigs: [{OBSTACLES / 'smoke_tourn_maple.yaml'}, "
        f"{OBSTACLES / 'smoke_lexi_matpg.yaml'}]\nobstacles: [[0, 1], [0, 1, 4]]\n"
        "seeds: [0, 11]\nout: runs\n")


def test_ablate_only_keeps_the_runs_whose_folder_name_contains_it(here):
    """ablate --only: the runs whose folder name contains the text (anywhere in it);
    none given: every run, in the study's order."""
    _study(here)
    every = cli_ok("ablate", "study.yaml", "--dry-run", "--workers", "1").output.splitlines()
    names = [line.split()[0] for line in every]
    assert names == [f"runs/smoke_{c}_{n}obs_s{s}" for c in ("tourn_maple", "lexi_matpg")
                     for n in (2, 3) for s in (0, 11)]
    assert all(line.split()[1:] == ["new"] for line in every)
    for only, kept in [("s11", [1, 3, 5, 7]), ("lexi", [4, 5, 6, 7]), ("3obs_s0", [2, 6]),
                       ("smoke_tourn_maple_2obs_s0", [0])]:
        out = cli_ok("ablate", "study.yaml", "--dry-run", "--workers", "1", "--only", only)
        assert [line.split()[0] for line in out.output.splitlines()] == [names[k]
                                                                        for k in kept], only


def test_ablate_only_matching_nothing_names_the_runs(here):
    """--only matching no run folder: one line with the count and an example name."""
    _study(here)
    one_line_error(_run("ablate", "study.yaml", "--dry-run", "--workers", "1", "--only", "s12"),
                   "--only 's12': matches none of the 8 run folders of study.yaml",
                   "(such as smoke_tourn_maple_2obs_s0)")
