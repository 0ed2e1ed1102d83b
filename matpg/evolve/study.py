"""Studies: a grid of configurations x obstacle subsets x seeds, one run folder each.

A study file (YAML)::

    name: laptop_two_obstacles
    configs: [../obstacles/laptop_tourn_maple.yaml, ../obstacles/laptop_lexi_matpg.yaml]
    obstacles: [[0, 1], [0, 1, 4]]     # optional: one grid axis of obstacle subsets
    seeds: [0, 1, 2]
    set: {evaluation.workers: 0}       # optional overrides for every run
    out: results/laptop_two_obstacles  # relative to the working directory

Each run goes to ``<out>/<config name>_<n>obs_s<seed>`` (``_s<seed>`` only for plain
environments; ``<config name>_obs<indices>_s<seed>``, e.g. ``_obs4_s0``, when two subsets
have the same size, as in the single-obstacle study). A run that is already complete is
skipped and a partial one resumes, so an interrupted study goes on where it stopped when the
same command is run again.

With local worker processes (``evaluation.executor: processes``) the runs are played one
after the other, each on all its workers. On Ray (``--executor ray``, or every run's
config saying ``ray``) several runs are played at once, each in a thread of this process
that does its own selection, variation and files, all of them on one
``matpg.evaluate.pool.SharedPool`` of actors spread over the cluster: while a run waits at the end
of a generation, or works between two, the actors play the other runs' episodes. Every
run's folder is what a local run of its config writes (timings aside), and a lost node
only costs the chunks it was playing, played again elsewhere.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from matpg.config import ConfigError, ExperimentConfig, config_from_dict, load_yaml


@dataclass(frozen=True)
class StudyRun:
    """One point of a study grid."""

    config: ExperimentConfig
    out: Path


_KEYS = {"name", "configs", "obstacles", "seeds", "set", "out"}


def load_study(path: str | Path) -> tuple[str, list[StudyRun], Path]:
    """Expand a study file into its runs: ``(name, runs, out folder)``.

    Raises:
        ConfigError: unknown key, missing config file, or a bad value in any run.
    """
    path = Path(path)
    data = load_yaml(path)
    unknown = set(data) - _KEYS
    if unknown:
        raise ConfigError(f"{path}: {sorted(unknown)[0]}: unknown key (expected one of "
                          f"{', '.join(sorted(_KEYS))})")
    for key in ("configs", "seeds"):
        if not isinstance(data.get(key), list) or not data[key]:
            raise ConfigError(f"{path}: {key}: expected a non-empty list")
    subsets = data.get("obstacles", [None])
    if not isinstance(subsets, list) or not subsets or not all(
            sub is None or isinstance(sub, list) for sub in subsets):
        raise ConfigError(f"{path}: obstacles: expected a list of obstacle lists (e.g. "
                          f"[[0, 1]] for one run on Wall and Down), found {subsets!r}")
    overrides: dict[str, Any] = dict(data.get("set") or {})
    name = str(data.get("name", path.stem))
    out = Path(data.get("out", Path("results") / name))
    # Subsets of one size (the single-obstacle study) are told apart by their indices.
    sizes = [len(sub) for sub in subsets if sub is not None]
    by_indices = len(set(sizes)) < len(sizes)
    runs = []
    for cfg_file in data["configs"]:
        base = load_yaml(path.parent / cfg_file)
        for subset in subsets:
            for seed in data["seeds"]:
                sets = dict(overrides, seed=seed)
                if subset is not None:
                    sets["env.obstacles"] = subset
                try:
                    cfg = config_from_dict(base, sets)
                except ConfigError as e:
                    raise ConfigError(f"{path} ({cfg_file}): {e}") from None
                tag = ""
                if cfg.is_obstacles:
                    tag = (f"_obs{''.join(map(str, cfg.env.obstacles))}" if by_indices
                           else f"_{len(cfg.env.obstacles)}obs")
                runs.append(StudyRun(cfg, out / f"{cfg.name}{tag}_s{cfg.seed}"))
    return name, runs, out


def _on_ray(runs: list[StudyRun], executor: str | None, pool=None) -> bool:
    """Whether the study plays ``runs`` at once on Ray (else one after the other, each on
    local worker processes)."""
    return pool is not None or executor == "ray" or (
        executor is None and all(r.config.evaluation.executor == "ray" for r in runs))


def chosen_runs(path: str | Path, runs: list[StudyRun], only: str | None = None,
                workers: int | None = None, executor: str | None = None) -> list[StudyRun]:
    """The runs of the study at ``path`` whose folder name contains ``only``, checked for
    this machine: local worker processes (``workers``, else each config's
    ``evaluation.workers``) at most its cores (a Ray cluster counts its own).

    Raises:
        ConfigError: ``only`` matches no run, or more local workers than cores.
    """
    from matpg.evaluate.pool import check_local_workers

    chosen = [r for r in runs if not only or only in r.out.name]
    if not chosen:
        raise ConfigError(f"--only {only!r}: matches none of the {len(runs)} run folders of "
                          f"{path} (such as {runs[0].out.name})")
    if not _on_ray(chosen, executor):
        if workers is not None:
            check_local_workers(workers)
        else:
            for r in chosen:
                check_local_workers(r.config.evaluation.workers,
                                    f"{r.out.name}: evaluation.workers")
    return chosen


def run_state(run: StudyRun) -> str:
    """What the study would do with a run's folder, in a few words (``matpg ablate
    --dry-run``): ``done``, ``partial at generation N of G`` (N generations finished: it
    resumes there), ``new``, or why it would stop (another configuration in the folder, a
    damaged checkpoint, results without a checkpoint). The run decides the same way: both
    read :func:`matpg.evolve.train.plan_folder`."""
    from matpg.evolve.train import plan_folder

    return plan_folder(run.config, run.out).says


def run_study(path: str | Path, workers: int | None = None, progress: bool = True,
              only: str | None = None, share: bool = True, executor: str | None = None,
              address: str | None = None, runs_at_once: int | None = None,
              pool=None, allow_version_change: bool = False) -> list[Path]:
    """Train every run of a study (finished ones are left as they are, partial ones
    resume); return their folders.

    Args:
        path: the study file.
        workers: worker processes per run; on Ray, the actors of the study's pool
            (None or 0: one per CPU of the cluster).
        progress: show a progress bar (one per run; on Ray one for the whole study).
        only: only the runs whose folder name contains this.
        share: play each distinct behaviour once per generation (same results).
        executor: ``processes`` or ``ray`` for every run (None: each config's, and Ray
            when every config says ``ray``); not written into the runs' configs.
        address: the Ray cluster (None: ``RAY_ADDRESS``, else a local Ray).
        runs_at_once: runs played at once on Ray (None: :func:`default_runs_at_once`).
        pool: a ``matpg.evaluate.pool.SharedPool`` to play on (implies Ray-style concurrent runs;
            left open).
        allow_version_change: let runs resume under other library versions than they ran
            with (``matpg.versions``).

    Raises:
        ConfigError, RunFolderError, WorkerError: from the study file or a run (on Ray,
            the other runs stop after their current generation).
    """
    from matpg.evolve.train import train

    _, runs, _ = load_study(path)
    runs = [r for r in runs if not only or only in r.out.name]
    if not runs:
        return []
    if _on_ray(runs, executor, pool):
        return run_concurrently(runs, pool=pool, workers=workers or 0, address=address,
                                runs_at_once=runs_at_once, progress=progress, share=share,
                                name=Path(path).stem,
                                allow_version_change=allow_version_change)
    for run in runs:
        # A finished run only has its checkpoint read (its last generation is known from
        # the checkpoint, not from metrics.csv, which is written before it).
        train(run.config, run.out, workers=workers, progress=progress, share=share,
              executor=executor, allow_version_change=allow_version_change)
    return [run.out for run in runs]


def default_runs_at_once(n_actors: int, n_runs: int) -> int:
    """Runs played at once on ``n_actors`` actors: one per 8 actors, at least 2 (so that
    one's work between generations is covered by another's episodes), at most the runs."""
    return max(1, min(n_runs, max(2, -(-n_actors // 8))))


class _Stopped(Exception):
    """Raised in a run's thread, between two generations, once the study stops."""


