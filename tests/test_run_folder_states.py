"""Every state of a run folder: what the study reports, what a run does (new, resume, extend,
finished, refused), which rows it keeps, and the atomic-write and temporary-file rules."""

import os
import re
import zipfile

import numpy as np
import pytest
import yaml

from matpg import rng as streams
from matpg import run_folder
from matpg.config import ConfigError, dump_config, load_config
from matpg.core.population import Population, build_params
from matpg.evolve.study import StudyRun, run_state
from matpg.evolve.train import Run, plan_folder
from matpg.run_folder import (
    CHECKPOINT_FORMAT,
    NPZ_COMPRESSLEVEL,
    RunFolderError,
    array_checksum,
    atomic_write_bytes,
    atomic_write_npz,
    folder_lock,
    read_checkpoint,
    remove_stale_temporaries,
    write_checkpoint,
    write_csv,
)

G = 3  # generations asked for


@pytest.fixture
def cfg(tiny):
    """The tiny config with three generations."""
    return load_config(tiny, {"generations": G})


def _population(cfg, generation: int) -> Population:
    pp, gp = build_params(cfg, 17, 6)
    pop = Population(pp, gp, n_tasks=1)
    pop.initialise(np.random.default_rng(generation + 10))
    pop.generation = generation
    return pop


def _metrics(out, generations):
    write_csv(out / "metrics.csv", [{"generation": g, "train_max": g + 0.5}
                                    for g in generations], ["generation", "train_max"])


def _task_scores(out, generations):
    write_csv(out / "task_scores.csv",
              [{"generation": g, "task": t, "max": g} for g in generations for t in "ab"],
              ["generation", "task", "max"])


def _make(out, cfg, config="same", checkpoint=None, metrics=None, champion=False,
          task_scores="as metrics"):
    """A run folder: ``config`` same / generations (the run asked 2 generations) / other
    (another graph.n_roots) / damaged / None; ``checkpoint`` the generation it holds,
    ``"damaged"`` or None; ``metrics`` its generations, ``"damaged"`` or None."""
    out.mkdir(parents=True, exist_ok=True)
    text = dump_config(cfg)
    if config == "generations":
        text = text.replace(f"generations: {G}\n", "generations: 2\n")
    elif config == "other":
        text = text.replace("n_roots: 12\n", "n_roots: 14\n")
    elif config == "damaged":
        text = "{{{ not yaml"
    if config is not None:
        (out / "config.yaml").write_text(text)
    if checkpoint == "damaged":
        (out / "checkpoint.npz").write_bytes(b"PK\x03\x04 not a whole archive")
    elif checkpoint is not None:
        write_checkpoint(out / "checkpoint.npz", _population(cfg, checkpoint).to_arrays())
    if metrics == "damaged":
        (out / "metrics.csv").write_text("gen,train_max\n0,1\n")
    elif metrics is not None:
        _metrics(out, metrics)
        if task_scores == "as metrics":
            _task_scores(out, metrics)
    if champion:
        (out / "champion.npz").write_bytes(b"a champion")
    return out


