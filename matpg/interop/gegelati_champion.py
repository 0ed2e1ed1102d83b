"""Gegelati graph files as matpg champions (``matpg import``) and back (``matpg export
--format gegelati``), for the application's tasks (``matpg.envs.gegelati_app``).
"""

from __future__ import annotations

import re
from pathlib import Path

from matpg.interop.gegelati import (
    DotGraph,
    GegelatiError,
    check_task,
    graph_arrays,
    largest_observation,
    read_dot,
)
from matpg.interop.gegelati_params import config_from_params, read_params
from obstacles.mujoco210 import check_capsule_inertia


def task_of(name: str):
    """The application's task ``name`` (``matpg.envs.gegelati_app.TASKS``).

    Raises:
        GegelatiError: an unknown task.
    """
    from matpg.envs.gegelati_app import TASKS

    if name not in TASKS:
        raise GegelatiError(f"--task: expected one of {', '.join(TASKS)}, found {name!r}")
    return TASKS[name]


def dot_champion(g: DotGraph, task: str, params: dict | None = None, seed: int = 0,
                 name: str | None = None, observations: int | None = None,
                 capsule_inertia: str = "mujoco210"):
    """A parsed graph as a matpg agent of the application's ``task``.

    ``params`` (:func:`read_params`) gives the run's settings (:func:`config_from_params`);
    without it the config is matpg's defaults with ``graph.algorithm`` matpg when the graph
    has a team. Either way the environment is the task's (``matpg.envs.gegelati_app``) and
    ``program.n_constants`` is twice the longest program (two constants per line).

    The ant has two observations: 27 (qpos[2:], the code's default, the MATPG runs') and
    29 (x and y included, the MAPLE runs'; docs/gegelati.md). ``observations`` picks one;
    by default a graph that reads observation 27 or 28, or whose ``params`` are MAPLE's
    (``ratioTeamsOverActions`` 0), is an agent of the 29-observation ant.

    ``capsule_inertia`` (``env.kwargs``; :mod:`obstacles.mujoco210`): by default the
    capsule masses and inertias of MuJoCo 2.1.0, the bodies the GECCO runs trained on;
    ``"exact"`` for the current MuJoCo's.

    Returns:
        ``(population, root, config, generation, notes)``: ``generation`` is the run's last
        (``nbGenerations - 1``; 0 without ``params``), ``notes`` lines worth telling.

    Raises:
        GegelatiError: a graph that is not one of ``task``'s agents (:func:`check_task`), or
            settings that make no valid config.
    """
    from matpg.config import ConfigError, config_from_dict
    from matpg.core.population import Population, build_params

    info = task_of(task)
    notes: list[str] = []
    try:
        kwargs = {"capsule_inertia": check_capsule_inertia(capsule_inertia)}
    except ValueError as e:
        raise GegelatiError(f"--{e}") from None
    n_obs = info.n_obs
    if observations is not None and observations != info.n_obs \
            and not (task == "ant" and observations == 29):
        raise GegelatiError(f"--observations: {task} has {info.n_obs} observations"
                            f"{' (or 29 with x and y)' if task == 'ant' else ''}, "
                            f"found {observations}")
    if task == "ant":
        maple = (params or {}).get("mutation", {}).get("tpg", {}).get(
            "ratioTeamsOverActions") in (0, 0.0)
        wide = largest_observation(g) >= info.n_obs
        if observations == 29 or (observations is None and (wide or maple)):
            n_obs = 29
            kwargs["exclude_current_positions_from_observation"] = False
            why = (f"reads observation {largest_observation(g)}" if wide
                   else "MAPLE's parameters" if maple and observations is None
                   else "--observations 29")
            notes.append(f"{g.source}: the ant with x and y in its observation (29 inputs, "
                         f"as the MAPLE runs): {why}")
    check_task(g, n_obs, info.n_actions, task)
    arrays, root, n_constants = graph_arrays(g)
    data, _ = config_from_params(params or {}, task)
    data.setdefault("graph", {})
    if "algorithm" not in data["graph"]:
        data["graph"]["algorithm"] = "matpg" if g.teams else "maple"
    data["program"] = {**data.get("program", {}), "n_constants": n_constants}
    env = data.get("env", {})
    data["env"] = {**env, "id": info.env_id, "kwargs": {**env.get("kwargs", {}), **kwargs}}
    data.setdefault("generations", info.generations)
    data["name"] = name or f"gegelati_{task}"
    data["seed"] = int(seed)
    try:
        cfg = config_from_dict(data)
    except ConfigError as e:
        raise GegelatiError(f"the run's settings make no matpg config: {e}") from None
    pp, gp = build_params(cfg, n_obs, info.n_actions)
    pop = Population.from_arrays(arrays, pp, gp)
    generation = cfg.generations - 1 if params else 0
    return pop, root, cfg, generation, notes


def import_dot(path: str | Path, task: str, out: str | Path, params: str | Path | None = None,
               seed: int | None = None, observations: int | None = None,
               capsule_inertia: str = "mujoco210") -> list[str]:
    """Write the champion file ``out`` of the graph file ``path`` (an agent of ``task``).

    ``seed`` (the run's, for the champion's config; default: the N of ``out_best.N.dot``,
    else 0); ``params`` an ``exported_params.json``; ``observations`` and
    ``capsule_inertia`` as :func:`dot_champion`. Returns the notes of :func:`dot_champion`.

    Raises:
        GegelatiError: see :func:`read_dot`, :func:`read_params` and :func:`dot_champion`.
    """
    from matpg.core.champion import save_champion

    path = Path(path)
    g = read_dot(path)
    settings = read_params(params) if params is not None else None
    if seed is None:
        m = re.search(r"out_best\.(\d+)", path.name)
        seed = int(m[1]) if m else 0
    algo = path.parent.parent.name if path.parent.parent.name in ("MAPLE", "MATPG") else None
    name = f"gegelati_{algo.lower()}_{task}" if algo else f"gegelati_{task}"
    pop, root, cfg, generation, notes = dot_champion(g, task, settings, seed, name,
                                                      observations, capsule_inertia)
    save_champion(Path(out), pop, root, cfg, generation, pop.pp.n_obs, pop.gp.n_actions)
    return notes


def export_dot(champion: str | Path, out: str | Path) -> None:
    """Write the agent of a champion file as a Gegelati graph file (``to_dot``).

    Raises:
        ValueError: not a champion file (``load_champion``).
        OSError: ``out`` cannot be written.
    """
    from matpg.core.champion import load_champion
    from matpg.interop.gegelati import to_dot
    from matpg.run_folder import atomic_write_bytes

    champ = load_champion(champion)
    header = (f"matpg from {Path(champion).name}, generation {champ.generation}, "
              f"{champ.config.env.id}")
    atomic_write_bytes(Path(out), to_dot(champ.population, champ.root, header).encode())


__all__ = ["dot_champion", "export_dot", "import_dot", "task_of"]