_SETUP = threading.Lock()  # a run's set-up makes environments: one at a time


def run_concurrently(runs: list[StudyRun], pool=None, workers: int = 0,
                     address: str | None = None, runs_at_once: int | None = None,
                     progress: bool = True, share: bool = True,
                     name: str = "study", allow_version_change: bool = False) -> list[Path]:
    """Play ``runs`` several at once on one shared pool of actors (see the module
    docstring); return their folders. ``pool`` None: a pool of ``workers`` Ray actors
    (0: one per CPU) on the cluster at ``address``, closed at the end.

    The first run that fails stops the study: the runs under way stop after their
    current generation (Ctrl-C: at once), the ones not started are not started, and its
    error is raised. Every folder is left resumable.
    """
    from matpg.evaluate.actors import RayActors
    from matpg.evaluate.pool import SharedPool
    from matpg.evolve.train import Run

    own = pool is None
    if own:
        pool = SharedPool(RayActors(address, workers), workers)
    at_once = runs_at_once or default_runs_at_once(pool.n_workers, len(runs))
    display = StudyProgress(name, runs, pool, at_once, enabled=progress)
    stop = threading.Event()

    def play(run: StudyRun) -> None:
        if stop.is_set():
            return
        with _SETUP:
            r = Run(run.config, run.out, share=share, executor="ray", pool=pool,
                    allow_version_change=allow_version_change)
        r.run(progress=False, observer=display.watching(stop))

    threads = ThreadPoolExecutor(max_workers=at_once, thread_name_prefix="matpg-run")
    try:
        futures = [threads.submit(play, run) for run in runs]
        done, _ = wait_futures(futures, return_when=FIRST_EXCEPTION)
        failed = [f.exception() for f in futures if f in done and f.exception()
                  and not isinstance(f.exception(), _Stopped)]
        if failed:
            stop.set()
            wait_futures(futures)
            raise failed[0]
    except BaseException:
        stop.set()
        if own:
            pool.close()  # Ctrl-C: the runs under way fail at once (resumable)
        raise
    finally:
        threads.shutdown(wait=True, cancel_futures=True)
        display.close()
        if own:
            pool.close()
    return [run.out for run in runs]


