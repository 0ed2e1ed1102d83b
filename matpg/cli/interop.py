"""The commands of matpg.interop (registered on ``matpg.cli.app``): ``matpg
import`` (a Gegelati graph file as a champion), ``matpg config from-gegelati`` (a parameter
file as a config), ``matpg gecco-agents`` (the GECCO 2025 agents re-evaluated) and ``matpg
export --format gegelati``. A user mistake is one line on stderr and exit code 2, as every
matpg command.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from matpg.cli.common import fail, user_errors


def export_gegelati(champion: Path, out: Path) -> None:
    """``matpg export --format gegelati``: the agent as a Gegelati graph file."""
    from matpg.config import ConfigError
    from matpg.core.champion import load_champion
    from matpg.interop.gegelati_champion import export_dot

    try:
        load_champion(champion)
    except (ValueError, ConfigError) as e:
        fail(str(e))
    with user_errors():
        export_dot(champion, out)
    typer.echo(f"agent written to {out} (Gegelati graph file)")


def import_agent(
    agent: Annotated[Path, typer.Argument(help="A Gegelati graph file (.dot), e.g. the GECCO "
                                               "2025 artifact's out_best.0.p0.hopper.dot.")],
    task: Annotated[str, typer.Option(help="The application's task: half_cheetah, hopper, "
                                           "walker2d, ant, humanoid or "
                                           "inverted_double_pendulum.")],
    out: Annotated[Path, typer.Option(help="The champion file to write (.npz).")],
    params: Annotated[Path | None, typer.Option(help="The run's exported_params.json (its "
                                                     "settings go into the champion's "
                                                     "config).")] = None,
    seed: Annotated[int | None, typer.Option(help="The run's seed, for the config (default: N "
                                                  "of out_best.N..., else 0).")] = None,
    observations: Annotated[int | None, typer.Option(help="Ant only: 27 (qpos[2:]) or 29 (x, y "
                                                          "included, the MAPLE runs'); default "
                                                          "from the graph and --params.")] = None,
    capsule_inertia: Annotated[str, typer.Option(help="The bodies' capsule masses and inertias: "
                                                      "mujoco210 (those of MuJoCo 2.1.0, which "
                                                      "the GECCO runs had) or exact (the "
                                                      "current MuJoCo's).")] = "mujoco210",
) -> None:
    """Turn a Gegelati graph file into a matpg champion of the application's task (its
    environment: matpg.envs.gegelati_app), for evaluate, show, export, act and render."""
    from matpg.interop.gegelati import GegelatiError
    from matpg.interop.gegelati_champion import import_dot

    if out.suffix.lower() != ".npz":
        fail(f"--out: a champion file ends in .npz, found {out}")
    try:
        with user_errors():
            notes = import_dot(agent, task, out, params, seed, observations, capsule_inertia)
    except GegelatiError as e:
        fail(str(e))
    for note in notes:
        typer.echo(note)
    typer.echo(f"champion written to {out}; its validation episodes: matpg evaluate {out} "
               "--seed 6416846135168433 --episodes 20")


def config_from_gegelati(
    params: Annotated[Path, typer.Argument(help="A Gegelati exported_params.json.")],
    out: Annotated[Path, typer.Option(help="The matpg config to write (YAML).")],
    task: Annotated[str | None, typer.Option(help="The application's task for env.id (default: "
                                                  "from the file's name or folder, if it "
                                                  "names one).")] = None,
    strict: Annotated[bool, typer.Option(help="Write nothing and exit with code 2 when a "
                                              "setting has no counterpart.")] = False,
) -> None:
    """Write the settings of a Gegelati parameter file that map to matpg as a config, with
    one line on stderr for each setting that has no counterpart."""
    import yaml

    from matpg.config import ConfigError, config_from_dict
    from matpg.envs.gegelati_app import TASKS
    from matpg.interop.gegelati import GegelatiError
    from matpg.interop.gegelati_params import config_from_params, read_params
    from matpg.run_folder import atomic_write_bytes

    if task is not None and task not in TASKS:
        fail(f"--task: expected one of {', '.join(TASKS)}, found {task!r}")
    if task is None:
        named = [t for t in TASKS if f".{t}." in params.name or params.parent.name == t]
        task = named[0] if named else None
    try:
        data, left_out = config_from_params(read_params(params), task)
    except GegelatiError as e:
        fail(str(e))
    for line in left_out:
        typer.echo(f"{'error' if strict else 'left out'}: {params}: {line}", err=True)
    if strict and left_out:
        raise typer.Exit(code=2)
    algorithm = data.get("graph", {}).get("algorithm", "maple")
    data = {"name": f"gegelati_{algorithm}_{task or 'task'}", **data}
    try:
        config_from_dict(data)
    except ConfigError as e:
        fail(f"{params}: the settings make no matpg config ({e})")
    text = (f"# From {params.name} (matpg config from-gegelati); settings without a "
            f"counterpart: {len(left_out)}\n" + yaml.safe_dump(data, sort_keys=False))
    with user_errors():
        atomic_write_bytes(out, text.encode())
    env = "" if task else " (no task named: env is matpg's default)"
    typer.echo(f"config written to {out}{env}")


def gecco_agents(
    agents: Annotated[Path | None, typer.Argument(
        help="Folder of {MAPLE,MATPG}/{task}/out_best.N.dot and exported_params.json (default: "
             "gecco2025/agents of the authors' data, matpg reference fetch).")] = None,
    logs: Annotated[Path | None, typer.Option(
        help="The runs' logs: GECCO-2025's logs/ folder ({algo}/{task}/out.N.p0.{task}.std), "
             "or a folder laid out as the agents' (default: the agents' folder, where matpg "
             "reference fetch keeps out.N.std).")] = None,
    task: Annotated[list[str], typer.Option(help="Task (repeatable; default half_cheetah).")
                    ] = [],  # noqa: B006
    episodes: Annotated[int, typer.Option(help="Validation episodes per agent.")] = 20,
    out: Annotated[Path, typer.Option(help="Folder for table.csv, episodes.csv, README.md "
                                           "and the figure.")] = Path("results/gecco_agents"),
    capsule_inertia: Annotated[str, typer.Option(help="The bodies' capsule masses and inertias: "
                                                      "mujoco210 (MuJoCo 2.1.0's, the runs') "
                                                      "or exact (the current MuJoCo's).")
                               ] = "mujoco210",
) -> None:
    """Import the GECCO 2025 agents, play them on the application's validation episodes and
    compare with their runs' logged validation scores."""
    from matpg.envs.gegelati_app import TASKS
    from matpg.interop.gecco import (
        evaluate_agents,
        gecco_table,
        logged_scores,
        ratios_summary,
        write_report,
    )
    from matpg.interop.gegelati import GegelatiError
    from obstacles.mujoco210 import CAPSULE_INERTIA

    tasks = task or ["half_cheetah"]
    for t in tasks:
        if t not in TASKS:
            fail(f"--task: expected one of {', '.join(TASKS)}, found {t!r}")
    if episodes < 1:
        fail(f"--episodes: must be >= 1, found {episodes}")
    if capsule_inertia not in CAPSULE_INERTIA:
        fail(f"--capsule-inertia: expected one of {', '.join(CAPSULE_INERTIA)}, "
             f"found {capsule_inertia!r}")
    if agents is None:
        from matpg.reference_files import ReferenceMissing, find_dir

        try:
            agents = find_dir(need="gecco2025/agents/MAPLE/half_cheetah/out_best.0.dot"
                              ) / "gecco2025" / "agents"
        except ReferenceMissing as e:
            fail(str(e))
    logs = agents if logs is None else logs
    if not agents.is_dir():
        fail(f"{agents}: no such folder of agents")
    if not logs.is_dir():
        fail(f"--logs {logs}: no such folder (GECCO-2025's logs/)")
    logged = logged_scores(logs, tasks)
    if logged.empty:
        fail(f"--logs {logs}: no run log of {', '.join(tasks)} (expected "
             "{algo}/{task}/out.N.p0.{task}.std as in GECCO-2025's logs/, or out.N.std beside "
             "the agents as matpg reference fetch keeps them)")
    try:
        played = evaluate_agents(agents, tasks, episodes=episodes,
                                 capsule_inertia=capsule_inertia)
    except GegelatiError as e:
        fail(str(e))
    if played.empty:
        fail(f"{agents}: no agent of {', '.join(tasks)}")
    table = gecco_table(played, logged)
    command = ("matpg gecco-agents " + str(agents) + f" --logs {logs} "
               + " ".join(f"--task {t}" for t in tasks) + f" --episodes {episodes} --out {out}"
               + f" --capsule-inertia {capsule_inertia}")
    with user_errors():
        paths = write_report(table, played, out, command)
    typer.echo(ratios_summary(table))
    for p in paths:
        typer.echo(str(p))


def register(app: typer.Typer) -> None:
    """Add the commands to the ``matpg`` application."""
    app.command("import")(import_agent)
    app.command("gecco-agents")(gecco_agents)
    config_app = typer.Typer(no_args_is_help=True,
                             help="Configs from other systems' settings.")
    config_app.command("from-gegelati")(config_from_gegelati)
    app.add_typer(config_app, name="config")


__all__ = ["config_from_gegelati", "export_gegelati", "fail", "gecco_agents", "import_agent",
           "register", "user_errors"]
