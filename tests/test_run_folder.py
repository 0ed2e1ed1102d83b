"""Run folders: checkpoints with a version and a checksum, damaged files named, runs
extended, one process per folder, no temporary file left behind."""

import errno
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from matpg.cli import app
from matpg.config import ConfigError, load_config
from matpg.evaluate.processes import WorkerError
from matpg.evolve.study import run_study
from matpg.evolve.train import TIMING_COLUMNS, train
from matpg.run_folder import (
    CHECKPOINT_FORMAT,
    RunFolderError,
    atomic_write_npz,
    folder_lock,
    read_checkpoint,
    write_checkpoint,
)
from tests.helpers import TINY, assert_same_arrays, assert_same_run, one_line_error, wait_until


def _arrays(path: Path) -> dict:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}





def _train_cli(*args):
    return CliRunner().invoke(app, ["train", *map(str, args), "--no-progress"])


def test_checkpoint_has_version_and_checksum_and_damage_is_named(tiny, tmp_path):
    run = tmp_path / "run"
    train(load_config(tiny), run, progress=False)
    ckpt = run / "checkpoint.npz"
    arrays = _arrays(ckpt)
    assert int(arrays["format_version"]) == CHECKPOINT_FORMAT
    assert set(read_checkpoint(ckpt)) == set(arrays) - {"format_version", "checksum"}
    good = ckpt.read_bytes()
    damages = {
        "random bytes": np.random.default_rng(0).bytes(3000),
        "truncated": good[:len(good) // 2],
        "empty": b"",
    }
    for data in damages.values():
        ckpt.write_bytes(data)
        one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                        str(ckpt), "damaged checkpoint", "move it away")
    # An array changed after the checksum was made (the zip itself is sound).
    atomic_write_npz(ckpt, {**arrays, "score_sum": arrays["score_sum"] + 1.0})
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"), "checksum")
    atomic_write_npz(ckpt, {**arrays, "format_version": np.array(CHECKPOINT_FORMAT + 1)})
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                    "newer matpg", f"format {CHECKPOINT_FORMAT + 1}")
    ckpt.write_bytes((run / "champion.npz").read_bytes())  # the file a user might copy
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                   "a champion file, not a checkpoint")
    ckpt.write_bytes(good)
    assert _train_cli(tiny, "--out", run, "--generations", "3").exit_code == 0


def test_checkpoint_without_version_resumes_exactly(tiny, tmp_path):
    cfg = load_config(tiny, {"generations": 3})
    train(cfg, tmp_path / "full", progress=False)
    part = tmp_path / "part"
    train(cfg, part, progress=False, stop_after=2)
    legacy = read_checkpoint(part / "checkpoint.npz")  # as matpg wrote it before versions
    atomic_write_npz(part / "checkpoint.npz", legacy)
    assert "format_version" not in _arrays(part / "checkpoint.npz")
    train(cfg, part, progress=False)
    assert_same_run(tmp_path / "full", part)


def test_extending_a_finished_run_equals_a_longer_run(tiny, tmp_path):
    for every in (1, 2):
        long = tmp_path / f"long{every}"
        ext = tmp_path / f"ext{every}"
        sets = {"validation.every": every}
        train(load_config(tiny, {**sets, "generations": 5}), long, progress=False)
        train(load_config(tiny, {**sets, "generations": 2}), ext, progress=False)
        result = _train_cli(tiny, "--out", ext, "--generations", "5",
                            "--set", f"validation.every={every}")
        assert result.exit_code == 0, result.output
        if every == 1:
            assert_same_run(long, ext)
        else:  # generation 1 was the last, and was validated then: only that differs
            m_long, m_ext = pd.read_csv(long / "metrics.csv"), pd.read_csv(ext / "metrics.csv")
            valid = [c for c in m_long if c.startswith("valid_") and c != "valid_seconds"]
            assert m_long.loc[1, valid].isna().all() and m_ext.loc[1, valid].notna().all()
            m_ext.loc[1, valid] = np.nan
            drop = [c for c in TIMING_COLUMNS if c in m_long]
            pd.testing.assert_frame_equal(m_long.drop(columns=drop), m_ext.drop(columns=drop))
            for name in ("checkpoint.npz", "champion.npz"):
                assert_same_arrays(long / name, ext / name)
        assert "generations: 5" in (ext / "config.yaml").read_text()