# (folder state, what run_state says, what the run does: first generation or error)
STATES = [
    ("empty", {}, "new", 0),
    ("config only", {"config": "same"}, "new", 0),
    ("header-only metrics", {"metrics": []}, "new", 0),
    ("checkpoint after gen 0", {"checkpoint": 0, "metrics": [0]},
     "partial at generation 1 of 3", 1),
    ("checkpoint after gen 1", {"checkpoint": 1, "metrics": [0, 1]},
     "partial at generation 2 of 3", 2),
    ("checkpoint of the last gen", {"checkpoint": 2, "metrics": [0, 1, 2], "champion": True},
     "done", 3),
    ("checkpoint of a shorter run", {"config": "generations", "checkpoint": 1,
                                     "metrics": [0, 1], "champion": True},
     "partial at generation 2 of 3", 2),
    ("killed between metrics and checkpoint", {"checkpoint": 1, "metrics": [0, 1, 2],
                                               "champion": True},
     "partial at generation 2 of 3", 2),
    ("checkpoint beyond the count", {"checkpoint": 3, "metrics": [0, 1, 2, 3]},
     "holds 4 generations, more than the 3 asked for", (ConfigError, "holds 4 generations")),
    ("damaged checkpoint", {"checkpoint": "damaged", "metrics": [0]},
     "damaged checkpoint", (RunFolderError, "damaged checkpoint")),
    ("another configuration", {"config": "other", "checkpoint": 0, "metrics": [0]},
     "holds another configuration (graph.n_roots: 14 there, 12 here)",
     (ConfigError, "graph.n_roots: 14 there, 12 here")),
    ("another configuration, finished", {"config": "other", "metrics": [0, 1, 2],
                                         "champion": True},
     "holds another configuration", (ConfigError, "another configuration")),
    ("finished without checkpoint", {"metrics": [0, 1, 2], "champion": True}, "done", 3),
    ("finished without checkpoint, rows twice", {"metrics": [0, 1, 1, 2], "champion": True},
     "done", 3),
    ("all rows, no champion", {"metrics": [0, 1, 2]},
     "3 generations of results without a checkpoint: cannot resume",
     (RunFolderError, "cannot resume or be extended to 3")),
    ("some rows, no checkpoint", {"metrics": [0], "champion": True},
     "1 generations of results without a checkpoint: cannot resume",
     (RunFolderError, "generations up to 0")),
    ("rows of a shorter run, no checkpoint", {"config": "generations", "metrics": [0, 1],
                                              "champion": True},
     "2 generations of results without a checkpoint: cannot resume",
     (RunFolderError, "cannot resume or be extended to 3")),
    ("rows twice, no checkpoint", {"metrics": [0, 0], "champion": True},
     "1 generations of results without a checkpoint: cannot resume",
     (RunFolderError, "generations up to 0")),
    ("a generation missing, no checkpoint", {"metrics": [0, 2], "champion": True},
     "2 generations of results without a checkpoint: cannot resume",
     (RunFolderError, "generations up to 2")),
    ("more rows than asked, no checkpoint", {"metrics": [0, 1, 2, 3], "champion": True},
     "4 generations of results without a checkpoint: cannot resume",
     (RunFolderError, "generations up to 3")),
    ("damaged metrics, no checkpoint", {"metrics": "damaged"}, "damaged metrics.csv",
     (RunFolderError, "no generation column")),
    # Without results, whatever config.yaml holds is replaced: nothing to lose.
    ("another configuration, no results", {"config": "other"}, "new", 0),
    ("damaged config, no results", {"config": "damaged"}, "new", 0),
    ("header-only metrics, no config", {"config": None, "metrics": []}, "new", 0),
    ("header-only metrics, damaged config", {"config": "damaged", "metrics": []}, "new", 0),
    ("damaged metrics, no config", {"config": None, "metrics": "damaged"},
     "damaged metrics.csv", (RunFolderError, "no generation column")),
    ("checkpoint with damaged metrics", {"checkpoint": 1, "metrics": "damaged"},
     "damaged metrics.csv", (RunFolderError, "no generation column")),
    ("checkpoint without config", {"config": None, "checkpoint": 0, "metrics": [0]},
     "checkpoint.npz without config.yaml: cannot resume",
     (RunFolderError, "has checkpoint.npz but no config.yaml")),
    ("results without config", {"config": None, "metrics": [0, 1, 2], "champion": True},
     "results without config.yaml: cannot resume",
     (RunFolderError, "has results (metrics.csv) but no config.yaml")),
    ("checkpoint without metrics", {"checkpoint": 0},
     "checkpoint.npz without its metrics.csv rows: cannot resume",
     (RunFolderError, "has no rows for generation 0")),
    ("damaged config with a checkpoint", {"config": "damaged", "checkpoint": 0,
                                          "metrics": [0]},
     "damaged config.yaml", (RunFolderError, "damaged (not a YAML mapping)")),
]


@pytest.mark.parametrize("state,say,does", [s[1:] for s in STATES],
                         ids=[s[0] for s in STATES])
