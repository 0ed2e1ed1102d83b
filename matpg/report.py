"""Reports of matpg's runs: tables and figures of a group of run folders.

:func:`write_run_report` reads the runs (:mod:`matpg.results`), computes the summary, the
final scores, the Welch test of a reference configuration against the others and the
comparison with the original's logs (:mod:`matpg.stats`, the same recipes that reproduce
the published numbers in :mod:`matpg.reference`), and draws curves and box plots
(:mod:`matpg.plots`).
"""

from __future__ import annotations

from collections.abc import Iterable
from os import PathLike
from pathlib import Path

import pandas as pd

from . import plots
from .results import (
    OBSTACLE_NAMES,
    default_reference_dir,
    load_runs,
    read_results_csv,
    validation_cases,
)
from .stats import (
    final_samples,
    final_scores,
    original_comparison,
    summarise_runs,
    welch_against,
)

__all__ = ["comparison_markdown", "write_run_report"]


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

    * ``summary.csv``: :func:`matpg.stats.summarise_runs`;
    * ``finals.csv``: :func:`matpg.stats.final_scores` (one row per run);
    * ``welch.csv``: :func:`matpg.stats.welch_against` (only when some obstacle set has
      the reference configuration and another one, each with >= 2 seeds);
    * per obstacle set (suffix ``_obs01`` etc., none for plain envs):
      ``curves<suffix>.png/.pdf`` (:func:`matpg.plots.plot_run_curves`) and
      ``final_boxes<suffix>.png/.pdf`` (:func:`matpg.plots.plot_final_boxes`);
    * ``final_boxes_mixed.png/.pdf`` when several obstacle sets have a ``mixed`` case:
      one panel per set, as the paper's Fig. 8b.
    * ``original_comparison.csv/.md``: :func:`matpg.stats.original_comparison`, when the
      original's ``all_data.csv`` is in ``reference_dir`` (default
      :func:`matpg.results.default_reference_dir`) and some run shares its obstacle sets
      and generations.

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

    cases = validation_cases(runs)
    if case is None:
        case = "mixed" if "mixed" in cases else ("main" if "main" in cases
                                                 else (cases[0] if cases else "mixed"))
    samples = final_samples(runs, case)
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
            plots.plot_final_boxes(finals[fsel], cases=validation_cases(part),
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


def comparison_markdown(table: pd.DataFrame) -> str:
    """:func:`matpg.stats.original_comparison` as a Markdown table (scores to one decimal)."""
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
