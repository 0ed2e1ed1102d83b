"""The generation loop: evaluate roots, select, validate, populate, remove (SPEC section 4).

``train(cfg, out_dir)`` writes a run folder:

- ``config.yaml``: the resolved configuration;
- ``metrics.csv``: one row per generation (see :data:`METRIC_COLUMNS` and per-task and
  per-validation-case columns);
- ``task_scores.csv``: per generation and task, min / mean / max of the roots' scores;
- ``scores/gen_XXXXX.npy``: the (root x task) score matrix of each generation, float64;
- ``champion.npz``: the best root at the last validation, on the last case (mixed);
  ``champions/<case>.npz`` the best root of each case (see ``matpg.core.champion``);
- ``checkpoint.npz``: the population after the last finished generation, with a format
  version and a checksum (``matpg.run_folder.write_checkpoint``). Running the same command
  again resumes from it and gives the same results as an uninterrupted run; the same
  command with a larger ``--generations`` extends a finished run (see
  :func:`plan_folder`).

Every file is written atomically (temporary file, then rename); one process at a time
uses a run folder.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from matpg import interrupt, versions
from matpg import rng as streams
from matpg.config import (
    ConfigError,
    ExperimentConfig,
    config_differences,
    config_from_dict,
    dump_config,
    to_dict,
)
from matpg.core.champion import save_champion
from matpg.core.population import Population, build_params
from matpg.envs.batch import env_sizes, env_spec, make_batch_env
from matpg.evaluate import prefix, sharing
from matpg.evaluate.jobs import Jobs, Results
from matpg.evaluate.pool import make_evaluator
from matpg.evaluate.processes import Evaluator
from matpg.evolve import selection
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX
from matpg.run_folder import (
    NewerCheckpointError,
    RunFolderError,
    atomic_write_bytes,
    atomic_write_npy,
    folder_lock,
    read_checkpoint,
    read_run_rows,
    remove_stale_temporaries,
    write_checkpoint,
    write_csv,
)

METRIC_COLUMNS = [
    "generation", "train_min", "train_mean", "train_max", "n_roots", "n_team_roots",
    "n_vertices", "n_programs", "n_evaluated", "eval_seconds", "other_seconds",
    "env_steps", "n_episodes", "n_played", "sim_steps", "steps_per_s", "physics_seconds",
    "mutated_programs", "mutation_rounds",
    "archive_rejections", "archive_cap_hits",
]
TIMING_COLUMNS = ("eval_seconds", "other_seconds", "steps_per_s", "physics_seconds",
                  "valid_seconds")
# What sharing changes (what is simulated), never what the roots get.
SHARING_COLUMNS = ("n_played", "sim_steps")


@dataclass(frozen=True)
class Task:
    """A named task: the ``options`` passed to ``env.reset`` (None for plain envs)."""

    name: str
    options: dict | None


def make_tasks(cfg: ExperimentConfig) -> tuple[list[Task], list[Task]]:
    """Training tasks and validation cases of a config.

    Obstacle env: lexicase trains one task per obstacle, tournament and label-free lexicase
    (``selection.cases: episodes``) one mixed task; validation has each trained obstacle
    alone and all of them mixed. Other envs: one task.
    """
    if not cfg.is_obstacles:
        return [Task("main", None)], [Task("main", None)]
    obstacles = list(cfg.env.obstacles)
    names = cfg.env.obstacle_names  # the registry's: built-in, then the config's own
    singles = [Task(names[o], {"obstacles": [o]}) for o in obstacles]
    mixed = Task("mixed", {"obstacles": obstacles})
    per_obstacle = cfg.selection.method == "lexicase" and cfg.selection.cases == "tasks"
    train_tasks = singles if per_obstacle else [mixed]
    valid = singles + [mixed] if len(obstacles) > 1 else singles
    return train_tasks, valid


def per_task_lexicase(cfg: ExperimentConfig) -> bool:
    """Whether selection reads each training task's score (lexicase on task cases), the
    scores ``evaluation.score_merge: gegelati`` merges as the original."""
    return cfg.selection.method == "lexicase" and cfg.selection.cases == "tasks"


# ------------------------------------------------------------------------------ selection
@dataclass
class SelectionOutcome:
    """Which roots survive, which are parents, which are removed, and offspring counts."""

    survivors: np.ndarray
    parent_pool: dict
    removed: np.ndarray
    targets: dict

    @property
    def deleted(self) -> np.ndarray:
        """The removed roots that are no parents: those the original deletes before it
        populates (the tournament's winners are parents, removed after populating)."""
        pools = list(self.parent_pool.values())
        parents = np.concatenate(pools) if pools else np.zeros(0, np.int64)
        return np.setdiff1d(self.removed, parents)


def episode_cases(returns: np.ndarray, n_roots: int) -> np.ndarray:
    """Lexicase's cases without task labels: ``(n_roots, n_episodes)`` float64, each root's
    return on each episode of the generation, from the returns in job order (root-major,
    then task, then episode: :meth:`Run._jobs`). Column j is the same episode (seed and
    sections) for every root, so the roots are compared on common random numbers; what
    task made an episode is never read."""
    return np.asarray(returns, dtype=np.float64).reshape(n_roots, -1)


def select(cfg: ExperimentConfig, pop: Population, roots: np.ndarray, scores: np.ndarray,
           rng: np.random.Generator) -> SelectionOutcome:
    """Selection in each sub-population (team roots, action roots) separately. ``scores``
    ``(n_roots, n_cases)``: the tournament ranks the row means; lexicase filters case by
    case (the cases: per-task mean returns, or :func:`episode_cases`)."""
    gp = pop.gp
    kinds = pop.root_kinds(roots)
    targets = {TEAM_VERTEX: gp.n_team_roots, ACTION_VERTEX: gp.n_action_roots}
    survivors, pools, removed = [], {}, []
    for kind in (TEAM_VERTEX, ACTION_VERTEX):
        sub = roots[kinds == kind]
        if len(sub) == 0:
            pools[kind] = np.zeros(0, np.int64)
            continue
        s = scores[kinds == kind]
        if cfg.selection.method == "tournament":
            res = selection.tournament(s.mean(axis=1), cfg.selection.survivor_fraction,
                                       cfg.selection.tournament_size, rng=rng)
            survivors.append(sub[res.elites])
            pools[kind] = sub[np.concatenate([res.elites, res.winners])]
            removed.append(sub[np.concatenate([res.winners, res.losers])])
        else:
            k = selection.n_survivors(len(sub), cfg.selection.survivor_fraction)
            chosen = selection.epsilon_lexicase(
                s, k, cfg.selection.lexicase_alpha, rng=rng, mode=cfg.selection.lexicase_mode,
                epsilon=cfg.selection.lexicase_epsilon)
            survivors.append(sub[chosen])
            pools[kind] = sub[chosen]
            removed.append(np.setdiff1d(sub, sub[chosen]))
    return SelectionOutcome(_concatenate(survivors), pools, _concatenate(removed), targets)


def before_first_checkpoint(generations: set[int], checkpoint_every: int) -> bool:
    """Whether the finished ``generations`` (a run folder's metrics rows) are 0..m-1 with no
    checkpoint due yet: the first is written after generation ``checkpoint_every - 1``."""
    return generations == set(range(len(generations))) and len(generations) < checkpoint_every


def _concatenate(parts: list) -> np.ndarray:
    """The int64 concatenation of index arrays (empty for none)."""
    return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, np.int64)