def test_run_state_says_what_the_run_then_does(tmp_path, cfg, state, say, does):
    """``matpg ablate --dry-run``'s words and the run's own decision, for each folder."""
    out = _make(tmp_path / "run", cfg, **state)
    assert run_state(StudyRun(cfg, out)).startswith(say)
    run = Run(cfg, out)
    if isinstance(does, int):
        assert run._prepare_folder() == does
    else:
        error, words = does
        with pytest.raises(error, match=words.replace("(", r"\(").replace(")", r"\)")):
            run._prepare_folder()


def test_a_new_run_writes_its_config_and_the_init_streams_population(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, config="damaged")  # nothing to lose: replaced
    run = Run(cfg, out)
    assert run._prepare_folder() == 0
    assert (out / "config.yaml").read_text() == dump_config(cfg)
    pp, gp = build_params(cfg, 17, 6)
    want = Population(pp, gp, n_tasks=1)
    want.initialise(streams.generator(cfg.seed, "init"))
    got, want = run.pop.to_arrays(), want.to_arrays()
    assert got.keys() == want.keys()
    for k in got:
        assert np.array_equal(got[k], want[k]), k
    assert run.metrics == [] and run.task_rows == []


def test_a_resumed_run_takes_the_checkpoints_population_and_the_rows_before_it(tmp_path, cfg):
    """Rows of generations the checkpoint does not hold (written before a kill) are
    dropped, every row before it kept as read, in file order."""
    out = _make(tmp_path / "run", cfg, checkpoint=1, metrics=[0, 1, 2])
    write_csv(out / "metrics.csv", [{"generation": g, "train_max": x} for g, x in
                                    [(0, "a"), (1, "b"), (2, "c"), (1, "d")]],
              ["generation", "train_max"])
    run = Run(cfg, out)
    assert run._prepare_folder() == 2
    assert run.metrics == [{"generation": "0", "train_max": "a"},
                           {"generation": "1", "train_max": "b"},
                           {"generation": "1", "train_max": "d"}]
    assert [(r["generation"], r["task"]) for r in run.task_rows] == [
        ("0", "a"), ("0", "b"), ("1", "a"), ("1", "b")]
    want = _population(cfg, 1).to_arrays()
    got = run.pop.to_arrays()
    assert run.pop.generation == 1
    for k in want:
        assert np.array_equal(got[k], want[k]), k


def test_config_yaml_is_rewritten_only_when_the_generation_count_changed(tmp_path, cfg,
                                                                         monkeypatch):
    writes = []
    real = run_folder.atomic_write_bytes
    monkeypatch.setattr("matpg.evolve.train.atomic_write_bytes",
                        lambda path, data: (writes.append(path.name), real(path, data)))
    same = _make(tmp_path / "same", cfg, checkpoint=0, metrics=[0])
    before = (same / "config.yaml").read_bytes()
    assert Run(cfg, same)._prepare_folder() == 1
    assert writes == [] and (same / "config.yaml").read_bytes() == before
    longer = _make(tmp_path / "longer", cfg, config="generations", checkpoint=1,
                   metrics=[0, 1], champion=True)
    assert Run(cfg, longer)._prepare_folder() == 2
    assert writes == ["config.yaml"]
    assert (longer / "config.yaml").read_text() == dump_config(cfg)


def test_a_finished_run_without_checkpoint_is_left_as_it_is(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, config="same", metrics=[0, 1, 2], champion=True)
    (out / "config.yaml").write_text(dump_config(cfg) + "\n")  # a rewrite would show
    files = {p.name: p.read_bytes() for p in out.iterdir()}
    run = Run(cfg, out)
    assert run._prepare_folder() == G
    assert {p.name: p.read_bytes() for p in out.iterdir()} == files
    assert not hasattr(run, "pop")


def test_a_champion_folder_is_no_champion_file(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, metrics=[0, 1, 2])
    (out / "champion.npz").mkdir()
    with pytest.raises(RunFolderError, match="cannot resume"):
        Run(cfg, out)._prepare_folder()
    assert run_state(StudyRun(cfg, out)).endswith("cannot resume")


@pytest.mark.parametrize("what", ["metrics.csv", "task_scores.csv"])
def test_resuming_needs_every_row_before_the_checkpoint(tmp_path, cfg, what):
    out = _make(tmp_path / "run", cfg, checkpoint=1, metrics=[0, 1])
    (out / what).unlink()
    with pytest.raises(RunFolderError, match=f"{what}: has no rows for generation 0 and 1 "
                                             "more, which checkpoint.npz holds"):
        Run(cfg, out)._prepare_folder()