def test_other_differences_name_their_key_and_fewer_generations_are_refused(tiny, tmp_path):
    run = tmp_path / "run"
    assert _train_cli(tiny, "--out", run, "--generations", "3").exit_code == 0
    one_line_error(_train_cli(tiny, "--out", run, "--set", "graph.n_roots=14"),
                    "another configuration", "graph.n_roots: 12 there, 14 here")
    one_line_error(_train_cli(tiny, "--out", run, "--seed", "9", "--set",
                               "evaluation.episodes=3"), "seed: 3 there, 9 here", "1 more")
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "2"),
                    "holds 3 generations", "more than the 2 asked for")
    with pytest.raises(ConfigError):
        train(load_config(tiny, {"generations": 2}), run, progress=False)


def test_a_finished_run_without_its_checkpoint_is_kept(tiny, tmp_path):
    """Results are committed without checkpoints: a finished run is then recognised (the
    study skips it, nothing is rewritten); a partial one, or extending it, is refused with
    one line instead of starting over on top of its results."""
    run = tmp_path / "run"
    train(load_config(tiny, {"generations": 3}), run, progress=False)
    (run / "checkpoint.npz").unlink()
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    result = _train_cli(tiny, "--out", run, "--generations", "3")
    assert result.exit_code == 0, result.output
    assert {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()} == before
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "4"),
                    "no checkpoint.npz", "cannot resume or be extended to 4")
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3", "--seed", "9"),
                    "another configuration")
    metrics = (run / "metrics.csv").read_text()
    (run / "metrics.csv").write_text("\n".join(metrics.splitlines()[:2]) + "\n")  # gen 0 only
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                    "generations up to 0", "no checkpoint.npz")
    assert (run / "champion.npz").read_bytes() == before["champion.npz"]


def test_damaged_or_missing_run_files_are_named(tiny, tmp_path):
    run = tmp_path / "run"
    train(load_config(tiny), run, progress=False)
    cfg = load_config(tiny, {"generations": 3})
    (run / "config.yaml").rename(tmp_path / "config.yaml")
    with pytest.raises(RunFolderError, match="no config.yaml"):
        train(cfg, run, progress=False)
    (run / "config.yaml").write_text("{{{ not yaml")
    with pytest.raises(RunFolderError, match="config.yaml: damaged"):
        train(cfg, run, progress=False)
    (tmp_path / "config.yaml").rename(run / "config.yaml")
    metrics = (run / "metrics.csv").read_text()
    (run / "metrics.csv").write_text(metrics.splitlines()[0] + "\n")  # rows lost
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                    "metrics.csv: has no rows for generation 0 and 1 more")
    (run / "metrics.csv").write_text("garbage\n\x00\x01,2\n")
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                    "metrics.csv: damaged (no generation column)")
    (run / "metrics.csv").write_text(metrics)
    train(cfg, run, progress=False)


