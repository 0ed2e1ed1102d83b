"""Ctrl-C is always clean: inside a training a SIGINT is taken at a safe point (between
steps, chunks and generations), never inside native code; the command says how to go on,
exits 130, and the folder resumes to the uninterrupted result."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from matpg import interrupt
from matpg.config import load_config
from matpg.evaluate import rollout as rollout_module
from matpg.evolve.train import train
from tests.helpers import assert_same_run, wait_until

ROOT = Path(__file__).resolve().parents[2]
LINE = "interrupted; run the same command again to resume"


def test_a_sigint_inside_deferred_waits_for_a_check():
    """The handler found is put back (Python's default, or SIG_IGN where the test process
    was started in the background with SIGINT ignored)."""
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with interrupt.deferred():
            os.kill(os.getpid(), signal.SIGINT)
            assert interrupt.requested()  # taken by the handler: no exception yet
            np.unique(np.arange(10))  # native code runs on undisturbed
            interrupt.check()
            pytest.fail("check() did not raise")
    assert not interrupt.requested()
    assert signal.getsignal(signal.SIGINT) is before


def test_a_second_sigint_raises_at_once_and_a_pending_one_at_the_end():
    with pytest.raises(KeyboardInterrupt):
        with interrupt.deferred():
            os.kill(os.getpid(), signal.SIGINT)
            os.kill(os.getpid(), signal.SIGINT)  # the user insists
    with pytest.raises(KeyboardInterrupt):
        with interrupt.deferred():
            os.kill(os.getpid(), signal.SIGINT)  # no check() before the block ends
    with interrupt.deferred():
        pass  # no Ctrl-C: nothing raised


def test_deferred_changes_nothing_off_the_main_thread():
    before = signal.getsignal(signal.SIGINT)
    seen = []

    def body():
        with interrupt.deferred():
            seen.append(signal.getsignal(signal.SIGINT))

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert seen == [before]


def test_a_sigint_during_a_rollout_is_taken_between_steps_and_the_run_resumes(
        tiny, tmp_path, monkeypatch):
    """The SIGINT comes on an event (half-way through the safe points the uninterrupted
    run passes, in the in-process evaluator's rollouts) and is taken at that very check;
    the run stops there, resumable, and resumes to the uninterrupted result."""
    cfg = load_config(tiny, {"generations": 3, "evaluation.workers": 1})
    check = interrupt.check
    steps = {"n": 0, "kill_at": None}

    def counting_check():
        steps["n"] += 1
        if steps["n"] == steps["kill_at"]:
            os.kill(os.getpid(), signal.SIGINT)
        check()

    monkeypatch.setattr(interrupt, "check", counting_check)
    reference = train(cfg, tmp_path / "reference", progress=False)
    total = steps["n"]
    steps.update(n=0, kill_at=total // 2)
    run = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        train(cfg, run, progress=False)
    assert steps["n"] == total // 2  # raised by the check that followed the signal
    assert 1 <= _rows(run) < 3  # mid-run
    assert rollout_module.interrupt is interrupt  # the rollout checks through the module
    monkeypatch.setattr(interrupt, "check", check)
    train(cfg, run, progress=False)
    assert_same_run(reference, run)


def _train(config: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "matpg", "train", str(config), "--out",
                             str(out), "--no-progress"], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def _rows(folder: Path) -> int:
    metrics = folder / "metrics.csv"
    return max(0, len(metrics.read_text().splitlines()) - 1) if metrics.exists() else 0


@pytest.mark.slow
def test_fifty_sigints_at_random_moments_are_clean_and_resume(tiny, tmp_path):
    """50 trainings, each sent SIGINT at a random point of its progress (after a random
    number of finished generations, possibly none, then a random fraction of a second):
    each ends with the one line and exit 130 (or had finished), and resumes to the
    uninterrupted run's folder."""
    config = tmp_path / "config.yaml"
    config.write_text(tiny.read_text().replace("generations: 2", "generations: 12"))
    reference = tmp_path / "reference"
    ref = _train(config, reference)
    assert ref.wait() == 0, ref.stderr.read()
    rng = np.random.default_rng(130)
    interrupted = 0
    for i in range(50):
        out = tmp_path / f"run{i}"
        proc = _train(config, out)
        target = int(rng.integers(0, 12))
        wait_until(lambda p=proc, o=out, t=target: _rows(o) >= t or p.poll() is not None,
                   timeout=300)
        time.sleep(float(rng.uniform(0.0, 0.3)))  # where: imports, set-up, a generation
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
        if proc.returncode != 0:
            interrupted += 1
            assert proc.returncode == 130, err
            assert "Traceback" not in err and err.strip().splitlines()[-1] == LINE, err
            again = _train(config, out)
            assert again.wait() == 0, again.stderr.read()
        assert_same_run(reference, out)
    print(f"\n{interrupted} of 50 trainings interrupted, all resumed")
    assert interrupted >= 40
