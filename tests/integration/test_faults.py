"""The whole pipeline under SIGKILL: ``matpg ablate`` killed at random moments (its
process group: the study and its workers) and run again ends with every run folder
identical to an uninterrupted study's, and no temporary file left behind."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import assert_same_run, wait_until

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "obstacles"
STUDY = """
name: {name}
configs: [{SMOKE}/smoke_tourn_maple.yaml, {SMOKE}/smoke_lexi_matpg.yaml]
obstacles: [[0, 1]]
seeds: [0, 1]
set: {{generations: 4, evaluation.workers: 2}}
out: {out}
"""


def _study(tmp_path: Path, name: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(STUDY.format(name=name, SMOKE=SMOKE, out=tmp_path / name))
    return path


def _ablate(study: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "matpg", "ablate", str(study),
                             "--no-progress"], cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _rows(folder: Path) -> int:
    """Generations finished so far in the run folders under ``folder``."""
    return sum(max(0, len(m.read_text().splitlines()) - 1)
               for m in folder.glob("*/metrics.csv"))


@pytest.mark.slow
def test_ablate_killed_at_random_moments_ends_like_an_uninterrupted_study(tmp_path):
    """Each kill waits for a random point of the study's progress (a number of finished
    generations, then a random fraction of a second), not for a time: the study is killed
    12 times however fast the machine plays it, with a cold Numba cache or a warm one."""
    reference = _ablate(_study(tmp_path, "reference"))
    assert reference.wait() == 0, reference.stderr.read()
    total = _rows(tmp_path / "reference")
    study = _study(tmp_path, "faulted")
    rng = np.random.default_rng(2026)
    targets = np.sort(rng.integers(0, total, size=12))  # generations finished at a kill
    kills = []
    for target in targets:
        proc = _ablate(study)
        wait_until(lambda p=proc, t=target: _rows(tmp_path / "faulted") >= t
                   or p.poll() is not None, timeout=300)
        time.sleep(float(rng.uniform(0.0, 0.5)))  # where within the generation
        if proc.poll() is not None:
            assert proc.returncode == 0, proc.stderr.read()
            continue  # finished before the kill
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        kills.append(int(target))
    final = _ablate(study)
    assert final.wait() == 0, final.stderr.read()
    print(f"\n{len(kills)} SIGKILLs at {kills} of {total} generations")
    assert len(kills) >= 10
    runs = sorted(p.name for p in (tmp_path / "reference").iterdir())
    assert len(runs) == 4 and sorted(p.name for p in (tmp_path / "faulted").iterdir()) == runs
    for name in runs:
        assert_same_run(tmp_path / "reference" / name, tmp_path / "faulted" / name)
    assert not [p for p in (tmp_path / "faulted").rglob("*") if ".tmp" in p.name]