def test_a_checkpoint_without_config_or_a_champion_for_a_checkpoint_is_refused(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, config=None, checkpoint=0, metrics=[0])
    with pytest.raises(RunFolderError, match="has checkpoint.npz but no config.yaml"):
        Run(cfg, out)._prepare_folder()
    out = _make(tmp_path / "champ", cfg, metrics=[0])
    atomic_write_npz(out / "checkpoint.npz", {"generation": np.array(0),
                                              "config_yaml": np.array("x")})
    with pytest.raises(RunFolderError, match="a champion file, not a checkpoint"):
        Run(cfg, out)._prepare_folder()
    out = _make(tmp_path / "short", cfg, metrics=[0])
    arrays = _population(cfg, 0).to_arrays()
    del arrays["vertex_kind"]
    write_checkpoint(out / "checkpoint.npz", arrays)
    with pytest.raises(RunFolderError, match="damaged checkpoint"):
        Run(cfg, out)._prepare_folder()


# --------------------------------------------------------- plan_folder: rows to keep
@pytest.mark.parametrize("rows,start,kept,missing", [
    ([0, 1, 1, 2, 3], 2, [0, 1, 1], None),
    ([2, 0, 1], 2, [0, 1], None),                    # kept in file order
    ([0], 1, [0], None),
    ([0, 2], 3, None, "generation 1, which"),
    ([1, 2, 3], 3, None, "generation 0, which"),
    ([0], 3, None, "generation 1 and 1 more"),
    (None, 2, None, "generation 0 and 1 more"),      # no file: every row missing
])
def test_a_resume_keeps_the_rows_of_earlier_generations_all_of_which_must_be_there(
        tmp_path, cfg, rows, start, kept, missing):
    """The checkpoint after generation ``start - 1`` needs metrics.csv rows for
    0..start-1; the rows kept are those, as read (strings, file order)."""
    out = _make(tmp_path / "run", cfg, checkpoint=start - 1)
    path = out / "metrics.csv"
    if rows is not None:
        write_csv(path, [{"generation": g, "i": i} for i, g in enumerate(rows)],
                  ["generation", "i"])
    _task_scores(out, range(start))
    plan = plan_folder(cfg, out)
    if missing is None:
        assert plan.action == "resume" and plan.start == start
        assert [int(r["generation"]) for r in plan.metrics] == kept
        assert [r["i"] for r in plan.metrics] == [str(i) for i, g in enumerate(rows)
                                                  if g < start]
    else:
        assert plan.action == "refuse"
        assert plan.says == "checkpoint.npz without its metrics.csv rows: cannot resume"
        assert isinstance(plan.error, RunFolderError)
        assert re.search(missing, str(plan.error))
        assert str(path) in str(plan.error) and "checkpoint.npz" in str(plan.error)


def test_a_resume_needs_the_task_scores_rows_too(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, checkpoint=1, metrics=[0, 1], task_scores=None)
    _task_scores(out, [0])
    plan = plan_folder(cfg, out)
    assert plan.says == "checkpoint.npz without its task_scores.csv rows: cannot resume"
    assert "task_scores.csv: has no rows for generation 1, which" in str(plan.error)
    (out / "task_scores.csv").write_text("gen,task\n0,a\n")
    assert plan_folder(cfg, out).says == "damaged task_scores.csv"


# ------------------------------------------------- plan_folder: this run's config.yaml
def _config_text(cfg, edit=None):
    data = yaml.safe_load(dump_config(cfg))
    if edit:
        edit(data)
    return yaml.safe_dump(data, sort_keys=False)


def _with_results(out, cfg, text):
    """A folder with a checkpoint after generation 0 and its rows, and config.yaml ``text``."""
    _make(out, cfg, checkpoint=0, metrics=[0])
    (out / "config.yaml").write_text(text)
    return out