# ------------------------------------------------------------------------------ the folder
@dataclass(frozen=True)
class FolderPlan:
    """What a run does with its folder, decided from the files alone (nothing written).

    ``action`` is ``new`` (start at generation 0), ``finished`` (nothing to run: ``start``
    is the generation count), ``resume`` (from the checkpoint's ``arrays``, at ``start``,
    keeping ``metrics`` and ``task_rows``) or ``refuse`` (the run raises ``error``).
    ``says`` is the dry run's words for it (``matpg ablate --dry-run``)."""

    action: str
    says: str
    start: int = 0
    error: Exception | None = None
    arrays: dict | None = None
    metrics: tuple = ()
    task_rows: tuple = ()


def _refuse(says: str, error: Exception) -> FolderPlan:
    return FolderPlan("refuse", says, error=error)


def _damaged_checkpoint(ckpt: Path, e: Exception) -> RunFolderError:
    """The error of a checkpoint whose arrays do not make a population (``e`` says why)."""
    return RunFolderError(f"{ckpt}: damaged checkpoint ({type(e).__name__}: {e}); move it "
                          "away to start the run over, or restore it from a copy")


def _other_run(cfg: ExperimentConfig, out: Path) -> FolderPlan | None:
    """The refusal when ``out``'s config.yaml is missing, damaged or another configuration
    than ``cfg`` (``generations`` aside); None when it is this run's."""
    cfg_path = out / "config.yaml"
    if not cfg_path.is_file():
        has_ckpt = (out / "checkpoint.npz").exists()
        what = "checkpoint.npz" if has_ckpt else "results (metrics.csv)"
        return _refuse(f"{'checkpoint.npz' if has_ckpt else 'results'} without config.yaml: "
                       "cannot resume",
                       RunFolderError(f"{out}: has {what} but no config.yaml; restore "
                                      "config.yaml, or move the folder away to start the run "
                                      "over"))
    try:
        old = yaml.safe_load(cfg_path.read_text())
    except (OSError, yaml.YAMLError, UnicodeDecodeError) as e:
        old = e
    if not isinstance(old, dict):
        return _refuse(f"damaged {cfg_path.name}",
                       RunFolderError(f"{cfg_path}: damaged (not a YAML mapping); restore it, "
                                      "or move checkpoint.npz away to start the run over"))
    try:  # a key added since the run was written counts as its default, as when loaded
        old = to_dict(config_from_dict(old))
    except (ConfigError, TypeError, ValueError):
        pass  # compared as written: the differences name what does not fit
    diffs = [d for d in config_differences(old, to_dict(cfg)) if d[0] != "generations"]
    if not diffs:
        return None
    key, there, here = diffs[0]
    more = f", and {len(diffs) - 1} more" if len(diffs) > 1 else ""
    return _refuse(f"holds another configuration ({key}: {there!r} there, {here!r} here)",
                   ConfigError(f"{out}: holds a run with another configuration ({key}: "
                               f"{there!r} there, {here!r} here{more}); use another --out, "
                               "or the run's own configuration to resume it (only "
                               "--generations may differ)"))


