"""Result reports: tables and figures of matpg run folders and of the published reference data.

Two entry points, both writing CSV tables and PNG + PDF figures to a folder and returning
the written paths:

* :func:`write_run_report` for matpg run folders (``config.yaml`` + ``metrics.csv`` written
  by :mod:`matpg.train`): a summary of the final validation scores per configuration,
  the Welch test of a reference configuration against the others, curves and box plots;
* :func:`write_reference_report` for ``reference/`` (the EuroGP-2026 CSVs and the GECCO-2025
  MAPLE logs): the paper's numbers that the published data reproduce (T1 second half, T2
  from the published summary statistics, Fig. 3, Fig. 6, the Sec. 7 agent, the GECCO MAPLE
  final score), each next to its published value in ``report.md``.

Only tables are read; the algorithms are never imported. Statistics recipes are those of
:mod:`matpg.stats` (DATA.md section 3).
"""

from __future__ import annotations

import os
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from . import plots
from .stats import (
    DIFFICULTY_ORDER,
    OBSTACLE_NAMES,
    PUBLISHED_DENOMINATORS,
    best_agent_scores,
    body_size_ratios,
    format_mean_sd,
    minmax_normalise_rows,
    mixed_training_table,
    read_results_csv,
    transfer_matrix,
    welch_table,
    welch_table_from_stats,
)

__all__ = [
    "FIG8A_FINAL_STATS",
    "PUBLISHED",
    "default_reference_dir",
    "final_scores",
    "gecco_final_scores",
    "load_runs",
    "read_gecco_log",
    "read_gecco_logs",
    "summarise_runs",
    "welch_against",
    "write_reference_report",
    "write_run_report",
]

RUN_KEYS = ["run", "seed", "name", "env", "algorithm", "selection", "n_obstacles",
            "obstacles", "configuration"]
"""Identification columns :func:`load_runs` puts before the metrics."""

GROUP_KEYS = ["configuration", "n_obstacles", "obstacles"]
"""Columns a configuration group is keyed by (seeds of one setting)."""

_SELECTION_LABELS = {"tournament": "Tourn.", "lexicase": "Lexi."}
_ALGORITHM_LABELS = {"maple": "MAPLE", "matpg": "MATPG"}

# Paper configuration label <-> dataMultiObstacle.csv folder; row order of T1 and T2.
_T1_ROWS = {
    "naive_tournament_maple": "MAPLE Tourn.",
    "naive_tournament_matpg": "MATPG Tourn.",
    "naive_lexicase_maple": "MAPLE Lexi.",
    "naive_lexicase_matpg": "MATPG Lexi.",
}

FIG8A_FINAL_STATS: dict[int, dict[str, tuple[float, float, int]]] = {
    2: {"Lexi. MATPG": (954.0, 158.5, 10), "Tourn. MAPLE": (377.4, 277.9, 10),
        "Tourn. MATPG": (500.5, 325.5, 10), "Lexi. MAPLE": (341.9, 64.5, 10)},
    3: {"Lexi. MATPG": (636.7, 110.8, 10), "Tourn. MAPLE": (213.1, 52.5, 10),
        "Tourn. MATPG": (266.8, 86.9, 10), "Lexi. MAPLE": (184.3, 39.2, 10)},
    4: {"Lexi. MATPG": (464.0, 105.5, 10), "Tourn. MAPLE": (223.9, 72.6, 10),
        "Tourn. MATPG": (282.8, 92.8, 10), "Lexi. MAPLE": (214.9, 33.3, 10)},
    5: {"Lexi. MATPG": (552.9, 193.8, 10), "Tourn. MAPLE": (157.3, 77.4, 10),
        "Tourn. MATPG": (160.9, 125.0, 10), "Lexi. MAPLE": (239.3, 55.5, 10)},
}
"""Final (gen 1999) best-agent mixed validation score, mean and sd (ddof=1) over n = 10 seeds,
per number of training obstacles, read from the Fig. 8a vector paths (DATA.md 3d). Only the
five-obstacle row is behind a published number (T2)."""

PUBLISHED: dict[str, object] = {
    # T1 second half: Wall Down Maze Jump Stairs, per row (DATA.md 3c).
    "t1": {
        "MAPLE Tourn.": "0.24±0.2 0.25±0.2 0.12±0.1 0.13±0.1 0.21±0.2",
        "MATPG Tourn.": "0.30±0.2 0.15±0.2 0.13±0.2 0.12±0.1 0.30±0.3",
        "MAPLE Lexi.": "0.12±0.2 0.60±0.2 0.15±0.2 0.10±0.0 0.10±0.1",
        "MATPG Lexi.": "0.46±0.3 0.91±0.2 0.24±0.3 0.14±0.1 0.45±0.4",
    },
    # T2: Lexi. MATPG against each, p (3 decimals) and d (2 decimals) (DATA.md 3d).
    "t2": {"Tourn. MAPLE": (0.000, 2.68), "Tourn. MATPG": (0.000, 2.40),
           "Lexi. MAPLE": (0.001, 2.20)},
    # Sec. 7, best MATPG agent (lexicase seed 1), Wall Down Maze Jump Stairs.
    "sec7": {0: 0.74, 1: 0.95, 4: 0.32, 2: 0.16, 3: 0.77},
    # Fig. 3: classic mean and the variant ratios, 2 decimals.
    "fig3_classic": 3622,
    "fig3": {"foot,big": 0.68, "foot,small": 0.75, "shin,big": 0.79, "shin,small": 0.76,
             "thigh,big": 0.94, "thigh,small": 0.72, "torso,big": 0.81, "torso,small": 0.58},
    # Fig. 6 raw diagonal (agent trained and tested on the same obstacle), index -> score.
    "fig6_diagonal": {0: 735.66, 1: 1280.27, 2: 661.79, 3: 467.64, 4: 374.76},
    # GECCO-2025 MAPLE Half Cheetah final validation score (DATA.md 4.1).
    "gecco_maple": {"mean": 2690.4, "sd": 226.3, "median": 2779.6,
                    "seeds": [2760.6, 2509.1, 2798.6, 2369.6, 2916.2, 2446.5, 2815.2,
                              3008.9, 2444.8, 2834.2]},
}
"""The published values :func:`write_reference_report` checks against (from DATA.md)."""


