"""Command line: ``matpg train``, ``evaluate``, ``show`` and the rest.

The CLI only picks files and a few overrides, then calls the library. A user mistake
(bad config, missing file) prints one line to stderr and exits with code 2.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from matpg.config import ConfigError, load_config, parse_override
from matpg.run_folder import RunFolderError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Evolve MAPLE and MATPG agents for multi-task continuous control.")


def fail(message: str) -> None:
    """Print a one-line error and exit with code 2."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=2)


@contextmanager
def user_errors() -> Iterator[None]:
    """A mistake in what the user gave (config, run folder, a path that cannot be
    written) becomes one line on stderr and exit code 2, never a traceback."""
    try:
        yield
    except (ConfigError, RunFolderError) as e:
        fail(str(e))
    except OSError as e:
        fail(f"cannot use {e.filename}: {e.strerror}" if e.filename else str(e))


@contextmanager
def run_errors() -> Iterator[None]:
    """:func:`user_errors`, and a training that lost its evaluation workers (every one
    died, or they keep hanging): one line and exit code 1; the run folder stays
    resumable."""
    from matpg.evaluate.processes import WorkerError

    with user_errors():
        try:
            yield
        except WorkerError as e:
            typer.echo(f"error: {e}; run the same command again to resume", err=True)
            raise typer.Exit(code=1) from None


def _load(config: Path, seed, generations, overrides: list[str], loader=load_config):
    """The config file with ``--seed``, ``--generations`` and ``--set`` applied (``loader``:
    ``load_config``, or ``load_sac_config`` for SAC); a bad one is a one-line error."""
    try:
        sets = dict(parse_override(s) for s in overrides)
        if seed is not None:
            sets["seed"] = seed
        if generations is not None:
            sets["generations"] = generations
        return loader(config, sets)
    except ConfigError as e:
        fail(str(e))


@app.command()
def train(
    config: Annotated[Path, typer.Argument(help="Experiment YAML file (see experiments/).")],
    out: Annotated[Path | None, typer.Option(
        help="Run folder (default results/<name>_s<seed>).")] = None,
    seed: Annotated[int | None, typer.Option(help="Override the run seed.")] = None,
    generations: Annotated[int | None, typer.Option(help="Override the generation count.")] = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes (0: all cores).")] = None,
    set_: Annotated[list[str], typer.Option("--set", help="Override: dotted.key=value "
                                                          "(repeatable).")] = [],  # noqa: B006
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
    share: Annotated[bool, typer.Option(help="Simulate each distinct behaviour once per "
                                             "generation: roots of one effective graph share "
                                             "episodes, episodes share steps while their agents "
                                             "act alike (same results, fewer steps).")] = True,
    executor: Annotated[str | None, typer.Option(help="processes or ray (default: the config's "
                                                      "evaluation.executor); not part of the run, "
                                                      "results are the same.")] = None,
    address: Annotated[str | None, typer.Option(
        help="Ray cluster to use (implies --executor ray; default: RAY_ADDRESS, else a local Ray)."
    )] = None,
    allow_version_change: Annotated[bool, typer.Option(
        help="Resume a run under other versions of MuJoCo, NumPy, Numba, llvmlite, Gymnasium or "
             "Python than it ran with (refused otherwise); the change is recorded in its "
             "versions.csv.")] = False,
) -> None:
    """Train (or resume) one run; writes config.yaml, metrics.csv and champion.npz."""
    from matpg.evolve.train import train as run_train

    cfg = _load(config, seed, generations, set_)
    if workers is not None and workers < 0:
        fail(f"--workers: must be >= 0, found {workers}")
    executor = _check_executor(executor, address)
    out = out or Path("results") / f"{cfg.name}_s{cfg.seed}"
    with run_errors():
        run_train(cfg, out, workers=workers, progress=progress, share=share,
                  executor=executor, address=address,
                  allow_version_change=allow_version_change)
    typer.echo(f"run written to {out}")


def _check_executor(executor: str | None, address: str | None) -> str | None:
    """The executor asked for (``--address`` alone means Ray)."""
    if executor not in (None, "processes", "ray"):
        fail(f"--executor: must be processes or ray, found {executor!r}")
    if address is not None and executor == "processes":
        fail("--address: a Ray cluster's address needs --executor ray")
    return "ray" if address is not None else executor


