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

from tests.helpers import assert_same_run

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


@pytest.mark.slow
def test_ablate_killed_at_random_moments_ends_like_an_uninterrupted_study(tmp_path):
    t = time.perf_counter()
    reference = _ablate(_study(tmp_path, "reference"))
    assert reference.wait() == 0, reference.stderr.read()
    duration = time.perf_counter() - t
    study = _study(tmp_path, "faulted")
    rng = np.random.default_rng(2026)
    moments = []
    while len(moments) < 12:
        proc = _ablate(study)
        moment = float(rng.uniform(0.5, 0.3 * duration))
        try:
            code = proc.wait(timeout=moment)
            assert code == 0, proc.stderr.read()
            break  # finished before the kill
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            moments.append(round(moment, 1))
    final = _ablate(study)
    assert final.wait() == 0, final.stderr.read()
    print(f"\nuninterrupted study {duration:.0f} s; {len(moments)} SIGKILLs after "
          f"{moments} s")
    assert len(moments) >= 10
    runs = sorted(p.name for p in (tmp_path / "reference").iterdir())
    assert len(runs) == 4 and sorted(p.name for p in (tmp_path / "faulted").iterdir()) == runs
    for name in runs:
        assert_same_run(tmp_path / "reference" / name, tmp_path / "faulted" / name)
    assert not [p for p in (tmp_path / "faulted").rglob("*") if ".tmp" in p.name]
