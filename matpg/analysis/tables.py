"""Reading results into tidy tables: matpg's run folders and the authors' published data.

* matpg's runs: :func:`load_runs` (``config.yaml`` + ``metrics.csv`` of each run folder,
  written by :mod:`matpg.evolve.train`), with the names its columns use (:data:`RUN_KEYS`, the
  paper's configuration labels and order, :func:`validation_cases`);
* the published data (``../shared/reference``, :func:`default_reference_dir`): the
  EuroGP-2026 CSVs (:func:`read_results_csv`) and the GECCO-2025 MAPLE training logs
  (:func:`read_gecco_log`, :func:`read_gecco_logs`).

Only tables are read; the algorithms are never imported. What is computed from these
tables is in :mod:`matpg.analysis.stats`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from matpg.variant import Variant
from obstacles.catalogue import NAMES

__all__ = [
    "CONFIG_ORDER",
    "DIFFICULTY_ORDER",
    "GROUP_KEYS",
    "OBSTACLE_NAMES",
    "RUN_KEYS",
    "default_reference_dir",
    "load_runs",
    "mixed_test_code",
    "obstacle_names",
    "obstacle_order",
    "order_configurations",
    "read_gecco_log",
    "read_gecco_logs",
    "read_results_csv",
    "validation_cases",
]

OBSTACLE_NAMES: dict[int, str] = {k: name.capitalize() for k, name in enumerate(NAMES)}
"""Built-in obstacle index -> name, capitalised (0 Wall, 1 Down, 2 Jump, 3 Stairs, 4 Maze; the
registry's, ``obstacles.catalogue``; DATA.md section 0). A run's own obstacles (5, 6, ...,
from its config's obstacle file): :func:`obstacle_names`."""

DIFFICULTY_ORDER: tuple[int, ...] = (0, 1, 4, 2, 3)
"""Obstacles from easiest to hardest by AUC (Wall, Down, Maze, Jump, Stairs)."""

CONFIG_ORDER: tuple[str, ...] = ("Tourn. MAPLE", "Tourn. MATPG", "Lexi. MAPLE", "Lexi. MATPG",
                                 "Lexi. ep. MAPLE", "Lexi. ep. MATPG")
"""The paper's configurations, in its order (tables, legends, colours)."""

# Validation cases (metrics.csv's valid_<case>): the obstacles easiest first, then mixed.
_CASE_ORDER = tuple(OBSTACLE_NAMES[k].lower() for k in DIFFICULTY_ORDER) + ("mixed",)

RUN_KEYS = ["run", "seed", "name", "env", "algorithm", "selection", "n_obstacles",
            "obstacles", "obstacle_names", "configuration"]
"""Identification columns :func:`load_runs` puts before the metrics."""

GROUP_KEYS = ["configuration", "n_obstacles", "obstacles"]
"""Columns a configuration group is keyed by (seeds of one setting)."""

def order_configurations(labels: Sequence[str]) -> list[str]:
    """Unique configuration labels in the paper's order, then the others sorted.

    The paper's order: Tourn. MAPLE, Tourn. MATPG, Lexi. MAPLE, Lexi. MATPG.
    """
    labels = list(dict.fromkeys(labels))
    known = [c for c in CONFIG_ORDER if c in labels]
    return known + sorted(c for c in labels if c not in known)


def validation_cases(df: pd.DataFrame) -> list[str]:
    """Validation cases of a run table: ``X`` for every ``valid_X`` score column.

    ``valid_sections_*`` and ``valid_seconds`` are not cases. Cases whose column is
    entirely empty are dropped. Order: obstacles from easiest to hardest (wall, down, maze,
    jump, stairs), then ``mixed``, then any other case as the columns appear.
    """
    cases = []
    for col in df.columns:
        if not col.startswith("valid_") or col.startswith("valid_sections_"):
            continue
        if col == "valid_seconds":
            continue
        if pd.to_numeric(df[col], errors="coerce").notna().any():
            cases.append(col[len("valid_"):])
    known = [c for c in _CASE_ORDER if c in cases]
    return known + [c for c in cases if c not in known]


def mixed_test_code(obstacles: Sequence[int]) -> int:
    """``obstacleTest`` of episodes whose sections draw among ``obstacles``.

    The published encoding: the sorted indices as one integer, a leading 0 dropped (all
    five: 1234, DATA.md 1.2; Wall, Down, Maze: 14); one obstacle is its index. A pair with
    Wall would read as the other obstacle alone (01 -> 1), so it is written the other way
    round (10, 20, 30, 40).
    """
    digits = "".join(str(int(o)) for o in sorted(set(obstacles)))
    code = int(digits)
    if len(digits) > 1 and code < 10:
        code = int(digits[::-1])
    return code


# ------------------------------------------------------------------------------ runs


def obstacle_names(runs: pd.DataFrame | None = None) -> dict[int, str]:
    """Obstacle index -> name: the built-in obstacles (:data:`OBSTACLE_NAMES`) and the runs'
    own (the ``obstacles`` and ``obstacle_names`` columns of a :func:`load_runs` table)."""
    names = dict(OBSTACLE_NAMES)
    if runs is not None and "obstacle_names" in runs:
        pairs = runs[["obstacles", "obstacle_names"]].drop_duplicates()
        for indices, labels in pairs.itertuples(index=False):
            for k, label in zip(str(indices).split(","), str(labels).split(","), strict=True):
                if k:
                    names[int(k)] = label
    return names


def obstacle_order(indices: Iterable[int]) -> list[int]:
    """Obstacle indices in the order of tables and figures: the built-in ones easiest first
    (:data:`DIFFICULTY_ORDER`), then the others (a run's own) in increasing order."""
    wanted = {int(k) for k in indices}
    return ([k for k in DIFFICULTY_ORDER if k in wanted]
            + sorted(wanted - set(DIFFICULTY_ORDER)))


def _registry_names(run_dir: Path, config: Mapping) -> list[str]:
    """The names of a run's obstacles by index, capitalised: the built-in ones, then those
    of its config's ``env.user_obstacles``."""
    env = config.get("env")
    defs = (env.get("user_obstacles") if isinstance(env, Mapping) else None) or []
    names = list(OBSTACLE_NAMES.values())
    for d in defs if isinstance(defs, list) else []:
        if not isinstance(d, Mapping) or not isinstance(d.get("name"), str):
            raise ValueError(f"run folder {run_dir}: config.yaml: env.user_obstacles: an "
                             f"obstacle without a name ({d!r})")
        names.append(d["name"].capitalize())
    return names


def _check_obstacles(run_dir: Path, config: Mapping) -> None:
    """Refuse a run whose config.yaml names obstacles its registry does not have (a
    hand-edited folder, or one whose user obstacles were removed)."""
    env = config.get("env")
    obstacles = (env.get("obstacles") if isinstance(env, Mapping) else None) or []
    names = _registry_names(run_dir, config)
    known = ", ".join(f"{k} {n}" for k, n in enumerate(names))
    if not isinstance(obstacles, list):
        raise ValueError(f"run folder {run_dir}: config.yaml: env.obstacles: expected a list "
                         f"of obstacle indices, found {obstacles!r}")
    for o in obstacles:
        if isinstance(o, bool) or not isinstance(o, int) or not 0 <= o < len(names):
            raise ValueError(f"run folder {run_dir}: config.yaml: env.obstacles: no obstacle "
                             f"{o!r} (known: {known})")


def _run_identity(run_dir: Path, config: Mapping) -> dict:
    env = config.get("env") or {}
    graph = config.get("graph") or {}
    selection = config.get("selection") or {}
    env_id = str(env.get("id", ""))
    # A SAC run (matpg sac) has a sac section instead of graph and selection.
    sac = "sac" in config
    algorithm = "sac" if sac else str(graph.get("algorithm", "maple")).lower()
    method = "" if sac else str(selection.get("method", "tournament")).lower()
    obstacles = [int(o) for o in (env.get("obstacles") or [])]
    is_obstacles = env_id.startswith("Obstacles/") or bool(obstacles)
    if sac:
        label = "SAC"
    elif is_obstacles:
        # Lexicase on the episodes (no task labels), and agents that observe the obstacle's
        # structure (env.kwargs.observation), are other configurations.
        label = Variant(algorithm, method, selection.get("cases") == "episodes",
                        (env.get("kwargs") or {}).get("observation", "index")).label
    else:
        label = str(config.get("name") or run_dir.name)
    return {
        "seed": int(config.get("seed", 0)),
        "name": str(config.get("name", "")),
        "env": env_id,
        "algorithm": algorithm,
        "selection": method,
        "n_obstacles": len(obstacles) if is_obstacles else 0,
        "obstacles": ",".join(str(o) for o in obstacles) if is_obstacles else "",
        "obstacle_names": ",".join(_registry_names(run_dir, config)[o] for o in obstacles)
                          if is_obstacles else "",
        "configuration": label,
    }


def load_runs(run_dirs: Iterable[str | PathLike]) -> pd.DataFrame:
    """Reads run folders into one tidy table, one row per run x generation.

    Args:
        run_dirs: Run folders, each with ``config.yaml`` and ``metrics.csv``.

    Returns:
        Columns ``run`` (folder name; the full path where two folders share a name),
        ``seed``, ``name`` (config name), ``env``, ``algorithm`` (maple/matpg),
        ``selection`` (tournament/lexicase; empty for SAC), ``n_obstacles`` (0 for plain envs),
        ``obstacles`` (e.g. ``"0,1"``, empty for plain envs), ``obstacle_names`` (their
        names, ``"Wall,Down"``; :func:`obstacle_names`), ``configuration`` (e.g.
        ``"Lexi. MATPG"``, ``"Lexi. MATPG (structure)"`` for agents observing the
        obstacle's structure, ``"SAC"`` for ``matpg sac`` runs; the config name for plain
        envs), then every ``metrics.csv``
        column (validation columns empty on non-validated generations).

    Raises:
        ValueError: If no folder is given, or a folder lacks ``config.yaml`` or
            ``metrics.csv``, or its ``metrics.csv`` has no ``generation`` column, or its
            ``config.yaml`` names an obstacle its registry does not have, or two folders
            give one obstacle index two names (user obstacles of different files).
    """
    dirs = [Path(d) for d in run_dirs]
    if not dirs:
        raise ValueError("load_runs: no run folders given")
    names = [d.name for d in dirs]
    unique = len(set(names)) == len(names)
    frames = []
    for d in dirs:
        config_path, metrics_path = d / "config.yaml", d / "metrics.csv"
        missing = [p.name for p in (config_path, metrics_path) if not p.is_file()]
        if missing:
            raise ValueError(f"run folder {d}: missing {' and '.join(missing)}")
        try:
            config = yaml.safe_load(config_path.read_text()) or {}
        except yaml.YAMLError as exc:
            raise ValueError(f"run folder {d}: config.yaml is not valid YAML ({exc})") from None
        if not isinstance(config, Mapping):
            raise ValueError(f"run folder {d}: config.yaml is not a mapping")
        try:
            metrics = pd.read_csv(metrics_path)
        except pd.errors.EmptyDataError:
            raise ValueError(f"run folder {d}: metrics.csv is empty") from None
        if "generation" not in metrics.columns:
            raise ValueError(f"run folder {d}: metrics.csv has no 'generation' column")
        _check_obstacles(d, config)
        ident = {"run": d.name if unique else str(d), **_run_identity(d, config)}
        for key in reversed(RUN_KEYS):
            metrics.insert(0, key, ident[key])
        frames.append(metrics)
    _check_same_names(frames)
    return pd.concat(frames, ignore_index=True, sort=False)


def _check_same_names(frames: list[pd.DataFrame]) -> None:
    """Refuse runs that give one obstacle index two names (runs of two obstacle files are
    not compared)."""
    seen: dict[int, tuple[str, str]] = {}
    for f in frames:
        if f.empty:
            continue
        run, indices, labels = (str(f[c].iloc[0]) for c in ("run", "obstacles", "obstacle_names"))
        for k, label in zip(indices.split(","), labels.split(","), strict=True):
            if not k:
                continue
            first = seen.setdefault(int(k), (label, run))
            if first[0] != label:
                raise ValueError(f"run folders {first[1]} and {run} name obstacle {k} "
                                 f"differently ({first[0]}, {label}): their configs' obstacle "
                                 "files differ; report them apart")


# ------------------------------------------------------------------- published data


def default_reference_dir(repo_root: str | PathLike | None = None) -> Path:
    """The reference folder of the authors' data: ``<repo_root>/../shared/reference`` when
    ``repo_root`` is given, else the fetched cache (``matpg reference fetch``) or the
    developers' copy beside the checkout (:func:`matpg.reference_files.find_dir`).

    Raises:
        matpg.reference_files.ReferenceMissing: no folder holds the data (the message says
            how to fetch it).
    """
    if repo_root is not None:
        return Path(repo_root).parent / "shared" / "reference"
    from matpg.reference_files import find_dir

    return find_dir(need="eurogp2026/all_data.csv")


def read_results_csv(path: str | PathLike) -> pd.DataFrame:
    """Reads a result CSV with the quirks of the published files handled.

    ``obstacleTrain`` is read as a string (``'0'..'4'`` or ``'none'``), and unnamed
    columns (the empty third column of dataBodyChanged.csv, the row-number column of
    all_data.csv) are dropped.

    Args:
        path: CSV file.

    Returns:
        The table as a DataFrame.
    """
    df = pd.read_csv(path, dtype={"obstacleTrain": str})
    unnamed = [c for c in df.columns if str(c).startswith("Unnamed")]
    return df.drop(columns=unnamed)


_SEED_RE = re.compile(r"seed(\d+)|out\.(\d+)\.")
_GECCO_COLS = ["generation", "n_vertices", "n_action_roots", "n_team_roots",
               "train_min", "train_avg", "train_max"]
_GECCO_TIMES = ["t_mutat", "t_eval", "t_valid", "t_decim", "t_total"]


def read_gecco_log(path: str | PathLike) -> pd.DataFrame:
    """Parses one GECCO-2025 ``.std`` training log (whitespace table, two header lines).

    Each data row holds Gen, NbVert, NbActR, NbTeamR and the three Train columns; the
    three Valid columns (Min, Avg, Max) are present only on validated generations
    (blank otherwise, so a plain whitespace split shifts the times left: the row is
    read by its field count); then T_mutat, T_eval, T_valid, T_decim, T_total. When
    T_decim and T_total merge into one field (T_total >= 100000 s, some TPG logs) the
    times are left empty but the scores are kept.

    Args:
        path: Log file.

    Returns:
        Columns ``generation, n_vertices, n_action_roots, n_team_roots, train_min,
        train_avg, train_max, valid_min, valid_avg, valid_max, t_mutat, t_eval, t_valid,
        t_decim, t_total`` (float64 except the integer counts; valid_* NaN on
        non-validated rows).
    """
    rows = []
    for line in Path(path).read_text().splitlines():
        tokens = line.split()
        if not tokens or not re.fullmatch(r"\d+", tokens[0]):
            continue  # header lines
        n = len(tokens)
        if n not in (11, 12, 14, 15):
            raise ValueError(f"{path}: cannot read row with {n} fields: {line.strip()!r}")
        has_valid = n >= 14
        head = [float(t) for t in tokens[:7]]
        valid = [float(t) for t in tokens[7:10]] if has_valid else [np.nan] * 3
        rest = tokens[10:] if has_valid else tokens[7:]
        times = [float(t) for t in rest] if len(rest) == 5 else [np.nan] * 5
        rows.append(head + valid + times)
    cols = _GECCO_COLS + ["valid_min", "valid_avg", "valid_max"] + _GECCO_TIMES
    df = pd.DataFrame(rows, columns=cols)
    for c in ("generation", "n_vertices", "n_action_roots", "n_team_roots"):
        df[c] = df[c].astype(np.int64)
    return df


def read_gecco_logs(log_dir: str | PathLike, pattern: str = "MAPLE.half_cheetah.seed*.std"
                    ) -> pd.DataFrame:
    """Reads every GECCO-2025 log of a folder into one table with a ``seed`` column.

    Args:
        log_dir: Folder of ``.std`` logs (``reference/gecco2025/logs``).
        pattern: File glob; the seed is read from ``seed<k>`` (or ``out.<k>.``) in the name.

    Returns:
        :func:`read_gecco_log` columns with ``seed`` first, sorted by seed and generation.

    Raises:
        FileNotFoundError: If no file matches.
    """
    files = sorted(Path(log_dir).glob(pattern))
    if not files:
        raise FileNotFoundError(f"no {pattern} in {log_dir}")
    frames = []
    for f in files:
        m = _SEED_RE.search(f.name)
        seed = int(next(g for g in m.groups() if g is not None)) if m else len(frames)
        frames.append(read_gecco_log(f).assign(seed=seed))
    df = pd.concat(frames, ignore_index=True)
    df = df[["seed"] + [c for c in df.columns if c != "seed"]]
    return df.sort_values(["seed", "generation"]).reset_index(drop=True)
