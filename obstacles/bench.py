"""Speed of the benchmark's model: a plain ``mj_step(model, data, 5)`` loop plus the observation.

Run ``python -m obstacles.bench [reference.xml]``. Each model runs the same random actions
(2000 steps from a fixed seed) once with each obstacle active at ``c = 4.5`` (the reference:
its bodies ``obstacleK`` and ``obstacleK-ground`` moved there, the others at -100), and the
median over rounds of the mean rate is reported in environment steps per second.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from obstacles import task
from obstacles.catalogue import CATALOGUE, ground_catalogue
from obstacles.layout import Layout
from obstacles.model import build_xml

__all__ = ["benchmark"]

CENTRE = 4.5


def _rate(model: mujoco.MjModel, actions: np.ndarray) -> float:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    obs = np.empty(task.OBS_SIZE)
    start = time.perf_counter()
    for action in actions:
        data.ctrl[:] = action
        mujoco.mj_step(model, data, 5)
        task.observe(data.qpos, data.qvel, 0, CENTRE, out=obs)
    return len(actions) / (time.perf_counter() - start)


def _gymnasium_xml() -> str:
    import gymnasium

    return str(Path(gymnasium.__path__[0]) / "envs" / "mujoco" / "assets" / "half_cheetah.xml")


def benchmark(
    reference_xml: str | None = None, n_steps: int = 2000, rounds: int = 3, seed: int = 0
) -> dict[str, float]:
    """Steps per second of Gymnasium's HalfCheetah-v5 model, the reference and ours.

    Args:
        reference_xml: path of ``reference/half_cheetah_obstacles.xml`` (skipped if None).
        n_steps: environment steps per run.
        rounds: repetitions (the median is reported).
        seed: seed of the random actions.

    Returns:
        ``{name: steps_per_second}``.
    """
    actions = np.random.default_rng(seed).uniform(-1, 1, (n_steps, 6))
    n = len(CATALOGUE)

    merged = ground_catalogue(CATALOGUE, "merged")

    def ours(obstacles: list[int] | None, optimise: bool = True,
             catalogue=CATALOGUE) -> list[mujoco.MjModel]:
        models = []
        for k in range(n):
            listed = obstacles if obstacles is not None else [k]
            xml = build_xml(listed, catalogue, optimise=optimise)
            model = mujoco.MjModel.from_xml_string(xml)
            layout = Layout.from_model(model)
            task.place_obstacles(layout.model_arrays(model), layout, k, CENTRE)
            models.append(model)
        return models

    def reference() -> list[mujoco.MjModel]:
        models = []
        for k in range(n):
            model = mujoco.MjModel.from_xml_path(reference_xml)
            for i in range(n):
                for suffix in ("", "-ground"):
                    x = CENTRE if i == k else -100.0
                    model.body(f"obstacle{i}{suffix}").pos[:] = (x, 0.0, 0.0)
            models.append(model)
        return models

    cases = {"gymnasium HalfCheetah-v5 (plane)": [mujoco.MjModel.from_xml_path(_gymnasium_xml())]}
    if reference_xml is not None:
        cases["reference XML"] = reference()
    cases["ours, optimise=False (reference layout)"] = ours(None, optimise=False)
    cases["ours, all five obstacles"] = ours(list(range(n)))
    cases["ours, one obstacle"] = ours(None)
    cases["ours, all five, merged ground"] = ours(list(range(n)), catalogue=merged)
    cases["ours, one obstacle, merged ground"] = ours(None, catalogue=merged)
    cases["ours, no obstacle (flat ground)"] = [mujoco.MjModel.from_xml_string(build_xml([]))]
    rates: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(rounds):
        for name, models in cases.items():
            rates[name].append(float(np.mean([_rate(m, actions) for m in models])))
    return {name: float(np.median(r)) for name, r in rates.items()}


if __name__ == "__main__":
    for name, rate in benchmark(sys.argv[1] if len(sys.argv) > 1 else None).items():
        print(f"{name:42s} {rate:9.0f} steps/s")