def plan_folder(cfg: ExperimentConfig, out: Path) -> FolderPlan:
    """What a run of ``cfg`` does with the folder ``out`` (see :class:`FolderPlan`).

    A folder without results (no checkpoint, no metrics rows) is new whatever its
    config.yaml holds: there is nothing to lose. A folder with a checkpoint resumes when
    its config.yaml is ``cfg`` or differs only in ``generations`` (a finished run is then
    extended). Results without a checkpoint are a finished run when metrics.csv has every
    generation and champion.npz exists; a run stopped before its first checkpoint was due
    (``checkpoint_every > 1``) starts over, since a run is reproducible and writes the
    same rows again; any other results without a checkpoint are refused, so that a new run
    does not overwrite them.
    """
    out = Path(out)
    total = cfg.generations
    ckpt = out / "checkpoint.npz"
    metrics = out / "metrics.csv"
    if not ckpt.exists():
        try:
            rows = read_run_rows(metrics) if metrics.exists() else []
        except RunFolderError as e:
            return _refuse(f"damaged {metrics.name}", e)
        if not rows:
            return FolderPlan("new", "new")
        other = _other_run(cfg, out)
        if other is not None:
            return other
        done = {int(r["generation"]) for r in rows}
        if done == set(range(total)) and (out / "champion.npz").is_file():
            return FolderPlan("finished", "done", start=total)
        if before_first_checkpoint(done, cfg.checkpoint_every):
            return FolderPlan("new", f"new: stopped before its first checkpoint "
                                     f"(generations 0..{len(done) - 1} are played again)")
        return _refuse(
            f"{len(done)} generations of results without a checkpoint: cannot resume",
            RunFolderError(
                f"{out}: has results (metrics.csv, generations up to {max(done)}) but no "
                f"{ckpt.name}, so it cannot resume or be extended to {total} generations; "
                "restore the checkpoint, or move the folder away to start the run over"))
    other = _other_run(cfg, out)
    if other is not None:
        return other
    try:
        arrays = read_checkpoint(ckpt)
    except NewerCheckpointError as e:
        return _refuse("checkpoint of a newer matpg: upgrade to resume", e)
    except RunFolderError as e:  # unreadable, or its checksum fails
        return _refuse("damaged checkpoint", e)
    if "config_yaml" in arrays:
        return _refuse("damaged checkpoint (a champion file)", RunFolderError(
            f"{ckpt}: a champion file, not a checkpoint; restore the checkpoint, or move "
            "it away to start the run over"))
    try:
        start = int(arrays["generation"]) + 1
    except (KeyError, TypeError, ValueError) as e:
        return _refuse(f"damaged checkpoint ({type(e).__name__})", _damaged_checkpoint(ckpt, e))
    if start > total:
        return _refuse(f"holds {start} generations, more than the {total} asked for",
                       ConfigError(f"{out}: holds {start} generations, more than the "
                                   f"{total} asked for; use another --out"))
    kept = {}
    for path in (metrics, out / "task_scores.csv"):
        try:
            rows = read_run_rows(path) if path.exists() else []
        except RunFolderError as e:
            return _refuse(f"damaged {path.name}", e)
        kept[path.name] = [r for r in rows if int(r["generation"]) < start]
        missing = sorted(set(range(start)) - {int(r["generation"]) for r in kept[path.name]})
        if missing:
            return _refuse(f"{ckpt.name} without its {path.name} rows: cannot resume",
                           RunFolderError(
                               f"{path}: has no rows for generation {missing[0]}"
                               f"{f' and {len(missing) - 1} more' if len(missing) > 1 else ''}"
                               f", which {ckpt.name} holds; restore it, or move {ckpt.name} "
                               "away to start the run over"))
    says = "done" if start == total else f"partial at generation {start} of {total}"
    return FolderPlan("resume", says, start=start, arrays=arrays,
                      metrics=tuple(kept[metrics.name]),
                      task_rows=tuple(kept["task_scores.csv"]))