@pytest.mark.parametrize("edit,error", [
    (None, None),
    (lambda d: d.update(generations=7), None),                       # only generations
    (lambda d: d.pop("checkpoint_every"), None),                     # a default added since
    (lambda d: d["selection"].pop("lexicase_epsilon"), None),
    (lambda d: d.update(seed=9), (ConfigError, r"seed: 9 there, 3 here\); use")),
    (lambda d: (d.update(seed=9), d["graph"].update(n_roots=5)),
     (ConfigError, r"seed: 9 there, 3 here, and 1 more")),
    (lambda d: (d.update(seed=9, generations=1)), (ConfigError, r"seed: 9 there, 3 here\)")),
    (lambda d: d.update(extra=1), (ConfigError, r"extra: 1 there, '\(missing\)' here")),
], ids=["same", "generations", "default-top", "default-nested", "seed", "two", "seed+gens",
        "unknown-key"])
def test_only_the_generation_count_may_differ(tmp_path, cfg, edit, error):
    out = _with_results(tmp_path / "run", cfg, _config_text(cfg, edit))
    plan = plan_folder(cfg, out)
    if error is None:
        assert plan.action == "resume" and plan.start == 1
    else:
        assert plan.action == "refuse" and plan.says.startswith("holds another configuration")
        assert isinstance(plan.error, error[0]) and re.search(error[1], str(plan.error))


def test_a_default_that_differs_from_this_run_is_a_difference(tmp_path, cfg, tiny):
    """A key missing from an old config.yaml counts as its default: where this run sets
    another value, the difference is named."""
    other = load_config(tiny, {"generations": G, "checkpoint_every": 2})
    out = _with_results(tmp_path / "run", cfg,
                        _config_text(cfg, lambda d: d.pop("checkpoint_every")))
    plan = plan_folder(other, out)
    assert plan.says == "holds another configuration (checkpoint_every: 1 there, 2 here)"
    assert isinstance(plan.error, ConfigError)
    assert "checkpoint_every: 1 there, 2 here" in str(plan.error)


@pytest.mark.parametrize("content", [b"{{{ not yaml", b"- a list\n", b"just text\n",
                                     b"\xff\xfe\x00 binary"])
def test_a_config_yaml_that_is_no_mapping_is_damaged(tmp_path, cfg, content):
    out = tmp_path / "run"
    out.mkdir()
    (out / "config.yaml").write_bytes(content)
    assert run_state(StudyRun(cfg, out)) == "new"  # no results: nothing to keep
    _metrics(out, [0])
    assert run_state(StudyRun(cfg, out)) == "damaged config.yaml"
    with pytest.raises(RunFolderError, match="config.yaml: damaged"):
        Run(cfg, out)._prepare_folder()


def test_a_champion_file_in_place_of_the_checkpoint_is_refused(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, metrics=[0])
    write_checkpoint(out / "checkpoint.npz", {"generation": np.int64(0),
                                              "config_yaml": np.array("x")})
    assert run_state(StudyRun(cfg, out)) == "damaged checkpoint (a champion file)"
    with pytest.raises(RunFolderError, match="a champion file, not a checkpoint"):
        Run(cfg, out)._prepare_folder()


@pytest.mark.parametrize("key,value,says,error", [
    ("format_version", np.array(CHECKPOINT_FORMAT + 1),
     "checkpoint of a newer matpg: upgrade to resume", "written by a newer matpg"),
    ("generation", np.int64(1),  # the checksum no longer matches
     "damaged checkpoint", "do not match their checksum"),
], ids=["newer format", "checksum fails"])
def test_an_unreadable_checkpoint_is_named_by_the_dry_run_as_by_the_run(tmp_path, cfg, key,
                                                                       value, says, error):
    out = _make(tmp_path / "run", cfg, checkpoint=0, metrics=[0])
    with np.load(out / "checkpoint.npz") as z:
        arrays = {k: z[k] for k in z.files}
    arrays[key] = value
    np.savez(out / "checkpoint.npz", **arrays)
    assert run_state(StudyRun(cfg, out)) == says
    with pytest.raises(RunFolderError, match=error):
        Run(cfg, out)._prepare_folder()


