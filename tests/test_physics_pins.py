"""The physics under matpg, pinned: committed champions play a few short episodes whose
returns must come out to the bit as recorded for the locked library versions
(requirements-lock.txt). A change of MuJoCo (or of NumPy, Numba, Gymnasium) that moves
the physics fails here, before it mixes into a run; moving the lock means recording these
again (``python tests/test_physics_pins.py`` prints them) in the same commit."""

import json
import sys
from dataclasses import replace
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PINS = Path(__file__).with_name("data") / "physics_pins.json"
OBSTACLE_CHAMPION = ROOT / "results/paper_two_obstacles/paper_lexi_matpg_2obs_s0/champion.npz"
PLAIN_CHAMPION = ROOT / "results/maple_half_cheetah_long/champion.npz"
STEPS = 300
# name -> (champion, obstacles or None for its own env, episodes)
CASES = {
    "half_cheetah": (PLAIN_CHAMPION, None, 3),
    **{f"obstacle_{k}": (OBSTACLE_CHAMPION, [k], 2) for k in range(5)},
}


def play(path: Path, obstacles, episodes: int) -> list[float]:
    """Returns of ``episodes`` episodes of ``STEPS`` steps (seeds 0, 1, ...) of the
    champion, on its env or on the obstacle env with ``obstacles``."""
    from matpg.core.champion import load_champion
    from matpg.envs.batch import env_spec, make_batch_env
    from matpg.evaluate.jobs import Jobs
    from matpg.evaluate.rollout import rollout

    champ = load_champion(path)
    spec = replace(env_spec(champ.config), max_steps=STEPS)
    if obstacles is not None:
        spec = replace(spec, kwargs={**spec.kwargs, "obstacles": obstacles})
    jobs = Jobs(np.full(episodes, champ.root, np.int32), np.arange(episodes, dtype=np.int64),
                np.zeros(episodes, np.int32), np.full(episodes, -1, np.int32))
    res = rollout(make_batch_env(spec, episodes), champ.policy, jobs,
                  [{"obstacles": obstacles}] if obstacles is not None else None)
    return [float(r) for r in res.returns]


def _pins() -> dict:
    return json.loads(PINS.read_text())


def test_the_pins_were_recorded_for_the_installed_versions():
    recorded = _pins()["versions"]
    installed = {lib: metadata.version(lib) for lib in recorded}
    assert installed == recorded, ("the physics libraries differ from the lock's; install "
                                   "requirements-lock.txt (make install)")


@pytest.mark.parametrize("name", sorted(CASES))
def test_committed_champions_replay_to_the_bit(name):
    want = [float.fromhex(h) for h in _pins()["returns"][name]]
    assert play(*CASES[name]) == want


if __name__ == "__main__":  # print the pins for the installed versions
    versions = {lib: metadata.version(lib) for lib in
                ("mujoco", "numpy", "numba", "llvmlite", "gymnasium")}
    returns = {n: [r.hex() for r in play(*args)] for n, args in CASES.items()}
    json.dump({"versions": versions, "steps": STEPS, "returns": returns}, sys.stdout,
              indent=1)
    print()