# ------------------------------------------------------------------------------ the loop
class Run:
    """State of one training run in ``out_dir`` (see module docstring)."""

    def __init__(self, cfg: ExperimentConfig, out_dir: Path, workers: int | None = None,
                 share: bool = True, executor: str | None = None, pool=None,
                 address: str | None = None, allow_version_change: bool = False):
        self.cfg = cfg
        self.allow_version_change = allow_version_change
        self.out = Path(out_dir)
        self.spec = env_spec(cfg)
        self.tasks, self.cases = make_tasks(cfg)
        try:
            self.n_obs, self.n_actions = env_sizes(self.spec)
        except ConfigError:
            raise  # the env was made, but its actions are not continuous
        except Exception as e:  # noqa: BLE001 - gymnasium raises many kinds for a bad id
            first = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise ConfigError(f"env: cannot make {cfg.env.id!r} with {self.spec.kwargs} "
                              f"({first})") from None
        self.pp, self.gp = build_params(cfg, self.n_obs, self.n_actions)
        self.workers = cfg.evaluation.workers if workers is None else workers
        self.share = share
        # How the episodes are played is not part of the run (config.yaml keeps the
        # config's executor): the results are the same on any.
        self.executor = executor or cfg.evaluation.executor
        self.pool = pool
        self.address = address
        # Episodes per task and root: 3 for each lexicase task and 3 for the tournament's
        # one mixed task, as the original's nbIterationsPerPolicyEvaluation (so a
        # tournament root plays half the episodes of a two-obstacle lexicase root).
        self.episodes = cfg.evaluation.episodes
        self.metrics: list[dict] = []
        self.task_rows: list[dict] = []

    # ---------------------------------------------------------------- bookkeeping
    @property
    def metric_columns(self) -> list[str]:
        """Columns of metrics.csv for this run."""
        cols = list(METRIC_COLUMNS)
        if len(self.tasks) > 1:
            cols += [f"train_max_{t.name}" for t in self.tasks]
        for c in self.cases:
            cols += [f"valid_{c.name}", f"valid_sections_{c.name}"]
        cols += ["valid_seconds"]
        return cols

    def _prepare_folder(self) -> int:
        """Create, resume or extend the run folder as :func:`plan_folder` decides; return
        the first generation to run.

        A resumed run takes the checkpoint's population and the rows before it; an
        extended one gets the new ``generations`` in config.yaml (its results are those
        of a run given the larger count from the start; the generation that was the last
        keeps the validation it had). Temporary files left by a killed writer are removed.

        Raises:
            ConfigError: the folder holds a run with another configuration (the message
                names the key), or more generations than ``cfg.generations``.
            RunFolderError: a damaged checkpoint.npz, config.yaml, metrics.csv or
                task_scores.csv, results that cannot be resumed, or a checkpoint of a
                newer format.
        """
        for folder in (self.out, self.out / "scores", self.out / "champions"):
            remove_stale_temporaries(folder)
        plan = plan_folder(self.cfg, self.out)
        if plan.action == "refuse":
            raise plan.error
        if plan.action == "finished":
            return plan.start
        text = dump_config(self.cfg)
        cfg_path = self.out / "config.yaml"
        if plan.action == "new":
            atomic_write_bytes(cfg_path, text.encode())
            self.pop = Population(self.pp, self.gp, n_tasks=len(self.tasks))
            self.pop.initialise(streams.generator(self.cfg.seed, "init"))
            return 0
        ckpt = self.out / "checkpoint.npz"
        try:
            self.pop = Population.from_arrays(plan.arrays, self.pp, self.gp)
        except (KeyError, ValueError, IndexError, TypeError) as e:
            raise _damaged_checkpoint(ckpt, e) from None
        self.metrics = list(plan.metrics)
        self.task_rows = list(plan.task_rows)
        if cfg_path.read_text() != text:
            atomic_write_bytes(cfg_path, text.encode())  # only generations differ
        return plan.start

    def _jobs(self, roots: np.ndarray, seeds: np.ndarray, capture_rng=None) -> Jobs:
        n_tasks, n_ep = seeds.shape
        r = np.repeat(roots, n_tasks * n_ep).astype(np.int32)
        s = np.tile(seeds.ravel(), len(roots)).astype(np.int64)
        t = np.tile(np.repeat(np.arange(n_tasks), n_ep), len(roots)).astype(np.int32)
        capture = np.full(len(r), -1, dtype=np.int32)
        if capture_rng is not None and len(r):
            k = min(self.gp.archive_size, len(r))
            chosen = np.sort(capture_rng.choice(len(r), size=k, replace=False))
            capture[chosen] = capture_rng.integers(0, self.cfg.env.max_steps, size=k)
        return Jobs(r, s, t, capture)

    def _archive(self, policy, jobs: Jobs, captured: np.ndarray, rng) -> None:
        """Record the captured executions in the behavioural archive, in job order.

        As the original records program executions, one of the programs the agent
        executes at the captured step is drawn uniformly: a team root's bids, those of
        the teams it hands over to, and the programs of the action vertex reached (for
        MAPLE, the root's action programs)."""
        for j in np.flatnonzero(jobs.capture >= 0):
            obs = captured[j]
            if np.isnan(obs).all():
                continue  # the episode ended before its capture step
            executed = policy.executed_programs(int(jobs.roots[j]), obs)
            pid = int(executed[rng.integers(len(executed))])
            result = policy.run_programs(np.array([pid]), obs[None, :])[0, 0]
            self.pop.archive.add(pid, obs, result)

    def _play(self, evaluator, policy, jobs: Jobs) -> tuple[Results, dict]:
        """Play ``jobs``, each distinct behaviour once when sharing: roots of the same
        effective graph play each episode once (``matpg.evaluate.sharing``), and the episodes left
        are one simulation while their agents act alike (``matpg.evaluate.prefix``). Return every
        job's results and what was simulated (episodes handed to the engine, steps)."""
        if not self.share:
            res = evaluator.run(policy, jobs)
            return res, {"episodes": len(jobs), "steps": int(res.lengths.sum())}
        played, source = sharing.share(jobs, sharing.behaviour_ids(policy, jobs.roots))
        start_env = self._start_env
        if start_env is None:
            res = evaluator.run(policy, played)
        else:
            options = [t.options for t in self.tasks] + [c.options for c in self.cases]
            arranged, order = prefix.arrange(start_env, policy, played, options)
            res = evaluator.run(policy, arranged).take(np.argsort(order))
        steps = int(res.simulated.sum())
        return sharing.expand(res, source, jobs), {"episodes": len(played), "steps": steps}

    @functools.cached_property
    def _start_env(self):
        """A one-slot environment for the episodes' start observations (prefix sharing's
        groups); None where the batched environment cannot copy simulations (no prefix
        sharing there)."""
        env = make_batch_env(self.spec, 1, self.cfg.env.backend)
        return env if hasattr(env, "snapshot") and hasattr(env, "restore") else None

    def _validate(self, evaluator, policy, candidates: np.ndarray) -> tuple[dict, dict]:
        """Play the validation cases; return the metrics row and each case's best root."""
        cfg = self.cfg
        seeds = streams.episode_seeds(cfg.seed, "validation", 0, len(self.cases),
                                      cfg.validation.episodes)
        row: dict = {}
        per_case = [self._jobs(candidates, seeds[ci:ci + 1]) for ci in range(len(self.cases))]
        case_index = np.repeat(np.arange(len(self.cases)), [len(j) for j in per_case])
        # The evaluator's option list holds the training tasks, then the validation cases.
        jobs = Jobs(np.concatenate([j.roots for j in per_case]),
                    np.concatenate([j.seeds for j in per_case]),
                    (len(self.tasks) + case_index).astype(np.int32),
                    np.concatenate([j.capture for j in per_case]))
        res, _ = self._play(evaluator, policy, jobs)
        n_ep = cfg.validation.episodes
        best: dict[str, int] = {}
        for ci, case in enumerate(self.cases):
            sl = case_index == ci
            means = res.returns[sl].reshape(len(candidates), n_ep).mean(axis=1)
            sections = res.info[sl].reshape(len(candidates), n_ep).mean(axis=1)
            b = int(np.argmax(means))
            row[f"valid_{case.name}"] = float(means[b])
            row[f"valid_sections_{case.name}"] = float(sections[b])
            best[case.name] = int(candidates[b])
        return row, best

    # ---------------------------------------------------------------- main loop
    def run(self, progress: bool = True, stop_after: int | None = None,
            observer=None) -> Path:
        """Train until ``cfg.generations`` (or ``stop_after`` generations this call).

        ``observer``, when given, is told ``observer.start(run, first_generation)`` once
        the folder is ready (also for a finished run) and ``observer.generation(run,
        row)`` after each generation's files are written (an exception it raises stops
        the run there, resumable).

        Raises:
            RunFolderError: another process uses the folder, or see :meth:`_prepare_folder`.
        """
        self.out.mkdir(parents=True, exist_ok=True)
        with folder_lock(self.out), interrupt.deferred():
            return self._run(progress, stop_after, observer)

    def _run(self, progress: bool, stop_after: int | None, observer) -> Path:
        cfg = self.cfg
        start = self._prepare_folder()
        end = cfg.generations if stop_after is None else min(cfg.generations,
                                                             start + stop_after)
        if observer is not None:
            observer.start(self, start)
        if start >= end:
            return self.out  # finished: no workers to start
        versions.record(self.out, start, allow_change=self.allow_version_change)
        (self.out / "scores").mkdir(exist_ok=True)
        bar = None
        if progress and start < end:
            from tqdm import tqdm
            bar = tqdm(total=cfg.generations, initial=start, desc=cfg.name, unit="gen",
                       dynamic_ncols=True, disable=None)  # None: only on a terminal
        options = [t.options for t in self.tasks] + [c.options for c in self.cases]
        evaluator = make_evaluator(self.spec, options, self.workers,
                                   cfg.evaluation.sims_per_worker, cfg.env.backend,
                                   self.executor, pool=self.pool, address=self.address)
        try:
            for gen in range(start, end):
                interrupt.check()  # between generations: the folder is complete
                row = self._generation(gen, evaluator)
                if observer is not None:
                    observer.generation(self, row)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(best=f"{row['train_max']:.1f}",
                                    steps_s=f"{row['steps_per_s']:.0f}")
        finally:
            evaluator.close()
            if bar is not None:
                bar.close()
        return self.out

    def _generation(self, gen: int, evaluator: Evaluator) -> dict:
        cfg, pop = self.cfg, self.pop
        t_start = time.perf_counter()
        pop.generation = gen
        roots = pop.roots()
        policy = pop.policy()
        # Episode cases compare the roots on this generation's episodes: every root plays them
        # (no cap on evaluations), so each case holds every root's return.
        by_episode = cfg.selection.cases == "episodes"
        need = roots if by_episode else roots[
            pop.score_count[roots] < cfg.evaluation.max_evaluations]
        seeds = streams.episode_seeds(cfg.seed, "evaluation", gen, len(self.tasks),
                                      self.episodes)
        archive_rng = streams.generator(cfg.seed, "archive", gen)
        jobs = self._jobs(need, seeds, archive_rng)
        t_eval = time.perf_counter()
        res, played = self._play(evaluator, policy, jobs)
        eval_seconds = time.perf_counter() - t_eval
        physics = evaluator.last_run.get("physics_seconds", math.nan)
        n_ep = self.episodes
        sums = res.returns.reshape(len(need), len(self.tasks), n_ep).sum(axis=2)
        counts = np.full(len(need), n_ep, dtype=np.int32)
        if cfg.evaluation.score_merge == "gegelati" and per_task_lexicase(cfg):
            pop.record_gegelati(need, sums, counts)
        else:
            pop.record(need, sums, counts)
        self._archive(policy, jobs, res.captured, archive_rng)

        scores = pop.mean_scores(roots)
        aggregate = scores.mean(axis=1)
        cases = episode_cases(res.returns, len(need)) if by_episode else scores
        outcome = select(cfg, pop, roots, cases, streams.generator(cfg.seed, "selection", gen))
        row = {
            "generation": gen, "train_min": float(aggregate.min()),
            "train_mean": float(aggregate.mean()), "train_max": float(aggregate.max()),
            "n_roots": len(roots),
            "n_team_roots": int((pop.root_kinds(roots) == TEAM_VERTEX).sum()),
            "n_vertices": pop.graph.n_vertices, "n_programs": pop.programs.n_programs,
            "n_evaluated": len(need), "eval_seconds": round(eval_seconds, 4),
            "env_steps": int(res.lengths.sum()),
            "n_episodes": len(jobs), "n_played": played["episodes"],
            "sim_steps": played["steps"],
            "steps_per_s": round(played["steps"] / max(eval_seconds, 1e-9), 1),
            "physics_seconds": None if math.isnan(physics) else round(physics, 4),
        }
        if len(self.tasks) > 1:
            for ti, task in enumerate(self.tasks):
                row[f"train_max_{task.name}"] = float(scores[:, ti].max())
        for ti, task in enumerate(self.tasks):
            self.task_rows.append({
                "generation": gen, "task": task.name, "min": float(scores[:, ti].min()),
                "mean": float(scores[:, ti].mean()), "max": float(scores[:, ti].max()),
                "best_root_rank": int(np.argmax(scores[:, ti])),
            })
        atomic_write_npy(self.out / "scores" / f"gen_{gen:05d}.npy", scores)

        last = gen == cfg.generations - 1
        valid_seconds = 0.0
        if gen % cfg.validation.every == 0 or last:
            t_v = time.perf_counter()
            # As the original, every root left once the deleted roots are gone: survivors,
            # the tournament's winners, and the teams that lose their last incoming edge
            # (the action vertices that lose theirs are deleted, not roots).
            left = pop.roots_after_removal(outcome.deleted)
            vrow, best = self._validate(evaluator, policy, left)
            row.update(vrow)
            # champion.npz: the best root on the last case (mixed, or the only one);
            # champions/<case>.npz: the best root of every case.
            save_champion(self.out / "champion.npz", pop, best[self.cases[-1].name],
                          self.cfg, gen, self.n_obs, self.n_actions)
            if len(self.cases) > 1:
                (self.out / "champions").mkdir(exist_ok=True)
                for name, root in best.items():
                    save_champion(self.out / "champions" / f"{name}.npz", pop, root,
                                  self.cfg, gen, self.n_obs, self.n_actions)
            valid_seconds = time.perf_counter() - t_v
        row["valid_seconds"] = round(valid_seconds, 4)

        # Populate: each sub-population is refilled to its target size.
        pop.reset_mutation_stats()
        pop.refill(outcome.parent_pool, outcome.targets, outcome.removed,
                   streams.generator(cfg.seed, "variation", gen), deleted=outcome.deleted)
        ms = pop.mutation_stats
        row.update({"mutated_programs": ms["programs"], "mutation_rounds": ms["rounds"],
                    "archive_rejections": ms["rejections"], "archive_cap_hits": ms["cap_hits"]})
        pop.remove_roots(outcome.removed)
        row["other_seconds"] = round(time.perf_counter() - t_start - eval_seconds
                                     - valid_seconds, 4)

        self.metrics.append(row)
        write_csv(self.out / "metrics.csv", self.metrics, self.metric_columns)
        write_csv(self.out / "task_scores.csv", self.task_rows,
                  ["generation", "task", "min", "mean", "max", "best_root_rank"])
        if (gen + 1) % cfg.checkpoint_every == 0 or last:
            write_checkpoint(self.out / "checkpoint.npz", pop.to_arrays())
        return row


def train(cfg: ExperimentConfig, out_dir: Path, workers: int | None = None,
          progress: bool = True, stop_after: int | None = None, share: bool = True,
          executor: str | None = None, address: str | None = None,
          allow_version_change: bool = False) -> Path:
    """Run (or resume) a training; return the run folder.

    ``share=False`` simulates every root's episodes even when roots behave identically;
    the results are the same either way (see ``matpg.evaluate.sharing``). ``executor`` (processes
    or ray) and ``address`` (the Ray cluster's) override the config's
    ``evaluation.executor`` without changing the run: results are the same on any.
    ``allow_version_change`` lets a run resume under other library versions than it ran
    with (``matpg.versions``)."""
    return Run(cfg, out_dir, workers, share, executor, address=address,
               allow_version_change=allow_version_change).run(
        progress=progress, stop_after=stop_after)


__all__ = [
    "METRIC_COLUMNS",
    "TIMING_COLUMNS",
    "SHARING_COLUMNS",
    "Task",
    "make_tasks",
    "per_task_lexicase",
    "SelectionOutcome",
    "select",
    "Run",
    "train",
]