def default_reference_dir(repo_root: str | PathLike | None = None) -> Path:
    """The reference folder of a checkout: ``<repo_root>/../shared/reference``.

    Args:
        repo_root: Repository root (default: the one holding this package).
    """
    root = Path(repo_root) if repo_root is not None else Path(__file__).resolve().parents[1]
    return root.parent / "shared" / "reference"


# ------------------------------------------------------------------------------ runs


def _run_identity(run_dir: Path, config: Mapping) -> dict:
    env = config.get("env") or {}
    graph = config.get("graph") or {}
    selection = config.get("selection") or {}
    env_id = str(env.get("id", ""))
    algorithm = str(graph.get("algorithm", "maple")).lower()
    method = str(selection.get("method", "tournament")).lower()
    obstacles = [int(o) for o in (env.get("obstacles") or [])]
    is_obstacles = env_id.startswith("Obstacles/") or bool(obstacles)
    if is_obstacles:
        sel = _SELECTION_LABELS.get(method, method.capitalize())
        alg = _ALGORITHM_LABELS.get(algorithm, algorithm.upper())
        label = f"{sel} {alg}"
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
        "configuration": label,
    }


def load_runs(run_dirs: Iterable[str | PathLike]) -> pd.DataFrame:
    """Reads run folders into one tidy table, one row per run x generation.

    Args:
        run_dirs: Run folders, each with ``config.yaml`` and ``metrics.csv``.

    Returns:
        Columns ``run`` (folder name; the full path where two folders share a name),
        ``seed``, ``name`` (config name), ``env``, ``algorithm`` (maple/matpg),
        ``selection`` (tournament/lexicase), ``n_obstacles`` (0 for plain envs),
        ``obstacles`` (e.g. ``"0,1"``, empty for plain envs), ``configuration`` (e.g.
        ``"Lexi. MATPG"``; the config name for plain envs), then every ``metrics.csv``
        column (validation columns empty on non-validated generations).

    Raises:
        ValueError: If no folder is given, or a folder lacks ``config.yaml`` or
            ``metrics.csv``, or its ``metrics.csv`` has no ``generation`` column.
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
        ident = {"run": d.name if unique else str(d), **_run_identity(d, config)}
        for key in reversed(RUN_KEYS):
            metrics.insert(0, key, ident[key])
        frames.append(metrics)
    return pd.concat(frames, ignore_index=True, sort=False)


def _cases(df: pd.DataFrame) -> list[str]:
    return plots.validation_cases(df)


def final_scores(df: pd.DataFrame) -> pd.DataFrame:
    """The final validation scores of each run: its last validated generation.

    A run validates every k generations and at its last one, so for a finished run this
    is its last generation; for a run still going, the latest validated one. The last
    generation is taken per case (a case validated at every validation point gives the
    same row for every case).

    Args:
        df: :func:`load_runs` table.

    Returns:
        One row per run: the run keys, ``last_generation`` (last logged generation),
        ``final_generation`` (generation of the scores), ``valid_<case>`` and
        ``valid_sections_<case>`` for every case.
    """
    rows = []
    cases = _cases(df)
    for run, part in df.groupby("run", sort=False):
        part = part.sort_values("generation")
        row = {k: part[k].iloc[0] for k in RUN_KEYS}
        row["last_generation"] = int(part["generation"].iloc[-1])
        final_gen = np.nan
        for case in cases:
            score = pd.to_numeric(part[f"valid_{case}"], errors="coerce")
            valid = part[score.notna()]
            if valid.empty:
                row[f"valid_{case}"] = np.nan
                row[f"valid_sections_{case}"] = np.nan
                continue
            last = valid.iloc[-1]
            row[f"valid_{case}"] = float(last[f"valid_{case}"])
            sec = f"valid_sections_{case}"
            row[sec] = float(last[sec]) if sec in last and pd.notna(last[sec]) else np.nan
            final_gen = int(last["generation"]) if np.isnan(final_gen) else max(
                final_gen, int(last["generation"]))
        row["final_generation"] = final_gen
        rows.append(row)
    front = [*RUN_KEYS, "last_generation", "final_generation"]
    if not rows:
        return pd.DataFrame(columns=front)
    out = pd.DataFrame(rows)
    return out[front + [c for c in out.columns if c not in front]]


def _group_order(keys: tuple) -> tuple:
    conf, n, obstacles = keys
    rank = ["Tourn. MAPLE", "Tourn. MATPG", "Lexi. MAPLE", "Lexi. MATPG"]
    return (n, obstacles, rank.index(conf) if conf in rank else len(rank), conf)


def summarise_runs(df: pd.DataFrame) -> pd.DataFrame:
    """Per configuration and obstacle set: seeds and final validation scores.

    Args:
        df: :func:`load_runs` table.

    Returns:
        One row per (configuration, n_obstacles, obstacles) with ``n_seeds``, ``seeds``
        (e.g. ``"0,1,2"``), ``final_generation`` (the smallest final validated generation
        over the seeds) and ``final_generation_max`` (the largest; equal when every seed
        finished), then per validation case ``valid_<case>_mean``, ``valid_<case>_sd``
        (ddof=1 over seeds; empty with one seed), ``valid_<case>`` (text ``mean ± sd``,
        1 decimal), ``sections_<case>_mean`` and ``sections_<case>_sd`` (sections
        passed). Rows ordered by obstacle set, then Tourn. MAPLE, Tourn. MATPG,
        Lexi. MAPLE, Lexi. MATPG.
    """
    finals = final_scores(df)
    cases = _cases(df)
    rows = []
    for keys, part in finals.groupby(GROUP_KEYS, sort=False):
        row = dict(zip(GROUP_KEYS, keys, strict=True))
        row["n_seeds"] = int(part["seed"].nunique())
        row["seeds"] = ",".join(str(s) for s in sorted(part["seed"].unique()))
        gens = part["final_generation"].dropna()
        row["final_generation"] = int(gens.min()) if len(gens) else np.nan
        row["final_generation_max"] = int(gens.max()) if len(gens) else np.nan
        for case in cases:
            v = part[f"valid_{case}"].dropna().to_numpy(np.float64)
            mean = float(v.mean()) if v.size else np.nan
            sd = float(v.std(ddof=1)) if v.size > 1 else np.nan
            row[f"valid_{case}_mean"] = mean
            row[f"valid_{case}_sd"] = sd
            # One seed has no sd: the cell shows the mean alone.
            if v.size > 1:
                row[f"valid_{case}"] = format_mean_sd(mean, sd, 1, 1).replace("±", " ± ")
            else:
                row[f"valid_{case}"] = f"{mean:.1f}" if v.size else ""
            s = part[f"valid_sections_{case}"].dropna().to_numpy(np.float64)
            row[f"sections_{case}_mean"] = float(s.mean()) if s.size else np.nan
            row[f"sections_{case}_sd"] = float(s.std(ddof=1)) if s.size > 1 else np.nan
        rows.append(row)
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    order = sorted(range(len(out)), key=lambda i: _group_order(tuple(out.loc[i, GROUP_KEYS])))
    return out.iloc[order].reset_index(drop=True)


def _welch_samples(df: pd.DataFrame, case: str) -> dict[tuple[int, str], dict[str, np.ndarray]]:
    """Obstacle set -> configuration -> final scores of ``case`` over seeds (n >= 1)."""
    finals = final_scores(df)
    col = f"valid_{case}"
    if col not in finals:
        return {}
    out: dict[tuple[int, str], dict[str, np.ndarray]] = {}
    for (n, obstacles), part in finals.groupby(["n_obstacles", "obstacles"], sort=True):
        samples = {}
        for conf in plots.order_configurations(part["configuration"].astype(str)):
            v = part.loc[part["configuration"] == conf, col].dropna().to_numpy(np.float64)
            if v.size:
                samples[conf] = v
        if samples:
            out[(int(n), str(obstacles))] = samples
    return out


def welch_against(
    df: pd.DataFrame,
    reference: str = "Lexi. MATPG",
    case: str = "mixed",
    alpha: float = 0.05,
    n_comparisons: int = 10,
) -> pd.DataFrame:
    """Welch t-test of a reference configuration against the others (the paper's T2).

    The sample per configuration is the final validation score of ``case`` of each seed
    (:func:`final_scores`), as in DATA.md 3d. Configurations are compared within one
    obstacle set only; configurations with fewer than 2 seeds are left out. Recipe:
    :func:`matpg.stats.welch_table` (two-sided Welch, Cohen's d with the average-variance
    pooling, Bonferroni ``alpha / n_comparisons``).

    Args:
        df: :func:`load_runs` table.
        reference: Reference configuration label.
        case: Validation case (``mixed``; ``main`` for plain envs).
        alpha: Family-wise significance level.
        n_comparisons: Bonferroni divisor (10 in the paper).

    Returns:
        One row per (obstacle set, other configuration): ``n_obstacles, obstacles,
        reference, other, case`` and the columns of :func:`matpg.stats.welch_table`
        (``mean_ref, sd_ref, n_ref, mean, sd, n, t, df, p, d, alpha_corrected,
        significant``).

    Raises:
        ValueError: If no obstacle set has the reference with >= 2 seeds and another
            configuration with >= 2 seeds.
    """
    tables = []
    for (n, obstacles), samples in _welch_samples(df, case).items():
        samples = {k: v for k, v in samples.items() if v.size >= 2}
        if reference not in samples or len(samples) < 2:
            continue
        table = welch_table(samples, reference, alpha=alpha, n_comparisons=n_comparisons)
        table = table.reset_index()
        table.insert(0, "case", case)
        table.insert(0, "reference", reference)
        table.insert(0, "obstacles", obstacles)
        table.insert(0, "n_obstacles", n)
        tables.append(table)
    if not tables:
        raise ValueError(
            f"welch_against: no obstacle set has {reference!r} and another configuration "
            f"with >= 2 seeds of final valid_{case} scores"
        )
    out = pd.concat(tables, ignore_index=True)
    front = ["n_obstacles", "obstacles", "reference", "other", "case"]
    return out[front + [c for c in out.columns if c not in front]]


def _setting_title(n: int, obstacles: str) -> str:
    if n == 0:
        return "Plain environment"
    names = ", ".join(OBSTACLE_NAMES[int(o)] for o in obstacles.split(","))
    return f"{n} obstacle{'s' if n > 1 else ''} ({names})"


def _setting_stem(n: int, obstacles: str) -> str:
    return "" if n == 0 else "_obs" + obstacles.replace(",", "")


def write_run_report(
    run_dirs: Iterable[str | PathLike],
    out_dir: str | PathLike,
    reference: str = "Lexi. MATPG",
    case: str | None = None,
    reference_dir: str | PathLike | None = None,
) -> list[Path]:
    """Tables and figures of a group of matpg runs.

    Writes to ``out_dir``:

    * ``summary.csv``: :func:`summarise_runs`;
    * ``finals.csv``: :func:`final_scores` (one row per run);
    * ``welch.csv``: :func:`welch_against` (only when some obstacle set has the reference
      configuration and another one, each with >= 2 seeds);
    * per obstacle set (suffix ``_obs01`` etc., none for plain envs):
      ``curves<suffix>.png/.pdf`` (:func:`matpg.plots.plot_run_curves`) and
      ``final_boxes<suffix>.png/.pdf`` (:func:`matpg.plots.plot_final_boxes`);
    * ``final_boxes_mixed.png/.pdf`` when several obstacle sets have a ``mixed`` case:
      one panel per set, as the paper's Fig. 8b.
    * ``original_comparison.csv/.md``: :func:`original_comparison`, when the original's
      ``all_data.csv`` is in ``reference_dir`` (default :func:`default_reference_dir`) and
      some run shares its obstacle sets and generations.

    Args:
        run_dirs: Run folders.
        out_dir: Output folder (created).
        reference: Reference configuration of the Welch test.
        case: Case of the Welch test (default ``mixed`` if present, else ``main``, else
            the first case).

    Returns:
        The written files.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = load_runs(run_dirs)
    written: list[Path] = []

    summary = summarise_runs(runs)
    summary.to_csv(out / "summary.csv", index=False)
    written.append(out / "summary.csv")
    finals = final_scores(runs)
    finals.to_csv(out / "finals.csv", index=False)
    written.append(out / "finals.csv")

    cases = _cases(runs)
    if case is None:
        case = "mixed" if "mixed" in cases else ("main" if "main" in cases
                                                 else (cases[0] if cases else "mixed"))
    samples = _welch_samples(runs, case)
    if any(reference in s and s[reference].size >= 2
           and sum(v.size >= 2 for k, v in s.items() if k != reference) >= 1
           for s in samples.values()):
        welch_against(runs, reference, case).to_csv(out / "welch.csv", index=False)
        written.append(out / "welch.csv")

    settings = list(runs.groupby(["n_obstacles", "obstacles"], sort=True).groups)
    for n, obstacles in settings:
        sel = (runs["n_obstacles"] == n) & (runs["obstacles"] == obstacles)
        part = runs[sel]
        title = _setting_title(int(n), str(obstacles))
        if int(n) == 0:
            title = ", ".join(sorted(set(part["env"].astype(str)))) or title
        stem = _setting_stem(int(n), str(obstacles))
        written += plots.save(plots.plot_run_curves(part, title=title), out / f"curves{stem}")
        fsel = (finals["n_obstacles"] == n) & (finals["obstacles"] == obstacles)
        written += plots.save(
            plots.plot_final_boxes(finals[fsel], cases=_cases(part),
                                   title=f"{title}: final validation scores per seed"),
            out / f"final_boxes{stem}",
        )
    mixed_sets = [(n, o) for n, o in settings
                  if "valid_mixed" in finals
                  and finals.loc[(finals["n_obstacles"] == n) & (finals["obstacles"] == o),
                                 "valid_mixed"].notna().any()]
    if len(mixed_sets) > 1:
        long = finals[finals["valid_mixed"].notna()].assign(
            panel=[_setting_title(int(n), str(o))
                   for n, o in zip(finals.loc[finals["valid_mixed"].notna(), "n_obstacles"],
                                   finals.loc[finals["valid_mixed"].notna(), "obstacles"],
                                   strict=True)],
            value=lambda f: f["valid_mixed"])
        fig = plots.plot_boxes(long, ylabel="Final validation score (mixed episodes)",
                               panel_order=[_setting_title(int(n), str(o))
                                            for n, o in mixed_sets],
                               title="Best agent on episodes with all trained obstacles")
        written += plots.save(fig, out / "final_boxes_mixed")
    all_data = Path(reference_dir or default_reference_dir()) / "eurogp2026" / "all_data.csv"
    if all_data.is_file():
        table = original_comparison(runs, read_results_csv(all_data))
        if not table.empty:
            table.to_csv(out / "original_comparison.csv", index=False)
            (out / "original_comparison.md").write_text(comparison_markdown(table))
            written += [out / "original_comparison.csv", out / "original_comparison.md"]
    return written


# ----------------------------------------------------------- against the original's logs

_TASK_GROUPS = {2: "twoTasks", 3: "threeTasks"}


def original_comparison(runs: pd.DataFrame, all_data: pd.DataFrame) -> pd.DataFrame:
    """matpg's validation scores next to the original's at the same generations.

    For every (configuration, obstacle set, validation generation, case) of ``runs`` that
    the original's per-generation logs (``all_data.csv``, two and three obstacles) also
    hold: the original's mean, min and max over its seeds, and matpg's mean over its own
    seeds. Cases map to the original's columns as DATA.md 1.4: obstacle ``k`` to
    ``ValidationScoreObs<k>`` (best agent of the population on that obstacle), ``mixed`` to
    ``ValidationScoreObs<all obstacles>`` (best agent on mixed episodes).

    Args:
        runs: :func:`load_runs` table.
        all_data: the original's ``all_data.csv`` (:func:`matpg.stats.read_results_csv`).

    Returns:
        Columns ``configuration, obstacles, generation, case, matpg_mean, matpg_min,
        matpg_max, matpg_seeds, matpg_sections, original_mean, original_min,
        original_max, original_seeds, original_sections, inside`` (matpg's mean within the
        original's [min, max]); empty when nothing matches.
    """
    names = {name.lower(): k for k, name in OBSTACLE_NAMES.items()}
    rows = []
    for (conf, n, obstacles), part in runs.groupby(["configuration", "n_obstacles",
                                                    "obstacles"], sort=False):
        group = _TASK_GROUPS.get(int(n))
        original = all_data[(all_data["folder"] == conf.replace(" ", ""))
                            & (all_data["taskGroup"] == group)] if group else all_data[:0]
        if original.empty:
            continue
        order = obstacles.split(",")
        for case in _cases(part):
            suffix = "".join(sorted(order, key=lambda o: int(o))) if case == "mixed" \
                else str(names.get(case, ""))
            col = f"ValidationScoreObs{suffix}"
            if col not in original or f"valid_{case}" not in part:
                continue
            scores = part[pd.to_numeric(part[f"valid_{case}"], errors="coerce").notna()]
            for gen, at in scores.groupby("generation"):
                ref = original[original["Gen"] == gen]
                if ref.empty:
                    continue
                mine = at[f"valid_{case}"].astype(float)
                rows.append({
                    "configuration": conf, "obstacles": obstacles, "generation": int(gen),
                    "case": case, "matpg_mean": mine.mean(), "matpg_min": mine.min(),
                    "matpg_max": mine.max(), "matpg_seeds": len(mine),
                    "matpg_sections": at[f"valid_sections_{case}"].astype(float).mean(),
                    "original_mean": ref[col].mean(), "original_min": ref[col].min(),
                    "original_max": ref[col].max(), "original_seeds": len(ref),
                    "original_sections": ref[col.replace("Score", "Success")].mean(),
                    "inside": bool(ref[col].min() <= mine.mean() <= ref[col].max()),
                })
    return pd.DataFrame(rows, columns=[
        "configuration", "obstacles", "generation", "case", "matpg_mean", "matpg_min",
        "matpg_max", "matpg_seeds", "matpg_sections", "original_mean", "original_min",
        "original_max", "original_seeds", "original_sections", "inside"])


def comparison_markdown(table: pd.DataFrame) -> str:
    """:func:`original_comparison` as a Markdown table (scores to one decimal)."""
    lines = ["| configuration | obstacles | generation | case | matpg (seeds) | sections | "
             "original mean [min - max] (seeds) | sections | inside |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        mine = f"{r.matpg_mean:.1f}" if r.matpg_seeds == 1 else \
            f"{r.matpg_mean:.1f} [{r.matpg_min:.1f} - {r.matpg_max:.1f}]"
        lines.append(
            f"| {r.configuration} | {r.obstacles} | {r.generation} | {r.case} | "
            f"{mine} ({r.matpg_seeds}) | {r.matpg_sections:.1f} | {r.original_mean:.1f} "
            f"[{r.original_min:.1f} - {r.original_max:.1f}] ({r.original_seeds}) | "
            f"{r.original_sections:.1f} | {'yes' if r.inside else 'no'} |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------- GECCO MAPLE logs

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


def gecco_final_scores(logs: pd.DataFrame) -> pd.Series:
    """Final validation score per seed, the GECCO results.ipynb recipe (DATA.md 4.1).

    Rows with any missing value are dropped and the last remaining row's Valid Max is
    taken (the best surviving root, mean of 20 episodes).

    Args:
        logs: :func:`read_gecco_logs` table.

    Returns:
        Series seed -> final Valid Max.
    """
    full = logs.dropna()
    return full.sort_values(["seed", "generation"]).groupby("seed")["valid_max"].last()


# ------------------------------------------------------------------------ reference


def _mark(ok: bool) -> str:
    return "yes" if ok else "**NO**"


def _t1_table(multi: pd.DataFrame, denominators: Mapping[int, float]) -> pd.DataFrame:
    table = mixed_training_table(multi, denominators)
    rows = []
    for folder, label in _T1_ROWS.items():
        row: dict[str, object] = {"Algo Sel.": label, "folder": folder}
        for k in DIFFICULTY_ORDER:
            mean, sd = table.loc[(folder, k), ["mean", "sd"]]
            row[OBSTACLE_NAMES[k]] = format_mean_sd(mean, sd)
        for k in DIFFICULTY_ORDER:
            mean, sd, n = table.loc[(folder, k), ["mean", "sd", "n"]]
            name = OBSTACLE_NAMES[k]
            row[f"{name}_mean"] = float(mean)
            row[f"{name}_sd"] = float(sd)
            row[f"{name}_n"] = int(n)
        rows.append(row)
    return pd.DataFrame(rows)


def write_reference_report(
    reference_dir: str | PathLike | None = None,
    out_dir: str | PathLike = "results/reference_report",
    overlay_runs: Sequence[str | PathLike] | None = None,
    denominators: Mapping[int, float] = PUBLISHED_DENOMINATORS,
) -> list[Path]:
    """The paper's tables and figures that the reference CSVs reproduce, with a check report.

    Writes to ``out_dir``:

    * ``table1_mixed.csv``: T1 second half (best agent of each five-obstacle run on
      single-obstacle test episodes, score / D_k, mean ± sd over the 1000 episodes):
      columns ``Algo Sel., folder``, the five cells formatted as in the paper
      (``0.24±0.2``) in the paper's column order Wall, Down, Maze, Jump, Stairs, then
      ``<Obstacle>_mean``, ``<Obstacle>_sd``, ``<Obstacle>_n`` raw numbers;
    * ``table1_best_agent.csv``: Sec. 7, the best Lexi. MATPG agent's normalised scores;
    * ``table2_welch.csv``: T2, Welch t-test of Lexi. MATPG against the other three from
      the published five-obstacle summary statistics (Fig. 8a final means and sds, n=10,
      :data:`FIG8A_FINAL_STATS`), with the published p and d; ``fig8a_welch_all.csv``
      the same test for the 2-, 3-, 4- and 5-obstacle settings (reference values only);
    * ``fig3_body_size.csv`` and ``fig3_body_size.png/.pdf``;
    * ``fig6_transfer_raw.csv``, ``fig6_transfer_normalised.csv`` (index = test obstacle,
      columns = training condition, obstacle names) and ``fig6_transfer.png/.pdf``;
    * ``gecco_maple_final.csv`` (final Valid Max per seed) and
      ``gecco_maple_curves.png/.pdf`` (mean ± sd over the 10 seeds, with the matpg runs
      of ``overlay_runs`` drawn over them);
    * ``report.md``: every reproduced number next to the published one.

    Args:
        reference_dir: The ``reference`` folder (default :func:`default_reference_dir`).
        out_dir: Output folder (created).
        overlay_runs: Optional matpg run folders drawn on the GECCO curves.
        denominators: D_k of T1 (default: the published values, DATA.md 3b2).

    Returns:
        The written files.

    Raises:
        FileNotFoundError: If ``reference_dir`` lacks ``eurogp2026/dataMultiObstacle.csv``.
    """
    ref = Path(reference_dir) if reference_dir is not None else default_reference_dir()
    eurogp = ref / "eurogp2026"
    if not (eurogp / "dataMultiObstacle.csv").is_file():
        raise FileNotFoundError(f"reference data not found: {eurogp / 'dataMultiObstacle.csv'}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    md: list[str] = [
        "# Reference report: published numbers reproduced from the reference data",
        "",
        f"Reference data: `{os.path.relpath(ref)}`. Recipes: `matpg/stats.py` (reference/DATA.md section 3).",
        "Obstacles are named by environment index (0 Wall, 1 Down, 2 Jump, 3 Stairs, 4 Maze).",
        "Published values are those transcribed in reference/DATA.md (paper text, tables and "
        "figure labels); a number matches when the reproduced value rounded to the published "
        "number's decimals equals it.",
        "",
    ]
    mismatches: list[str] = []

    def csv(df: pd.DataFrame, name: str, index: bool = False) -> None:
        df.to_csv(out / name, index=index)
        written.append(out / name)

    # ---- T1 second half
    multi = read_results_csv(eurogp / "dataMultiObstacle.csv")
    t1 = _t1_table(multi, denominators)
    csv(t1, "table1_mixed.csv")
    names = [OBSTACLE_NAMES[k] for k in DIFFICULTY_ORDER]
    md += ["## Table 1, second half: best agent, normalised per-obstacle scores", "",
           "Five-obstacle training, best agent of each run tested on 100 episodes per obstacle; "
           "score / D_k, D = " + ", ".join(f"{OBSTACLE_NAMES[k]} {denominators[k]:g}"
                                           for k in DIFFICULTY_ORDER)
           + " (Jump and Stairs: values inside the recovered intervals); mean ± sd (ddof=1) "
           "over the 1000 episodes of the 10 seeds.", "",
           "| Algo Sel. | " + " | ".join(names) + " | all match |",
           "|---|" + "---|" * (len(names) + 1)]
    for _, row in t1.iterrows():
        published = PUBLISHED["t1"][row["Algo Sel."]].split()
        cells, ok_row = [], True
        for name, pub in zip(names, published, strict=True):
            ok = row[name] == pub
            ok_row &= ok
            if not ok:
                mismatches.append(f"T1 {row['Algo Sel.']} {name}: {row[name]} vs {pub}")
            cells.append(f"{row[f'{name}_mean']:.3f}±{row[f'{name}_sd']:.3f} → {row[name]} "
                         f"(pub. {pub})")
        md.append(f"| {row['Algo Sel.']} | " + " | ".join(cells) + f" | {_mark(ok_row)} |")
    md += ["", "T1 first half (best by any agent in the population) needs the five-obstacle "
           "training logs, which are not published: not reproduced.", ""]

    # ---- Sec. 7 best agent
    seed, best = best_agent_scores(multi, "naive_lexicase_matpg", denominators)
    best_df = pd.DataFrame({"obstacle": [OBSTACLE_NAMES[k] for k in DIFFICULTY_ORDER],
                            "normalised_score": [float(best[k]) for k in DIFFICULTY_ORDER],
                            "published": [PUBLISHED["sec7"][k] for k in DIFFICULTY_ORDER]})
    best_df.insert(0, "training_seed", seed)
    csv(best_df, "table1_best_agent.csv")
    md += [f"## Sec. 7: best MATPG agent (Lexi. MATPG, training seed {seed})", "",
           "| obstacle | reproduced | published | match |", "|---|---|---|---|"]
    for _, r in best_df.iterrows():
        ok = round(r["normalised_score"], 2) == r["published"]
        if not ok:
            mismatches.append(f"Sec. 7 {r['obstacle']}: {r['normalised_score']:.3f} vs "
                              f"{r['published']}")
        md.append(f"| {r['obstacle']} | {r['normalised_score']:.3f} | {r['published']:.2f} | "
                  f"{_mark(ok)} |")
    md.append("")

    # ---- T2 Welch from the published summary statistics
    t2 = welch_table_from_stats(FIG8A_FINAL_STATS[5], "Lexi. MATPG").reset_index()
    t2.insert(0, "reference", "Lexi. MATPG")
    t2["published_p"] = [PUBLISHED["t2"][o][0] for o in t2["other"]]
    t2["published_d"] = [PUBLISHED["t2"][o][1] for o in t2["other"]]
    csv(t2, "table2_welch.csv")
    every = []
    for n, summary in FIG8A_FINAL_STATS.items():
        tab = welch_table_from_stats(summary, "Lexi. MATPG").reset_index()
        tab.insert(0, "n_obstacles", n)
        every.append(tab)
    csv(pd.concat(every, ignore_index=True), "fig8a_welch_all.csv")
    ref_stats = FIG8A_FINAL_STATS[5]["Lexi. MATPG"]
    md += ["## Table 2: Welch t-test, Lexi. MATPG against each configuration", "",
           "Sample: final best-agent validation score on five-obstacle episodes, n = 10 seeds; "
           "means and sds (ddof=1) read from the Fig. 8a vector data (the five-obstacle logs "
           f"are not published). Lexi. MATPG {ref_stats[0]} ± {ref_stats[1]}. Two-sided "
           "Welch; d = (m_a - m_b) / sqrt((s_a² + s_b²) / 2); Bonferroni alpha 0.05 / 10.", "",
           "| vs | mean ± sd | t | df | p | p pub. | d | d pub. | significant | match |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in t2.iterrows():
        ok = round(r["p"], 3) == r["published_p"] and round(r["d"], 2) == r["published_d"]
        if not ok:
            mismatches.append(f"T2 {r['other']}: p {r['p']:.3f} d {r['d']:.2f} vs "
                              f"{r['published_p']:.3f} {r['published_d']:.2f}")
        md.append(f"| {r['other']} | {r['mean']} ± {r['sd']} | {r['t']:.3f} | {r['df']:.1f} | "
                  f"{r['p']:.6f} | {r['published_p']:.3f} | {r['d']:.3f} | "
                  f"{r['published_d']:.2f} | {bool(r['significant'])} | {_mark(ok)} |")
    md.append("")

    # ---- Fig. 3
    ratios = body_size_ratios(read_results_csv(eurogp / "dataBodyChanged.csv"))
    csv(ratios, "fig3_body_size.csv", index=True)
    written += plots.save(plots.plot_body_size(ratios), out / "fig3_body_size")
    classic = float(ratios.loc["classic", "mean"])
    ok = round(classic) == PUBLISHED["fig3_classic"]
    if not ok:
        mismatches.append(f"Fig. 3 classic mean {classic:.2f} vs {PUBLISHED['fig3_classic']}")
    md += ["## Fig. 3: body-size generalisation (MAPLE trained on plain Half Cheetah)", "",
           "Mean score per body over 5 training seeds x 30 episodes, divided by the classic "
           "body's mean.", "", "| body | mean | ratio | published | match |",
           "|---|---|---|---|---|",
           f"| classic | {classic:.2f} | 1 | {PUBLISHED['fig3_classic']} | {_mark(ok)} |"]
    for body, pub in PUBLISHED["fig3"].items():
        r = float(ratios.loc[body, "ratio"])
        ok = round(r, 2) == pub
        if not ok:
            mismatches.append(f"Fig. 3 {body}: {r:.3f} vs {pub}")
        md.append(f"| {body} | {ratios.loc[body, 'mean']:.2f} | {r:.3f} | {pub:.2f} | "
                  f"{_mark(ok)} |")
    md.append("")

    # ---- Fig. 6
    one = read_results_csv(eurogp / "dataOneObstacle.csv")
    raw = transfer_matrix(one)
    norm = minmax_normalise_rows(raw)
    written += plots.save(plots.plot_transfer_matrix(raw, norm), out / "fig6_transfer")

    def named(m: pd.DataFrame) -> pd.DataFrame:
        m = m.rename(index=lambda k: OBSTACLE_NAMES[int(k)],
                     columns=lambda c: "None" if str(c) == "none" else OBSTACLE_NAMES[int(c)])
        return m.rename_axis(index="tested_on", columns="trained_on")

    csv(named(raw), "fig6_transfer_raw.csv", index=True)
    csv(named(norm), "fig6_transfer_normalised.csv", index=True)
    md += ["## Fig. 6: train on one obstacle, test on all", "",
           "Raw cell = mean score over 5 training seeds x 10 episodes; normalised = "
           "(cell - row min) / (diagonal - row min), per test obstacle. The published figure "
           "labels indices 2, 3, 4 as Maze, Jump, Stairs; here they are Jump, Stairs, Maze.",
           "", "| obstacle (trained = tested) | raw diagonal | published | match |",
           "|---|---|---|---|"]
    for k, pub in PUBLISHED["fig6_diagonal"].items():
        v = float(raw.loc[k, str(k)])
        ok = round(v, 2) == pub
        if not ok:
            mismatches.append(f"Fig. 6 diagonal {OBSTACLE_NAMES[k]}: {v:.2f} vs {pub}")
        md.append(f"| {OBSTACLE_NAMES[k]} | {v:.2f} | {pub:.2f} | {_mark(ok)} |")
    md += ["", "All 30 raw and 30 normalised cells are in the CSVs above "
           "(checked cell by cell in DATA.md 3b1).", ""]

    # ---- GECCO MAPLE curves
    log_dir = ref / "gecco2025" / "logs"
    if any(log_dir.glob("MAPLE.half_cheetah.seed*.std")):
        logs = read_gecco_logs(log_dir)
        finals = gecco_final_scores(logs)
        pub = PUBLISHED["gecco_maple"]
        fin_df = pd.DataFrame({"seed": finals.index, "final_valid_max": finals.to_numpy(),
                               "generation": logs.dropna().groupby("seed")["generation"].max()
                               .reindex(finals.index).to_numpy()})
        if len(pub["seeds"]) == len(fin_df):
            fin_df["published"] = pub["seeds"]
        csv(fin_df, "gecco_maple_final.csv")
        overlay = load_runs(overlay_runs) if overlay_runs else None
        written += plots.save(plots.plot_gecco_curves(logs, overlay), out / "gecco_maple_curves")
        if overlay is not None and int(overlay["generation"].max()) < int(logs["generation"].max()):
            # The matpg runs are shorter: the same figure zoomed onto their generations.
            zoom = max(int(overlay["generation"].max()), 1)
            written += plots.save(plots.plot_gecco_curves(logs, overlay, max_generation=zoom),
                                  out / "gecco_maple_curves_zoom")
        mean, sd, med = finals.mean(), finals.std(ddof=1), finals.median()
        checks = [("mean", mean, pub["mean"]), ("sd (ddof=1)", sd, pub["sd"]),
                  ("median", med, pub["median"])]
        md += ["## GECCO-2025: MAPLE on Half Cheetah, final validation score", "",
               "Last row without missing values of each seed's log, Valid Max (best root, 20 "
               "episodes), 10 seeds.", "", "| statistic | reproduced | published | match |",
               "|---|---|---|---|"]
        for name, v, p in checks:
            ok = round(v, 1) == p
            if not ok:
                mismatches.append(f"GECCO MAPLE {name}: {v:.1f} vs {p}")
            md.append(f"| {name} | {v:.1f} | {p} | {_mark(ok)} |")
        seeds_ok = [round(float(v), 1) == p for v, p in zip(finals, pub["seeds"], strict=False)]
        if not all(seeds_ok) or len(seeds_ok) != len(pub["seeds"]):
            mismatches.append("GECCO MAPLE per-seed finals")
        md += [f"| per seed 0-9 | {', '.join(f'{v:.1f}' for v in finals)} | "
               f"{', '.join(str(p) for p in pub['seeds'])} | {_mark(all(seeds_ok))} |", ""]
        if overlay is not None:
            md += [f"Curves: matpg runs overlaid: {', '.join(sorted(overlay['run'].unique()))}.",
                   ""]
    else:
        md += ["## GECCO-2025 MAPLE curves", "", f"No logs in `{log_dir}`: skipped.", ""]

    md += ["## Not reproducible from the published data", "",
           "- Difficulty AUC (29.7/26.0/20.6/16.3/10.4) and D_t: need the single-obstacle "
           "training logs (DATA.md 3a, 3b2).",
           "- T1 first half and the Fig. 8 curves/boxes for 3-5 obstacles: need the 4- and "
           "5-obstacle training logs.", "",
           "## Summary", "",
           "All checked numbers match the published ones." if not mismatches
           else "Mismatches:\n" + "\n".join(f"- {m}" for m in mismatches), ""]
    (out / "report.md").write_text("\n".join(md))
    written.append(out / "report.md")
    return written