class StudyProgress:
    """One display for a study on a pool: runs done and running, generations, the best
    training and validation scores so far (the validation on the last case, mixed for
    obstacle runs) and their runs, steps per second and how busy the actors are (both
    over the last minute), on one progress bar.

    Also an observer of the runs (``start`` and ``generation``, see ``matpg.evolve.train.Run``),
    called from their threads. :attr:`peak_running` is the most runs under way at once.
    """

    window_s = 60.0

    def __init__(self, name: str, runs: list[StudyRun], pool, at_once: int,
                 enabled: bool = True):
        self.pool = pool
        self.n_runs = len(runs)
        self.at_once = at_once
        self.total = {r.out.name: r.config.generations for r in runs}
        self.done: dict[str, int] = {}
        self.running: set[str] = set()
        self.finished: set[str] = set()
        self.best_train: dict[str, float] = {}
        self.best_valid: dict[str, float] = {}
        self.peak_running = 0
        self._lock = threading.Lock()
        self._samples: deque = deque()
        self._t0 = time.perf_counter()
        self._stop: threading.Event | None = None
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=sum(self.total.values()), desc=name, unit="gen",
                            dynamic_ncols=True, disable=None)  # None: only on a terminal

    def watching(self, stop: threading.Event) -> StudyProgress:
        """This display, raising :class:`_Stopped` between generations once ``stop`` is
        set."""
        self._stop = stop
        return self

    # ---------------------------------------------------------------- observer
    def start(self, run, first: int) -> None:
        """``run`` starts at generation ``first`` (its folder is ready)."""
        name = run.out.name
        with self._lock:
            self.done[name] = first
            if first >= run.cfg.generations:
                self.finished.add(name)
            else:
                self.running.add(name)
                self.peak_running = max(self.peak_running, len(self.running))
            self._show()

    def generation(self, run, row: dict) -> None:
        """``run`` finished a generation (its files are written)."""
        name = run.out.name
        with self._lock:
            self.done[name] = row["generation"] + 1
            self.best_train[name] = max(row["train_max"],
                                        self.best_train.get(name, float("-inf")))
            valid = row.get(f"valid_{run.cases[-1].name}")
            if valid is not None:
                self.best_valid[name] = max(valid, self.best_valid.get(name, float("-inf")))
            if self.done[name] >= run.cfg.generations:
                self.running.discard(name)
                self.finished.add(name)
                if self.bar is not None:
                    self.bar.write(f"{name}: done ({run.cfg.generations} generations, "
                                   f"best valid {self.best_valid.get(name, float('nan')):.1f})")
            self._show()
        if self._stop is not None and self._stop.is_set():
            raise _Stopped(name)

    # ---------------------------------------------------------------- display
    def rates(self) -> tuple[float, float]:
        """Steps per second and the actors' busy share over the last minute."""
        now = time.perf_counter()
        p = self.pool
        self._samples.append((now, p.steps, p.busy_s, p.capacity_s))
        while len(self._samples) > 2 and now - self._samples[1][0] > self.window_s:
            self._samples.popleft()
        t, steps, busy, capacity = self._samples[0]
        rate = (p.steps - steps) / (now - t) if now > t else 0.0
        busy_share = (p.busy_s - busy) / (p.capacity_s - capacity) if p.capacity_s > capacity \
            else 0.0
        return rate, busy_share

    def summary(self) -> dict:
        """Totals since the study started: runs, most at once, steps/s, busy share."""
        seconds = time.perf_counter() - self._t0
        return {"runs": self.n_runs, "finished": len(self.finished),
                "at_once": self.at_once, "peak_running": self.peak_running,
                "seconds": round(seconds, 1),
                "steps_per_s": round(self.pool.steps / max(seconds, 1e-9), 1),
                "utilization": round(self.pool.utilization, 4),
                "actors": self.pool.n_workers, **self.pool.counts}

    def _show(self) -> None:
        if self.bar is None:
            return
        rate, busy = self.rates()
        parts = [f"runs {len(self.finished)}/{self.n_runs} done, {len(self.running)} running"]
        for label, scores in (("train", self.best_train), ("valid", self.best_valid)):
            if scores:
                best = max(scores, key=scores.get)
                parts.append(f"best {label} {scores[best]:.1f} ({best})")
        parts.append(f"{rate:,.0f} steps/s, actors {busy:.0%} busy")
        self.bar.n = sum(self.done.values())
        self.bar.set_postfix_str(" | ".join(parts), refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        """Close the bar, after a last line of totals."""
        if self.bar is None:
            return
        with self._lock:
            s = self.summary()
            self.bar.write(f"{s['finished']}/{s['runs']} runs done in {s['seconds']:.0f} s, "
                           f"up to {s['peak_running']} at once on {s['actors']} actors: "
                           f"{s['steps_per_s']:,.0f} steps/s, actors "
                           f"{s['utilization']:.0%} busy; {s['lost']} actor(s) lost, "
                           f"{s['requeued']} chunk(s) played again")
            self.bar.close()
            self.bar = None


__all__ = [
    "StudyRun",
    "chosen_runs",
    "load_study",
    "run_state",
    "run_study",
    "default_runs_at_once",
    "run_concurrently",
    "StudyProgress",
]