@app.command()
def sac(
    config: Annotated[Path, typer.Argument(
        help="SAC experiment YAML file (see experiments/sac/).")],
    out: Annotated[Path | None, typer.Option(
        help="Run folder (default results/<name>_s<seed>).")] = None,
    seed: Annotated[int | None, typer.Option(help="Override the run seed.")] = None,
    generations: Annotated[int | None, typer.Option(help="Override the number of blocks of "
                                                         "steps_per_generation steps.")] = None,
    set_: Annotated[list[str], typer.Option("--set", help="Override: dotted.key=value "
                                                          "(repeatable).")] = [],  # noqa: B006
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train the SAC baseline (stable-baselines3; pip install 'matpg[sac]') into a matpg run
    folder, validated on the cases and seeds of a matpg run (finished runs are skipped)."""
    from matpg.config import load_sac_config
    from matpg.envs.batch import env_sizes, env_spec
    from matpg.sac import require_sac, train_sac

    cfg = _load(config, seed, generations, set_, load_sac_config)
    try:
        require_sac()
    except ConfigError as e:
        fail(str(e))
    try:
        env_sizes(env_spec(cfg))
    except Exception as e:  # noqa: BLE001 - gymnasium raises many kinds for a bad env
        fail(f"env: cannot make {cfg.env.id!r} ({str(e).splitlines()[0] if str(e) else e!r})")
    out = out or Path("results") / f"{cfg.name}_s{cfg.seed}"
    with user_errors():
        train_sac(cfg, out, progress=progress)
    typer.echo(f"run written to {out}")


def _champion(path: Path):
    from matpg.core.champion import load_champion

    try:
        return load_champion(path)
    except (ValueError, ConfigError) as e:
        fail(str(e))


def _obstacle_list(text: str, cfg) -> list[int]:
    """The obstacle indices of ``--obstacles`` (comma-separated), checked against the
    catalogue and the champion's environment."""
    from matpg.evolve.train import OBSTACLE_NAMES

    if not cfg.is_obstacles:
        fail(f"--obstacles: the champion's environment {cfg.env.id} has no obstacles")
    try:
        chosen = [int(x) for x in text.split(",")]
    except ValueError:
        fail(f"--obstacles: expected comma-separated indices 0..{len(OBSTACLE_NAMES) - 1}, "
             f"found {text!r}")
    for o in chosen:
        if not 0 <= o < len(OBSTACLE_NAMES):
            fail(f"--obstacles: no obstacle {o} (indices 0..{len(OBSTACLE_NAMES) - 1}: "
                 f"{', '.join(OBSTACLE_NAMES)})")
    return chosen


@app.command()
def evaluate(
    champions: Annotated[list[Path], typer.Argument(help="Champion files, run folders or folders "
                                                         "of run folders.")],
    episodes: Annotated[int, typer.Option(help="Episodes per champion, test and body.")] = 5,
    seed: Annotated[int, typer.Option(help="Seed of the first episode (then +1, +2, ...).")] = 0,
    obstacles: Annotated[str | None, typer.Option(help="Obstacle list, e.g. 0,1: sections drawn "
                                                       "among them (obstacle env).")] = None,
    tests: Annotated[str | None, typer.Option(help="Tests of the grid, comma-separated: k "
                                                   "(obstacle k alone), digits such as 01234 "
                                                   "(sections drawn among them), mixed (the "
                                                   "champion's trained obstacles), plain (its "
                                                   "obstacle-free env). Default: mixed.")] = None,
    body: Annotated[list[str], typer.Option(help="Body-size variant (repeatable): classic, "
                                                 "torso,big, foot,small, ... or all (classic and "
                                                 "the 8 variants).")] = [],  # noqa: B006
    big: Annotated[float, typer.Option(help="Linear factor of the big body variants.")] = 1.2,
    small: Annotated[float, typer.Option(help="Linear factor of the small body variants.")] = 0.8,
    out: Annotated[Path | None, typer.Option(help="Write one row per episode here (CSV, the "
                                                  "published files' columns).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Replay champions on fixed seeds: one champion's returns, or a grid of champions x
    tests x body variants x episodes written as the published CSVs' rows (--out)."""
    import pandas as pd

    from matpg.evaluate.retest import parse_tests, retest
    from matpg.run_folder import atomic_write_bytes
    from obstacles.body import body_scales, variant_labels

    if episodes < 1:
        fail(f"--episodes: must be >= 1, found {episodes}")
    if obstacles is not None and tests is not None:
        fail("--obstacles and --tests: give one of them (--obstacles 0,1 is --tests 01)")
    if out is not None and out.suffix.lower() != ".csv":
        fail(f"--out: the re-test table is a CSV file, found {out}")
    try:
        from matpg.evaluate.retest import find_champions

        paths = find_champions(champions)
        test_list = parse_tests(tests)
        bodies = variant_labels() if "all" in body else list(dict.fromkeys(body or ["classic"]))
        factors = {"big": big, "small": small}
        for b in bodies:
            body_scales(b, factors)
    except ValueError as e:
        fail(str(e))
    for path in paths:
        champ = _champion(path)
        if obstacles is not None:
            test_list = [tuple(dict.fromkeys(_obstacle_list(obstacles, champ.config)))]
    try:
        table = retest(paths, test_list, episodes, seed, bodies, factors)
    except ValueError as e:
        fail(str(e))
    if out is not None:
        with user_errors():
            atomic_write_bytes(out, table.to_csv(index=False).encode())
    grid = out is not None or tests is not None or body or len(paths) > 1
    if not grid:
        if json_out:
            typer.echo(json.dumps({"returns": table["score"].tolist(),
                                   "mean": float(table["score"].mean()),
                                   "lengths": table["steps"].tolist(),
                                   "sections": table["success"].tolist()}))
        else:
            for r in table.itertuples():
                typer.echo(f"seed {r.seedTesting}: return {r.score:.3f} ({r.steps} steps)")
            typer.echo(f"mean return {table['score'].mean():.3f}")
        return
    tested = [("-" if pd.isna(v) else str(v)) for v in table["obstacleTest"]]
    summary = (table.assign(obstacleTest=tested)
               .groupby(["run", "obstacleTest", "bodyChanged"], sort=False)
               .agg(score=("score", "mean"), success=("success", "mean"),
                    episodes=("score", "size")).reset_index())
    if json_out:
        typer.echo(summary.to_json(orient="records"))
    else:
        typer.echo(summary.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    if out is not None:
        typer.echo(f"{len(table)} episodes written to {out}")


@app.command()
def show(
    champion: Annotated[Path, typer.Argument(help="A champion.npz file.")],
    dot: Annotated[Path | None, typer.Option(help="Also write the graph as Graphviz DOT.")] = None,
    usage: Annotated[int, typer.Option(help="Play this many episodes and tell which action vertex "
                                            "acts on which obstacle.")] = 0,
    graph: Annotated[Path | None, typer.Option(help="Draw the graph, SVG or PNG by suffix (needs "
                                                    "Graphviz's dot; the DOT file is written next "
                                                    "to it).")] = None,
    latex: Annotated[bool, typer.Option("--latex", help="Print the formulas as LaTeX align* "
                                                        "blocks.")] = False,
    trace: Annotated[Path | None, typer.Option(help="Play one episode; write which path acts at "
                                                    "each step (CSV) and its plot (PNG and PDF "
                                                    "next to it).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the --trace episode and of the first --usage "
                                           "episode.")] = 0,
    obstacles: Annotated[str | None, typer.Option(help="Obstacles of the --trace episode, e.g. "
                                                       "0,1 (default: the run's).")] = None,
) -> None:
    """Print a champion's graph and its effective programs as formulas over named inputs."""
    from matpg.interpret.export import to_dot, to_latex, to_text, vertex_usage

    if usage < 0:
        fail(f"--usage: must be >= 0, found {usage}")
    if trace is not None and trace.suffix.lower() != ".csv":
        fail(f"--trace: the decision trace is a CSV file, found {trace}")
    if graph is not None and graph.suffix.lower() not in (".svg", ".png"):
        fail(f"--graph: the picture must end in .svg or .png, found {graph}")
    champ = _champion(champion)
    if dot is not None:  # first: an unwritable path fails before any work
        with user_errors():
            dot.write_text(to_dot(champ.population, champ.root, _names(champ)))
    chosen = None if obstacles is None else _obstacle_list(obstacles, champ.config)
    typer.echo((to_latex if latex else to_text)(champ.population, champ.root, _names(champ)))
    if usage:
        from matpg.envs.batch import env_spec, make_batch_env

        cfg = champ.config
        env = make_batch_env(env_spec(cfg), min(usage, 64), cfg.env.backend)
        table = vertex_usage(champ.policy, champ.root, env, range(seed, seed + usage))
        _print_usage(champ, table, usage)
    if dot is not None:
        typer.echo(f"graph written to {dot}")
    if graph is not None:
        _write_graph(champ, graph)
    if trace is not None:
        _write_trace(champ, trace, seed, chosen)


def _names(champ):
    """Input and action names of the champion's task (``matpg.interpret.formulas.Names``)."""
    from matpg.interpret.formulas import Names

    pop = champ.population
    return Names.for_env(champ.config.env.id, pop.pp.n_obs, pop.gp.n_actions)


def _print_usage(champ, table, episodes: int) -> None:
    """``show --usage``: the agent's size and instructions per step, then which action
    vertex acts on which obstacle."""
    from matpg.interpret.export import agent_statistics, statistics_line, vertex_labels

    table.insert(2, "label", table["vertex"].map(vertex_labels(champ.population, champ.root)))
    stats = agent_statistics(champ.population, champ.root)
    stats["instructions_per_step"] = table["instructions"].sum() / table["steps"].sum()
    typer.echo(f"\nagent over {episodes} episodes: {statistics_line(stats)}")
    typer.echo("which action vertex acts (share of steps per obstacle index):")
    typer.echo(table.to_string(index=False))


def _write_graph(champ, path: Path) -> None:
    """``show --graph``: the DOT file and, with Graphviz, the picture."""
    from matpg.interpret.export import to_dot, write_graph_picture

    with user_errors():
        message = write_graph_picture(to_dot(champ.population, champ.root, _names(champ)), path)
    typer.echo(message or f"graph drawn in {path} (DOT: {path.with_suffix('.dot')})")


def _write_trace(champ, path: Path, seed: int, obstacles) -> None:
    """``show --trace``: the CSV, its plot (PNG and PDF) and the path shares per obstacle."""
    from matpg.analysis.plots import plot_decision_trace, save
    from matpg.interpret.trace import obstacle_centres, path_shares, play_episode
    from matpg.run_folder import atomic_write_bytes

    table = play_episode(champ, seed, obstacles)
    with user_errors():
        atomic_write_bytes(path, table.to_csv(index=False).encode())
        figures = save(plot_decision_trace(table, obstacle_centres(table),
                                           f"{path.stem}: seed {seed}, {len(table)} steps"),
                       path.with_suffix(".png"))
    typer.echo(f"\nwhich path acts in the episode of seed {seed} ({len(table)} steps; share "
               "of steps per obstacle index):")
    typer.echo(path_shares(table).to_string(index=False))
    typer.echo(f"trace written to {path}, {', '.join(map(str, figures))}")


@app.command("export")
def export_agent(
    champion: Annotated[Path, typer.Argument(help="A champion.npz file.")],
    out: Annotated[Path, typer.Option(help="The file to write (agent.py or agent.c).")],
    format_: Annotated[str | None, typer.Option("--format", help="python or c (default: by the "
                                                                 "suffix of --out).")] = None,
) -> None:
    """Write the agent as standalone code: a Python module with act(observation), or one
    C file with matpg_act(observation, actions); both compute exactly what matpg does."""
    from matpg.interpret.codegen import FORMATS, SUFFIXES
    from matpg.interpret.codegen import export_agent as generate
    from matpg.run_folder import atomic_write_bytes

    fmt = format_ or SUFFIXES.get(out.suffix.lower())
    if fmt not in FORMATS:
        fail(f"--format: expected one of {', '.join(FORMATS)} (or --out ending in .py or .c), "
             f"found {format_ or out.name!r}")
    champ = _champion(champion)
    source = f"{champion.name}, generation {champ.generation}, {champ.config.env.id}"
    with user_errors():
        atomic_write_bytes(out, generate(champ.population, champ.root, _names(champ), fmt,
                                         source).encode())
    typer.echo(f"agent written to {out}")


@app.command()
def act(
    champion: Annotated[Path, typer.Argument(help="A champion.npz file.")],
    observations: Annotated[Path, typer.Argument(help="A .npy file of (n, n_obs) observations.")],
    out: Annotated[Path, typer.Option(help="The .npy file of (n, n_actions) float64 actions.")],
) -> None:
    """The interpreter's actions for a batch of observations (what an export must match)."""
    from matpg.run_folder import atomic_write_npy

    champ = _champion(champion)
    try:
        obs = np.load(observations, allow_pickle=False)
    except (OSError, ValueError) as e:
        fail(f"{observations}: not a .npy array ({str(e).splitlines()[0]})")
    n_obs = champ.policy.n_obs
    if obs.ndim != 2 or obs.shape[1] != n_obs or obs.dtype.kind not in "fiu":
        fail(f"{observations}: expected a real (n, {n_obs}) array, found {obs.dtype} "
             f"{obs.shape}")
    actions = champ.policy.act(np.full(len(obs), champ.root, np.int32), obs.astype(np.float64))
    with user_errors():
        atomic_write_npy(out, actions)
    typer.echo(f"{len(actions)} actions written to {out}")


def _no_offscreen_gl(error: Exception) -> None:
    """Fail with the one line that says how to get an offscreen OpenGL backend."""
    import os

    from matpg.interpret.video import NO_GL_HINT

    reason = str(error).splitlines()[0] if str(error) else type(error).__name__
    fail(f"cannot render offscreen with MUJOCO_GL={os.environ.get('MUJOCO_GL', '')} "
         f"({reason}); {NO_GL_HINT}")


@app.command()
def render(
    champion: Annotated[Path, typer.Argument(help="A champion.npz file.")],
    out: Annotated[Path, typer.Option(help="The video: .mp4 or .gif.")],
    obstacles: Annotated[str | None, typer.Option(help="Obstacles of the episode, e.g. 0,1 "
                                                       "(default: the run's).")] = None,
    seed: Annotated[int, typer.Option(help="Episode seed (as evaluate and show --trace).")] = 0,
    steps: Annotated[int | None, typer.Option(help="Steps at most (default: the run's episode "
                                                   "length).")] = None,
    width: Annotated[int, typer.Option(help="Frame width in pixels (even).")] = 640,
    height: Annotated[int, typer.Option(help="Frame height in pixels (even).")] = 360,
) -> None:
    """Play one episode offscreen on the CPU and write it as a video, one frame per step."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless; must precede importing mujoco
    from matpg.interpret.video import FORMATS

    if out.suffix.lower() not in FORMATS:
        fail(f"--out: the video must end in .mp4 or .gif, found {out}")
    if width < 16 or height < 16 or width % 2 or height % 2:
        fail(f"--width/--height: need even sizes of at least 16 pixels, found {width}x{height}")
    if steps is not None and steps < 1:
        fail(f"--steps: must be >= 1, found {steps}")
    champ = _champion(champion)
    chosen = None if obstacles is None else _obstacle_list(obstacles, champ.config)
    try:
        import mujoco  # noqa: F401 - loads the GL backend that MUJOCO_GL names
    except Exception as e:  # noqa: BLE001 - a missing GL library is an environment problem
        _no_offscreen_gl(e)
    from matpg.interpret.video import render_episode

    with user_errors():
        try:
            trace = render_episode(champ, out, seed, chosen, steps, width, height)
        except RuntimeError as e:
            _no_offscreen_gl(e)
    typer.echo(f"{len(trace)} frames written to {out}")


@app.command()
def bench(
    env: Annotated[str | None, typer.Option(help="Environment id (default: the obstacle env; "
                                                 "HalfCheetah-v5 for Gymnasium's model).")] = None,
    workers: Annotated[int, typer.Option(help="Workers for the parallel measurement (0: all "
                                              "cores).")] = 0,
    seconds: Annotated[float, typer.Option(help="Seconds per measurement.")] = 5.0,
    sims: Annotated[int, typer.Option(help="Simulations per worker.")] = 64,
    ground: Annotated[str | None, typer.Option(help="The obstacle env's ground model: reference, "
                                                    "merged or plane (default: the env's, "
                                                    "reference).")] = None,
    single_model: Annotated[bool, typer.Option(help="The obstacle env on one model holding all "
                                                    "its obstacles (as the Gymnasium env), not "
                                                    "one model per obstacle: same episodes, for "
                                                    "comparisons.")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    instructions: Annotated[bool, typer.Option(help="Count the instructions per step of the same "
                                                    "loops under valgrind's callgrind instead of "
                                                    "timing them (deterministic where timings are "
                                                    "noisy; minutes).")] = False,
    episodes: Annotated[int | None, typer.Option(help="With --instructions: episodes each loop "
                                                      "plays (default: --sims, a full batch; 64 "
                                                      "take about 30 minutes on 2 cores).")] = None,
) -> None:
    """Evaluation throughput with MAPLE-sized policies against a plain mj_step loop."""
    from gymnasium.error import Error as GymError

    from matpg.bench.loops import DEFAULT_ENV
    from matpg.bench.throughput import format_bench, run_bench
    from matpg.evaluate.processes import default_workers
    from obstacles.catalogue import GROUNDS

    if workers < 0 or seconds <= 0 or sims < 1:
        fail("--workers must be >= 0, --seconds > 0 and --sims >= 1")
    kwargs = {}
    if ground is not None:
        if env not in (None, DEFAULT_ENV):
            fail(f"--ground: only for the obstacle env ({DEFAULT_ENV}), not {env}")
        if ground not in GROUNDS:
            fail(f"--ground: expected one of {', '.join(GROUNDS)}, found {ground!r}")
        kwargs["ground"] = ground
    if single_model and env not in (None, DEFAULT_ENV):
        fail(f"--single-model: only for the obstacle env ({DEFAULT_ENV}), not {env}")
    if instructions:
        _bench_instructions(env, kwargs, episodes, sims, single_model, json_out)
        return
    if episodes is not None:
        fail("--episodes: only with --instructions (the timed benchmark sizes its runs by "
             "--seconds)")
    try:
        result = run_bench(env, workers or default_workers(), seconds=seconds, sims=sims,
                           env_kwargs=kwargs, single_model=single_model)
    except (ValueError, KeyError, GymError) as e:
        fail(f"--env {env}: {str(e).splitlines()[0]}")
    typer.echo(json.dumps(result) if json_out else format_bench(result))


def _bench_instructions(env: str | None, kwargs: dict, episodes: int | None, sims: int,
                        single_model: bool, json_out: bool) -> None:
    """``matpg bench --instructions``: :func:`matpg.bench.callgrind.count_instructions`."""
    from gymnasium.error import Error as GymError

    from matpg.bench.callgrind import ValgrindUnavailable, count_instructions, format_instructions

    if episodes is not None and episodes < 1:
        fail(f"--episodes: must be >= 1, found {episodes}")
    if single_model:
        fail("--single-model: not with --instructions (it counts the default layout)")
    try:
        result = count_instructions(env, kwargs, episodes=episodes, sims=sims)
    except ValgrindUnavailable as e:
        fail(f"--instructions: {e}")
    except (ValueError, KeyError, GymError) as e:
        fail(f"--env {env}: {str(e).splitlines()[0]}")
    typer.echo(json.dumps(result) if json_out else format_instructions(result))


@app.command()
def ablate(
    study: Annotated[Path, typer.Argument(help="Study YAML: configs x obstacle subsets x seeds.")],
    workers: Annotated[int | None, typer.Option(
        help="Worker processes per run (0: all cores); with --executor ray, the study's Ray actors "
             "(default: one per CPU of the cluster).")] = None,
    only: Annotated[str | None, typer.Option(
        help="Only runs whose folder name contains this.")] = None,
    dry_run: Annotated[bool, typer.Option(help="List the runs without training.")] = False,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
    share: Annotated[bool, typer.Option(help="Simulate each distinct behaviour once per "
                                             "generation: roots of one effective graph share "
                                             "episodes, episodes share steps while their agents "
                                             "act alike (same results, fewer steps).")] = True,
    executor: Annotated[str | None, typer.Option(help="processes (runs one after the other) or "
                                                      "ray (several runs at once on one pool of "
                                                      "actors over the cluster); default: the "
                                                      "configs' evaluation.executor. Not part of "
                                                      "the runs: results are the same.")] = None,
    address: Annotated[str | None, typer.Option(
        help="Ray cluster to use (implies --executor ray; default: RAY_ADDRESS, else a local Ray)."
    )] = None,
    runs_at_once: Annotated[int | None, typer.Option(help="With ray: runs played at once "
                                                          "(default: one per 8 actors, at least "
                                                          "2).")] = None,
    allow_version_change: Annotated[bool, typer.Option(
        help="Resume a run under other versions of MuJoCo, NumPy, Numba, llvmlite, Gymnasium or "
             "Python than it ran with (refused otherwise); the change is recorded in its "
             "versions.csv.")] = False,
) -> None:
    """Run a study (resumable: finished runs are skipped, partial ones resume)."""
    from matpg.evolve.study import load_study, run_study

    if workers is not None and workers < 0:
        fail(f"--workers: must be >= 0, found {workers}")
    if runs_at_once is not None and runs_at_once < 1:
        fail(f"--runs-at-once: must be >= 1, found {runs_at_once}")
    executor = _check_executor(executor, address)
    with run_errors():
        name, runs, out = load_study(study)
        if dry_run:
            for r in runs:
                if not only or only in r.out.name:
                    typer.echo(str(r.out))
            return
        folders = run_study(study, workers=workers, progress=progress, only=only, share=share,
                            executor=executor, address=address, runs_at_once=runs_at_once,
                            allow_version_change=allow_version_change)
    typer.echo(f"{name}: {len(folders)} run(s) in {out}")


@app.command()
def stats(
    runs: Annotated[list[Path] | None, typer.Argument(help="Run folders, folders of run folders, "
                                                           "and re-test tables (CSV of matpg "
                                                           "evaluate --out).")] = None,
    out: Annotated[Path | None, typer.Option(help="Folder for tables and figures.")] = None,
    reference: Annotated[bool, typer.Option(
        "--reference", help="The paper's tables and figures from the authors' published data."
    )] = False,
    reference_dir: Annotated[Path | None, typer.Option(help="The authors' data (default "
                                                            "../shared/reference).")] = None,
    against: Annotated[str, typer.Option(help="Configuration the Welch tests compare to the "
                                              "others.")] = "Lexi. MATPG",
) -> None:
    """Summary tables, Welch tests and figures (PNG and PDF) of runs, or of the paper."""
    from matpg.analysis import reference as published
    from matpg.analysis import report

    missing = [str(r) for r in runs or [] if not r.exists()]
    if missing:
        fail(f"{missing[0]}: no such run folder")
    if reference:
        with user_errors():
            try:
                paths = published.write_reference_report(
                    reference_dir, out or Path("results/paper"), overlay_runs=runs or None)
            except FileNotFoundError as e:
                fail(f"reference data not found ({e}); pass --reference-dir")
    else:
        if not runs:
            fail("give run folders, or --reference for the paper's own data")
        folders, tables = [], []
        for r in runs:
            if r.is_file() and r.suffix.lower() == ".csv":
                tables.append(r)  # a re-test table (matpg evaluate --out)
            elif (r / "metrics.csv").exists() or not r.is_dir():
                folders.append(r)
            else:
                folders += sorted(p.parent for p in r.glob("*/metrics.csv"))
        if not folders and not tables:
            fail(f"no run folder (with metrics.csv) in {', '.join(map(str, runs))}")
        with user_errors():
            try:
                paths = report.write_run_report(folders, out or Path("results/report"),
                                                against, retests=tables)
            except (ValueError, KeyError) as e:
                fail(str(e).strip("'\""))
    for p in paths:
        typer.echo(str(p))


obstacles_app = typer.Typer(no_args_is_help=True, help="The obstacle Half Cheetah benchmark.")
app.add_typer(obstacles_app, name="obstacles")


@obstacles_app.command("render")
def obstacles_render(
    out: Annotated[Path, typer.Option(
        help="Folder for the PNG files.")] = Path("results/obstacles"),
    width: Annotated[int, typer.Option(help="Image width in pixels.")] = 960,
    height: Annotated[int, typer.Option(help="Image height in pixels.")] = 540,
) -> None:
    """Write a PNG of each obstacle with the cheetah in front of it (offscreen)."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless; must precede importing mujoco
    if width < 16 or height < 16:
        fail(f"--width/--height: need at least 16 pixels, found {width}x{height}")
    from obstacles.render import render_obstacles

    with user_errors():
        out.mkdir(parents=True, exist_ok=True)
    try:
        paths = render_obstacles(out, width, height)
    except Exception as e:  # noqa: BLE001 - no GL backend is an environment problem
        fail(f"cannot render offscreen with MUJOCO_GL={os.environ['MUJOCO_GL']} ({e}); "
             "install libegl1 libegl-mesa0 libgl1-mesa-dri, or libosmesa6 and set "
             "MUJOCO_GL=osmesa")
    for p in paths:
        typer.echo(str(p))


@obstacles_app.command("compare-ground")
def obstacles_compare_ground(
    champion: Annotated[Path, typer.Argument(help="A champion.npz file of the obstacle env.")],
    episodes: Annotated[int, typer.Option(help="Episodes per obstacle and model.")] = 100,
    seed: Annotated[int, typer.Option(help="Seed of the first episode (then +1, +2, ...).")] = 0,
    obstacles: Annotated[str, typer.Option(
        help="Obstacles to test, e.g. 0,1,2,3,4.")] = "0,1,2,3,4",
    ground: Annotated[str, typer.Option(help="The ground compared with the reference: merged or "
                                             "plane.")] = "merged",
    out: Annotated[Path | None, typer.Option(help="Folder for episodes.csv, comparison.csv "
                                             "and comparison.md.")] = None,
) -> None:
    """Play a champion on each obstacle with the reference ground and another (merged or
    plane) and test whether its returns differ (Welch t-test, Kolmogorov-Smirnov), with each
    model's speed."""
    from matpg.bench.ground_check import compare_grounds, comparison_markdown, play_grounds
    from matpg.envs.batch import env_spec
    from matpg.run_folder import atomic_write_bytes

    if episodes < 2:
        fail(f"--episodes: need at least 2 per obstacle for the tests, found {episodes}")
    if ground not in ("merged", "plane"):
        fail(f"--ground: expected merged or plane, found {ground!r}")
    champ = _champion(champion)
    chosen = _obstacle_list(obstacles, champ.config)
    rows = play_grounds(champ.policy, champ.root, env_spec(champ.config), chosen, episodes, seed,
                        other=ground)
    table = compare_grounds(rows)
    text = comparison_markdown(table, f"{champion}, generation {champ.generation}")
    typer.echo(text)
    if out is not None:
        with user_errors():
            out.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(out / "episodes.csv", rows.to_csv(index=False).encode())
            atomic_write_bytes(out / "comparison.csv", table.to_csv(index=False).encode())
            atomic_write_bytes(out / "comparison.md", text.encode())


def main() -> None:
    """Entry point of the ``matpg`` console script (Ctrl-C, which typer turns into exit
    code 130, says how to go on)."""
    try:
        app()
        code = 0
    except KeyboardInterrupt:
        code = 130
    except SystemError as e:
        # Ctrl-C while a Numba kernel runs: Python reports the kernel's return with the
        # pending KeyboardInterrupt as a SystemError caused by it.
        if not isinstance(e.__cause__ or e.__context__, KeyboardInterrupt):
            raise
        code = 130
    except SystemExit as e:
        code = e.code
    if code == 130:
        typer.echo("interrupted; run the same command again to resume", err=True)
    sys.exit(code)
