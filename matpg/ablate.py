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
have the same size, as in the single-obstacle study). Runs are played one after the other, each on all its workers; a run that
is already complete is skipped and a partial one resumes, so an interrupted study goes on
where it stopped when the same command is run again.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .config import ConfigError, ExperimentConfig, config_from_dict, load_yaml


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
    if not isinstance(subsets, list) or not subsets:
        raise ConfigError(f"{path}: obstacles: expected a list of obstacle lists")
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


def run_study(path: str | Path, workers: int | None = None, progress: bool = True,
              only: str | None = None, share: bool = True) -> list[Path]:
    """Train every run of a study (finished ones are left as they are, partial ones
    resume); return their folders."""
    from .train import train

    _, runs, _ = load_study(path)
    folders = []
    for run in runs:
        if only and only not in run.out.name:
            continue
        # A finished run only has its checkpoint read (its last generation is known from
        # the checkpoint, not from metrics.csv, which is written before it).
        train(run.config, run.out, workers=workers, progress=progress, share=share)
        folders.append(run.out)
    return folders
