"""The commands that train and replay: ``train``, ``sac``, ``evaluate``, ``ablate``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from matpg.cli.common import (
    app,
    check_executor,
    config_from_options,
    fail,
    obstacle_list,
    read_champion,
    run_errors,
    user_errors,
)
from matpg.config import ConfigError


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
    from matpg.evaluate.pool import check_local_workers
    from matpg.evolve.train import train as run_train

    cfg = config_from_options(config, seed, generations, set_)
    if workers is not None and workers < 0:
        fail(f"--workers: must be >= 0, found {workers}")
    executor = check_executor(executor, address)
    out = out or Path("results") / f"{cfg.name}_s{cfg.seed}"
    with run_errors():
        if (executor or cfg.evaluation.executor) == "processes":  # Ray counts its own
            check_local_workers(cfg.evaluation.workers if workers is None else workers,
                                "evaluation.workers" if workers is None else "--workers")
        run_train(cfg, out, workers=workers, progress=progress, share=share,
                  executor=executor, address=address,
                  allow_version_change=allow_version_change)
    typer.echo(f"run written to {out}")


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
    """Train the SAC baseline (stable-baselines3; pip install 'matpg\\[sac]') into a matpg run
    folder, validated on the cases and seeds of a matpg run (finished runs are skipped)."""
    from matpg.config import load_sac_config
    from matpg.envs.batch import env_sizes, env_spec
    from matpg.sac import require_sac, train_sac

    cfg = config_from_options(config, seed, generations, set_, load_sac_config)
    try:
        require_sac()
    except ConfigError as e:
        fail(str(e))
    try:
        env_sizes(env_spec(cfg))
    except ConfigError as e:  # made, but its actions are not continuous
        fail(str(e))
    except Exception as e:  # noqa: BLE001 - gymnasium raises many kinds for a bad env
        fail(f"env: cannot make {cfg.env.id!r} ({str(e).splitlines()[0] if str(e) else e!r})")
    out = out or Path("results") / f"{cfg.name}_s{cfg.seed}"
    with user_errors():
        train_sac(cfg, out, progress=progress)
    typer.echo(f"run written to {out}")


@app.command()
def evaluate(
    champions: Annotated[list[Path], typer.Argument(help="Champion files, run folders or folders "
                                                         "of run folders.")],
    episodes: Annotated[int, typer.Option(help="Episodes per champion, test and body.")] = 5,
    seed: Annotated[int, typer.Option(help="Seed of the first episode (then +1, +2, ...).")] = 0,
    obstacles: Annotated[str | None, typer.Option(help="Obstacle list, e.g. 0,1 or wall,hurdle: "
                                                       "sections drawn among them (obstacle "
                                                       "env).")] = None,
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
    if seed < 0:
        fail(f"--seed: episode seeds must be >= 0, found {seed}")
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
    # --obstacles names are read in each champion's own registry (its obstacle file may
    # number them differently), so each champion gets its own test.
    plans = ([([p], [tuple(dict.fromkeys(obstacle_list(obstacles, read_champion(p).config)))])
              for p in paths] if obstacles is not None else [(paths, test_list)])
    try:
        table = pd.concat([retest(ps, ts, episodes, seed, bodies, factors) for ps, ts in plans],
                          ignore_index=True)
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
    from matpg.evolve.study import chosen_runs, load_study, run_state, run_study

    if workers is not None and workers < 0:
        fail(f"--workers: must be >= 0, found {workers}")
    if runs_at_once is not None and runs_at_once < 1:
        fail(f"--runs-at-once: must be >= 1, found {runs_at_once}")
    executor = check_executor(executor, address)
    with run_errors():
        name, runs, out = load_study(study)
        chosen = chosen_runs(study, runs, only, workers, executor)
        if dry_run:  # each run folder and what the study would do with it
            width = max(len(str(r.out)) for r in chosen)
            for r in chosen:
                typer.echo(f"{str(r.out):<{width}}  {run_state(r)}")
            return
        folders = run_study(study, workers=workers, progress=progress, only=only, share=share,
                            executor=executor, address=address, runs_at_once=runs_at_once,
                            allow_version_change=allow_version_change)
    typer.echo(f"{name}: {len(folders)} run(s) in {out}")