# ------------------------------------------------------------------ stale temporaries
@pytest.mark.parametrize("name,stale", [
    (".checkpoint.npz.tmp12345", True),
    (".metrics.csv.tmp1", True),
    (".a.tmp0", True),
    ("checkpoint.npz.tmp12345", False),   # no leading dot: not one of ours
    (".checkpoint.npz.tmp", False),       # no process id
    (".checkpoint.npz.tmpx1", False),
    (".checkpoint.npz.tmp12a", False),
    (".tmp123", False),                    # no file name
    (".hidden", False),
    ("metrics.csv", False),
])
def test_remove_stale_temporaries_removes_exactly_the_writers_temporaries(tmp_path, name,
                                                                          stale):
    (tmp_path / name).write_bytes(b"x")
    (tmp_path / ".dir.tmp5").mkdir()  # a folder is never removed
    assert remove_stale_temporaries(tmp_path) == ([tmp_path / name] if stale else [])
    assert (tmp_path / name).exists() != stale
    assert (tmp_path / ".dir.tmp5").is_dir()


def test_remove_stale_temporaries_of_a_missing_folder_is_nothing(tmp_path):
    assert remove_stale_temporaries(tmp_path / "absent") == []
    (tmp_path / "file").write_text("")
    assert remove_stale_temporaries(tmp_path / "file") == []


def test_the_writers_temporary_is_one_the_cleaner_removes(tmp_path, monkeypatch):
    """The temporary a write leaves when killed before its rename: ``.NAME.tmpPID`` beside
    the file, which the next use of the folder removes."""
    seen = []

    def killed(src, dst):
        seen.append(src)
        raise KeyboardInterrupt  # the write interrupted right before the rename

    monkeypatch.setattr(os, "replace", killed)
    # a kill cleans nothing up
    monkeypatch.setattr(type(tmp_path), "unlink", lambda self, missing_ok=False: None)
    for name in ("metrics.csv", "gen_00003.npy"):
        with pytest.raises(KeyboardInterrupt):
            atomic_write_bytes(tmp_path / name, b"data")
    monkeypatch.undo()
    assert [os.path.basename(p) for p in seen] == [f".metrics.csv.tmp{os.getpid()}",
                                                    f".gen_00003.npy.tmp{os.getpid()}"]
    assert sorted(p.name for p in remove_stale_temporaries(tmp_path)) == sorted(
        os.path.basename(p) for p in seen)
    assert list(tmp_path.iterdir()) == []


def test_preparing_a_folder_removes_temporaries_in_its_folders_only(tmp_path, cfg):
    out = _make(tmp_path / "run", cfg, checkpoint=0, metrics=[0])
    for sub in ("scores", "champions", "other"):
        (out / sub).mkdir()
    stale = [out / ".checkpoint.npz.tmp7", out / "scores" / ".gen_00001.npy.tmp8",
             out / "champions" / ".mixed.npz.tmp9"]
    kept = [out / "other" / ".a.npz.tmp1", out / "notes.tmp3", tmp_path / ".run.tmp4"]
    for p in stale + kept:
        p.write_bytes(b"half")
    assert Run(cfg, out)._prepare_folder() == 1
    assert [p.exists() for p in stale] == [False] * 3
    assert [p.exists() for p in kept] == [True] * 3


# --------------------------------------------------------------------- atomic writes
def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "metrics.csv"
    atomic_write_bytes(path, b"old")

    def interrupted(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(path, b"new")
    monkeypatch.undo()
    assert path.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == [
        "metrics.csv"]


def test_npz_files_are_deflated_at_level_1(tmp_path):
    """Every entry deflated, at ``NPZ_COMPRESSLEVEL`` (1) unless told otherwise: the sizes
    of level 1, not of level 9."""
    arrays = {"a": np.arange(20000) % 97, "b": np.repeat(np.arange(50.0), 300)}

    def sizes(path):
        with zipfile.ZipFile(path) as z:
            assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in z.infolist())
            return {i.filename: i.compress_size for i in z.infolist()}

    assert NPZ_COMPRESSLEVEL == 1
    atomic_write_npz(tmp_path / "d.npz", arrays)
    atomic_write_npz(tmp_path / "one.npz", arrays, compresslevel=1)
    atomic_write_npz(tmp_path / "nine.npz", arrays, compresslevel=9)
    assert sizes(tmp_path / "d.npz") == sizes(tmp_path / "one.npz")
    assert sizes(tmp_path / "one.npz") != sizes(tmp_path / "nine.npz")
    assert sorted(sizes(tmp_path / "d.npz")) == ["a.npy", "b.npy"]
    with np.load(tmp_path / "d.npz") as z:
        assert all(np.array_equal(z[k], arrays[k]) for k in arrays)