def test_a_folder_in_use_is_refused_and_stale_temporaries_are_removed(tiny, tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    with folder_lock(run):
        one_line_error(_train_cli(tiny, "--out", run), "in use by another matpg process")
    assert not any(run.iterdir())
    train(load_config(tiny), run, progress=False, stop_after=1)
    stale = [run / ".checkpoint.npz.tmp12345", run / "scores" / ".gen_00001.npy.tmp999"]
    for p in stale:
        p.write_bytes(b"half written")
    train(load_config(tiny), run, progress=False)
    assert not any(p.exists() for p in stale)
    assert not [p for p in run.rglob("*") if ".tmp" in p.name]


def test_unwritable_run_folder_is_one_line(tiny, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    one_line_error(_train_cli(tiny, "--out", blocker / "run"), str(blocker / "run"),
                    "Not a directory")
    one_line_error(_train_cli(tiny, "--out", blocker), str(blocker), "File exists")


def test_a_full_disk_is_one_line_and_leaves_the_folder_resumable(tiny, tmp_path, monkeypatch):
    cfg = load_config(tiny)
    train(cfg, tmp_path / "full", progress=False)
    run = tmp_path / "run"
    train(cfg, run, progress=False, stop_after=1)
    before = (run / "checkpoint.npz").read_bytes()
    real_fsync, hits = os.fsync, []

    def full_disk_on_the_checkpoint(fd):
        # The disk fills up as the checkpoint is rewritten (the generation's last write,
        # after its scores, champion and metrics): the write that must not destroy it. The
        # file written is the checkpoint's temporary, or the checkpoint itself if it were
        # written in place.
        written = [p.name for p in run.glob("*checkpoint.npz*")
                   if os.path.samestat(os.fstat(fd), p.stat())]
        if written:
            hits.append(written[0])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(fd)

    with monkeypatch.context() as m:
        m.setattr(os, "fsync", full_disk_on_the_checkpoint)
        one_line_error(_train_cli(tiny, "--out", run), "cannot use", str(run),
                       "No space left on device")
    assert len(hits) == 1  # the failure did land on the checkpoint's rewrite
    assert (run / "checkpoint.npz").read_bytes() == before
    assert not [p for p in run.rglob("*") if ".tmp" in p.name]
    train(cfg, run, progress=False)
    assert_same_run(tmp_path / "full", run)


def test_ctrl_c_while_an_npz_is_built_stays_a_ctrl_c(tmp_path, monkeypatch):
    """A Ctrl-C that lands in the close of an archive entry (the entry stays open) must
    reach the caller as KeyboardInterrupt, not as zipfile's ValueError, and write
    nothing."""
    def interrupted(self):
        raise KeyboardInterrupt

    monkeypatch.setattr(zipfile._ZipWriteFile, "close", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_npz(tmp_path / "a.npz", {"x": np.arange(3)})
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_says_how_to_go_on_and_leaves_the_folder_resumable(tiny, tmp_path):
    run = tmp_path / "run"
    # SIGINT as a terminal's Ctrl-C would find it, even where this test runs as a background
    # job (whose children inherit SIGINT ignored).
    proc = subprocess.Popen([sys.executable, "-m", "matpg", "train", str(tiny), "--out",
                             str(run), "--generations", "1000", "--no-progress"],
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_until((run / "checkpoint.npz").exists, timeout=120)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "interrupted; run the same command again to resume"
    assert not [p for p in run.rglob("*") if ".tmp" in p.name]
    done = len(pd.read_csv(run / "metrics.csv"))
    train(load_config(tiny, {"generations": done + 1}), run, progress=False)
    assert len(pd.read_csv(run / "metrics.csv")) == done + 1


def test_ctrl_c_inside_a_kernel_is_an_interruption(monkeypatch, capsys):
    """Ctrl-C while a Numba kernel runs reaches the CLI as a SystemError caused by the
    KeyboardInterrupt (seen once when interrupting a training): exit 130 and the same
    line; any other SystemError stays an error."""
    import matpg.cli as cli

    def interrupted_kernel():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as e:
            raise SystemError("CPUDispatcher(<function mutate_unique>) returned a result "
                              "with an exception set") from e

    def two_levels_down():
        # As seen: SystemError <- SystemError (Numba's unpickling) <- KeyboardInterrupt.
        try:
            interrupted_kernel()
        except SystemError as e:
            raise SystemError("_numba_unpickle returned a result with an exception set") from e

    for failing in (interrupted_kernel, two_levels_down):
        monkeypatch.setattr(cli, "app", failing)
        with pytest.raises(SystemExit) as exit_:
            cli.main()
        assert exit_.value.code == 130
        assert capsys.readouterr().err.strip() == ("interrupted; run the same command again "
                                                   "to resume")

    def broken():
        raise SystemError("something else")

    monkeypatch.setattr(cli, "app", broken)
    with pytest.raises(SystemError, match="something else"):
        cli.main()


def test_lost_workers_are_one_line_and_exit_1(tiny, tmp_path, monkeypatch):
    class Lost:
        def run(self, policy, jobs):
            raise WorkerError("every evaluation worker died (2 started)")

        def close(self):
            pass

    monkeypatch.setattr("matpg.evolve.train.make_evaluator", lambda *args, **kwargs: Lost())
    result = _train_cli(tiny, "--out", tmp_path / "run")
    assert result.exit_code == 1
    assert result.output.strip().splitlines() == [
        "error: every evaluation worker died (2 started); run the same command again to "
        "resume"]


def test_study_resumes_a_run_killed_before_its_last_checkpoint(tmp_path):
    """metrics.csv is written before the checkpoint: a study killed between the two at
    the last generation must not take the run for finished."""
    config = tmp_path / "tiny.yaml"
    config.write_text(TINY)
    study = tmp_path / "study.yaml"
    study.write_text(f"name: s\nconfigs: [{config}]\nseeds: [3]\nout: {tmp_path / 's'}\n")
    full = tmp_path / "full"
    train(load_config(config), full, progress=False)
    run = tmp_path / "s" / "tiny_s3"
    train(load_config(config), run, progress=False, stop_after=1)
    for name in ("metrics.csv", "task_scores.csv", "champion.npz"):
        (run / name).write_bytes((full / name).read_bytes())
    (run / "scores" / "gen_00001.npy").write_bytes((full / "scores" / "gen_00001.npy")
                                                   .read_bytes())
    (run / ".checkpoint.npz.tmp4242").write_bytes(b"the write the kill interrupted")
    assert run_study(study, progress=False) == [run]
    assert_same_run(full, run)
    before = (run / "checkpoint.npz").stat().st_mtime_ns
    run_study(study, progress=False)  # finished: left as it is
    assert (run / "checkpoint.npz").stat().st_mtime_ns == before


def test_write_checkpoint_round_trip(tmp_path):
    arrays = {"a": np.arange(5), "b": np.array("text"), "c": np.full((2, 3), np.nan)}
    write_checkpoint(tmp_path / "c.npz", arrays)
    back = read_checkpoint(tmp_path / "c.npz")
    assert back.keys() == arrays.keys()
    assert all(np.array_equal(back[k], arrays[k], equal_nan=k == "c") for k in arrays)


def test_a_versioned_checkpoint_without_its_checksum_is_refused(tmp_path):
    """Only a checkpoint older than versions (no format_version) goes without a checksum."""
    path = tmp_path / "c.npz"
    write_checkpoint(path, {"a": np.arange(5)})
    stripped = {k: v for k, v in _arrays(path).items() if k != "checksum"}
    atomic_write_npz(path, stripped)
    with pytest.raises(RunFolderError, match="checksum"):
        read_checkpoint(path)
    atomic_write_npz(path, {**stripped, "format_version": np.array(CHECKPOINT_FORMAT + 1)})
    with pytest.raises(RunFolderError, match="newer matpg"):
        read_checkpoint(path)


def test_checkpoints_are_written_after_every_k_generations(tiny, tmp_path):
    """``checkpoint_every: 2`` writes a checkpoint once 2, 4, ... generations are done (after
    generations 1, 3, ...): a run stopped after 3 holds generation 1's, and resumes from it
    to the results of an uninterrupted run."""
    cfg = load_config(tiny, {"generations": 4, "checkpoint_every": 2})
    run = tmp_path / "run"
    train(cfg, run, progress=False, stop_after=3)
    assert int(read_checkpoint(run / "checkpoint.npz")["generation"]) == 1
    train(cfg, run, progress=False)
    train(cfg, tmp_path / "full", progress=False)
    assert_same_run(tmp_path / "full", run)


def test_stale_temporaries_of_champion_files_are_removed_too(tiny, tmp_path):
    """A writer killed while it wrote ``champions/<case>.npz`` leaves its temporary there:
    the next use of the folder removes it, as in the folder itself and ``scores/``."""
    run = tmp_path / "run"
    train(load_config(tiny), run, progress=False, stop_after=1)
    (run / "champions").mkdir(exist_ok=True)
    stale = run / "champions" / ".mixed.npz.tmp4242"
    stale.write_bytes(b"half written")
    train(load_config(tiny), run, progress=False)
    assert not stale.exists()


def test_results_without_their_champion_are_no_finished_run(tiny, tmp_path):
    """A run is finished when metrics.csv has every generation and champion.npz is there:
    without the checkpoint and the champion, every row is not enough (the agent is lost),
    so the folder is refused in one line instead of being skipped as done."""
    run = tmp_path / "run"
    train(load_config(tiny, {"generations": 3}), run, progress=False)
    (run / "checkpoint.npz").unlink()
    (run / "champion.npz").unlink()
    one_line_error(_train_cli(tiny, "--out", run, "--generations", "3"),
                   "no checkpoint.npz", "cannot resume or be extended to 3")


def test_a_single_case_run_writes_its_champion_and_no_champions_folder(tiny, tmp_path):
    """``champions/<case>.npz`` is for runs validated on several cases; a run with one case
    (plain HalfCheetah) has only ``champion.npz``."""
    run = tmp_path / "run"
    train(load_config(tiny, {"generations": 1}), run, progress=False)
    assert (run / "champion.npz").is_file()
    assert not (run / "champions").exists()


def test_task_scores_summarise_each_generations_saved_scores(tiny, tmp_path):
    """``task_scores.csv``: per generation and task, the min, mean, max and best rank of the
    scores that ``scores/gen_*.npy`` holds."""
    run = tmp_path / "run"
    train(load_config(tiny), run, progress=False)
    table = pd.read_csv(run / "task_scores.csv")
    assert list(table["generation"]) == [0, 1]
    for row in table.itertuples():
        scores = np.load(run / "scores" / f"gen_{row.generation:05d}.npy")[:, 0]
        assert scores.min() < scores.max()  # the rows could not agree by chance
        assert (row.min, row.mean, row.max) == (scores.min(), scores.mean(), scores.max())
        assert row.best_root_rank == int(np.argmax(scores))


def test_timing_columns_are_durations_inside_the_runs_wall_time(tiny, tmp_path):
    """The seconds in metrics.csv are parts of the run: non-negative, and together no more
    than the wall time the whole run took (measured around it); steps/s is sim_steps over
    eval_seconds (rounded)."""
    t0 = time.perf_counter()
    train(load_config(tiny), tmp_path / "run", progress=False)
    wall = time.perf_counter() - t0
    df = pd.read_csv(tmp_path / "run" / "metrics.csv")
    parts = df[["eval_seconds", "other_seconds", "valid_seconds"]].fillna(0.0)
    assert (parts >= 0).all().all()
    assert parts.to_numpy().sum() <= wall
    assert (df["physics_seconds"].dropna() <= df["eval_seconds"][df["physics_seconds"].notna()]
            ).all()
    # eval_seconds is rounded to 0.1 ms: steps/s lies between the two ends of that rounding
    low = df["sim_steps"] / (df["eval_seconds"] + 5e-5) - 0.05
    high = df["sim_steps"] / (df["eval_seconds"] - 5e-5).clip(lower=1e-12) + 0.05
    assert ((low <= df["steps_per_s"]) & (df["steps_per_s"] <= high)).all()


def test_a_finished_run_is_left_as_it_is_under_other_versions(tiny, tmp_path):
    """Training a finished run again starts nothing: not even the version check, so a
    finished run under a newer MuJoCo is neither refused nor given a new versions row."""
    run = tmp_path / "run"
    cfg = load_config(tiny)
    train(cfg, run, progress=False)
    table = pd.read_csv(run / "versions.csv", dtype=str)
    table["mujoco"] = "0.0.1"
    table.to_csv(run / "versions.csv", index=False)
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    train(cfg, run, progress=False)
    assert {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()} == before