# ------------------------------------------------------------------------ checkpoints
def test_a_checkpoint_holds_its_arrays_the_format_and_their_checksum(tmp_path):
    arrays = {"x": np.arange(4), "y": np.eye(2)}
    write_checkpoint(tmp_path / "c.npz", arrays)
    with np.load(tmp_path / "c.npz") as z:
        stored = {k: z[k] for k in z.files}
    assert sorted(stored) == ["checksum", "format_version", "x", "y"]
    assert stored["format_version"].shape == () and int(stored["format_version"]) == 1
    assert stored["format_version"].dtype.kind in "iu" and CHECKPOINT_FORMAT == 1
    assert np.array_equal(stored["checksum"], array_checksum(arrays))


@pytest.mark.parametrize("version,words", [
    (np.array(CHECKPOINT_FORMAT), None),
    (np.array(0), None),                                 # older formats are read
    (np.array(CHECKPOINT_FORMAT + 1), "newer matpg"),
    (np.array([CHECKPOINT_FORMAT]), "bad format_version"),   # not a scalar
    (np.array(float(CHECKPOINT_FORMAT)), "bad format_version"),
    (np.array("1"), "bad format_version"),
    (None, "bad format_version"),                        # a checksum without a version
])
def test_read_checkpoint_checks_the_format_version(tmp_path, version, words):
    arrays = {"x": np.arange(3)}
    stored = {**arrays, "checksum": array_checksum(arrays)}
    if version is not None:
        stored["format_version"] = version
    atomic_write_npz(tmp_path / "c.npz", stored)
    if words is None:
        back = read_checkpoint(tmp_path / "c.npz")
        assert list(back) == ["x"] and np.array_equal(back["x"], arrays["x"])
    else:
        with pytest.raises(RunFolderError, match=words):
            read_checkpoint(tmp_path / "c.npz")


def test_a_checkpoint_without_version_nor_checksum_is_read_as_it_is(tmp_path):
    atomic_write_npz(tmp_path / "c.npz", {"x": np.arange(3), "generation": np.array(4)})
    back = read_checkpoint(tmp_path / "c.npz")
    assert sorted(back) == ["generation", "x"] and int(back["generation"]) == 4


def test_a_changed_array_fails_the_checksum(tmp_path):
    write_checkpoint(tmp_path / "c.npz", {"x": np.arange(3), "y": np.ones(2)})
    with np.load(tmp_path / "c.npz") as z:
        stored = {k: z[k] for k in z.files}
    for changed in ({"x": np.arange(3) + 1}, {"z": np.ones(1)}, {"y": np.ones(3)}):
        atomic_write_npz(tmp_path / "d.npz", {**stored, **changed})
        with pytest.raises(RunFolderError, match="do not match their checksum"):
            read_checkpoint(tmp_path / "d.npz")
    rest = {k: v for k, v in stored.items() if k != "y"}
    atomic_write_npz(tmp_path / "d.npz", rest)  # an array lost
    with pytest.raises(RunFolderError, match="checksum"):
        read_checkpoint(tmp_path / "d.npz")


# ------------------------------------------------------------------------ folder lock
def test_the_folder_lock_is_exclusive_and_released_after_use(tmp_path):
    with folder_lock(tmp_path):
        with pytest.raises(RunFolderError, match="in use by another matpg process"):
            with folder_lock(tmp_path):
                pass
    with folder_lock(tmp_path):  # released: taken again
        pass
    with pytest.raises(KeyError):
        with folder_lock(tmp_path):
            raise KeyError("a failure inside")
    with folder_lock(tmp_path):  # released after a failure too
        pass
    assert list(tmp_path.iterdir()) == []  # no lock file left
    other = tmp_path / "other"
    other.mkdir()
    with folder_lock(tmp_path), folder_lock(other):  # one lock per folder
        pass
