"""Figures of matpg runs and of the published reference data, from DataFrames only.

Every function here takes pandas DataFrames (the tables :mod:`matpg.analysis.tables` reads from
run folders or from the reference CSVs; the statistics drawn are those of
:mod:`matpg.analysis.stats`) and never imports the algorithms. Figures are built on
:class:`matplotlib.figure.Figure` directly (no ``pyplot`` global state, so nothing leaks
between calls and no GUI backend is touched; saving goes through the Agg canvas) and
written as both PNG and PDF by :func:`save`.

Figures:

* :func:`plot_run_curves`: training and validation curves of a group of runs, mean ± sd
  over seeds per configuration, one panel per validation case (generic form:
  :func:`plot_mean_sd_curves`);
* :func:`plot_final_boxes`: box plots of the final validation scores per configuration,
  seeds drawn as points (the paper's Fig. 8b; generic form: :func:`plot_boxes`);
* :func:`plot_body_size`: Fig. 3, mean score of each body variant relative to the classic
  body;
* :func:`plot_transfer_matrix`: Fig. 6, train-on-one / test-on-all matrix, raw and row
  min-max normalised, with the (correct) obstacle names on the axes;
* :func:`plot_single_obstacle_curves`: Fig. 5, the single-obstacle validation curves
  normalised by their final mean, one panel per obstacle with its difficulty AUC;
* :func:`plot_sample_efficiency`: Fig. 7, normalised validation scores against the
  environment steps and the wall-clock time of training (SAC next to MAPLE);
* :func:`plot_gecco_curves`: the GECCO-2025 MAPLE Half Cheetah learning curves (Train Max
  and Valid Max, mean ± sd over 10 seeds) with an optional overlay of matpg runs;
* :func:`plot_decision_trace`: which root-to-action path acts along one episode, over the
  torso's x position, with the obstacles marked (``matpg show --trace``).
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator, NullFormatter

from matpg.analysis.stats import mean_sd_curve
from matpg.analysis.tables import (
    CONFIG_ORDER,
    DIFFICULTY_ORDER,
    OBSTACLE_NAMES,
    obstacle_order,
    order_configurations,
    validation_cases,
)

__all__ = [
    "FORMATS",
    "case_label",
    "new_figure",
    "plot_body_size",
    "plot_boxes",
    "plot_decision_trace",
    "plot_final_boxes",
    "plot_gecco_curves",
    "plot_mean_sd_curves",
    "plot_run_curves",
    "plot_sample_efficiency",
    "plot_single_obstacle_curves",
    "plot_transfer_matrix",
    "run_curves_long",
    "save",
]

FORMATS: tuple[str, ...] = ("png", "pdf")
"""Suffixes every figure is written with."""

_COLORS = matplotlib.colormaps["tab10"].colors


# ------------------------------------------------------------------------------ basics


def new_figure(n_panels: int = 1, panel_size: tuple[float, float] = (4.2, 3.2),
               max_cols: int = 3, sharey: bool = False) -> tuple[Figure, list]:
    """A figure with ``n_panels`` axes in a grid of at most ``max_cols`` columns.

    Args:
        n_panels: Number of panels (>= 1).
        panel_size: Width and height of one panel in inches.
        max_cols: Most panels per row.
        sharey: Whether the panels share the y axis.

    Returns:
        ``(figure, axes)``: the axes in reading order; unused grid cells are hidden.
    """
    n_panels = max(1, int(n_panels))
    cols = min(n_panels, max_cols)
    if n_panels == 4 and max_cols >= 2:
        cols = 2  # 2 x 2 rather than 3 + 1
    rows = -(-n_panels // cols)
    fig = Figure(figsize=(panel_size[0] * cols, panel_size[1] * rows), layout="constrained")
    grid = fig.subplots(rows, cols, squeeze=False, sharey=sharey)
    axes = list(grid.ravel())
    for ax in axes[n_panels:]:
        ax.set_visible(False)
    return fig, axes[:n_panels]


def save(fig: Figure, path: str | PathLike) -> list[Path]:
    """Writes a figure as PNG and PDF.

    Args:
        fig: The figure.
        path: Output path without suffix (a ``.png`` or ``.pdf`` suffix is dropped; any
            other dot is part of the name, as in ``curves_v1.2``); parent folders are
            created.

    Returns:
        The written files, PNG first.
    """
    base = Path(path)
    if base.suffix.lower().lstrip(".") in FORMATS:
        base = base.with_suffix("")
    base.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in FORMATS:
        out = base.with_name(base.name + "." + fmt)
        # No creation date: the same data gives the same bytes.
        metadata = {"CreationDate": None} if fmt == "pdf" else {"Software": None}
        fig.savefig(out, dpi=150 if fmt == "png" else None, metadata=metadata)
        written.append(out)
    return written


def _color_map(labels: Sequence[str]) -> dict[str, tuple]:
    """A colour per configuration, fixed for the four paper configurations.

    Tourn. MAPLE, Tourn. MATPG, Lexi. MAPLE, Lexi. MATPG always get the first four tab10
    colours, so a configuration has the same colour in every figure; other labels take the
    following colours in order.
    """
    colors = {c: _COLORS[i] for i, c in enumerate(CONFIG_ORDER)}
    others = [c for c in labels if c not in colors]
    for i, c in enumerate(others):
        colors[c] = _COLORS[(len(CONFIG_ORDER) + i) % len(_COLORS)]
    return {c: colors[c] for c in labels}


def case_label(case: str) -> str:
    """Display name of a validation case (``wall`` -> ``Wall``, ``mixed`` -> ``Mixed``)."""
    if case == "main":
        return "Validation"
    if case == "mixed":
        return "Mixed (all trained obstacles)"
    return case.capitalize()


# ------------------------------------------------------------------------------ curves


def _draw_band(ax, stats: pd.DataFrame, label: str, color, marker: str | None = None,
               linestyle: str = "-") -> None:
    x = stats.index.to_numpy(dtype=np.float64)
    mean = stats["mean"].to_numpy(dtype=np.float64)
    sd = np.nan_to_num(stats["sd"].to_numpy(dtype=np.float64))
    n = int(stats["n"].max()) if len(stats) else 0
    ax.plot(x, mean, color=color, marker=marker, markersize=3, linestyle=linestyle,
            label=f"{label} (n={n})")
    if n > 1:
        ax.fill_between(x, mean - sd, mean + sd, color=color, alpha=0.2, linewidth=0)


def _panel_names(data: pd.DataFrame, panel: str, panel_order) -> list:
    """Panel names: the given order, else the order of first appearance."""
    return list(panel_order) if panel_order is not None else list(dict.fromkeys(data[panel]))


def plot_mean_sd_curves(
    data: pd.DataFrame,
    *,
    x: str = "generation",
    y: str = "value",
    line: str = "configuration",
    unit: str = "run",
    panel: str | None = "panel",
    panel_order: Sequence[str] | None = None,
    xlabel: str = "Generation",
    ylabel: str = "Score",
    title: str | None = None,
) -> Figure:
    """Mean ± sd curves over units (seeds), one line per ``line`` value, one panel per ``panel``.

    Args:
        data: Long table, one row per (unit, x[, panel]) with the value in ``y``. Rows
            with an empty ``y`` are skipped, so validation columns logged every k
            generations draw as curves through the validated points only.
        x: X column.
        y: Value column.
        line: Column naming the curves (configurations).
        unit: Column naming the repetitions averaged (runs / seeds); sd is ddof=1 over
            them, and no band is drawn where a single unit is present.
        panel: Column naming the panels, or None for a single panel.
        panel_order: Panel order (default: first appearance).
        xlabel: X axis label.
        ylabel: Y axis label.
        title: Figure title.

    Returns:
        The figure.
    """
    if panel is None:
        data = data.assign(_panel="")
        panel = "_panel"
    panels = _panel_names(data, panel, panel_order)
    lines = order_configurations(data[line].astype(str))
    colors = _color_map(lines)
    fig, axes = new_figure(len(panels))
    for ax, name in zip(axes, panels, strict=True):
        sub = data[data[panel] == name]
        for lname in lines:
            part = sub[sub[line].astype(str) == lname]
            stats = mean_sd_curve(part, x, y, unit)
            if stats.empty:
                continue
            marker = "o" if len(stats) <= 30 else None
            _draw_band(ax, stats, lname, colors[lname], marker=marker)
        ax.set_title(str(name))
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    _figure_legend(fig, axes)
    if title:
        _suptitle(fig, title)
    return fig


def _suptitle(fig: Figure, title: str) -> None:
    """A figure title wrapped to the figure's width (about 9 characters per inch)."""
    width = max(20, int(fig.get_figwidth() * 9))
    fig.suptitle("\n".join(textwrap.wrap(title, width)))


def _figure_legend(fig: Figure, axes: Sequence) -> None:
    """One legend below the panels, entries gathered from every axis (deduplicated)."""
    entries: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    if entries:
        fig.legend(list(entries.values()), list(entries), loc="outside lower center",
                   ncols=min(len(entries), 4), fontsize="small")


def run_curves_long(runs: pd.DataFrame, include_training: bool = True) -> pd.DataFrame:
    """Long table of the curves in a :func:`matpg.analysis.tables.load_runs` table.

    Args:
        runs: One row per run x generation with ``run``, ``configuration``,
            ``generation``, ``train_max`` and ``valid_<case>`` columns.
        include_training: Whether to add a panel of ``train_max``.

    Returns:
        Columns ``run, configuration, generation, panel, value``.
    """
    parts = []
    keys = ["run", "configuration", "generation"]
    if include_training and "train_max" in runs:
        part = runs[keys].assign(panel="Training (best root)", value=runs["train_max"])
        parts.append(part)
    for case in validation_cases(runs):
        col = pd.to_numeric(runs[f"valid_{case}"], errors="coerce")
        name = "Validation" if case == "main" else f"Validation: {case_label(case)}"
        parts.append(runs[keys].assign(panel=name, value=col))
    if not parts:
        return pd.DataFrame(columns=[*keys, "panel", "value"])
    return pd.concat(parts, ignore_index=True)


def plot_run_curves(runs: pd.DataFrame, title: str | None = None,
                    include_training: bool = True) -> Figure:
    """Training and validation curves of a group of runs (mean ± sd over seeds).

    Args:
        runs: A :func:`matpg.analysis.tables.load_runs` table (ideally one obstacle set).
        title: Figure title.
        include_training: Whether to draw a first panel with ``train_max``.

    Returns:
        The figure: one panel per validation case (plus the training panel), one line per
        configuration.
    """
    long = run_curves_long(runs, include_training)
    return plot_mean_sd_curves(long, ylabel="Score (episode return)", title=title)


# ------------------------------------------------------------------------------- boxes


def plot_boxes(
    data: pd.DataFrame,
    *,
    value: str = "value",
    box: str = "configuration",
    panel: str | None = "panel",
    panel_order: Sequence[str] | None = None,
    ylabel: str = "Score",
    title: str | None = None,
) -> Figure:
    """Box plots of ``value`` per ``box`` value, one panel per ``panel`` value, points overlaid.

    Args:
        data: Long table, one row per observation (e.g. per seed).
        value: Value column (empty values are skipped).
        box: Column naming the boxes.
        panel: Column naming the panels, or None for one panel.
        panel_order: Panel order (default: first appearance).
        ylabel: Y axis label.
        title: Figure title.

    Returns:
        The figure.
    """
    if panel is None:
        data = data.assign(_panel="")
        panel = "_panel"
    data = data.dropna(subset=[value])
    panels = _panel_names(data, panel, panel_order)
    boxes = order_configurations(data[box].astype(str))
    colors = _color_map(boxes)
    fig, axes = new_figure(len(panels), panel_size=(max(3.2, 1.1 * len(boxes) + 1.2), 3.4))
    jitter = np.random.default_rng(0)
    for ax, name in zip(axes, panels, strict=True):
        sub = data[data[panel] == name]
        present = [b for b in boxes if (sub[box].astype(str) == b).any()]
        values = [sub.loc[sub[box].astype(str) == b, value].to_numpy(np.float64)
                  for b in present]
        if present:
            parts = ax.boxplot(values, widths=0.55, patch_artist=True, showfliers=False)
            for patch, b in zip(parts["boxes"], present, strict=True):
                patch.set_facecolor(colors[b])
                patch.set_alpha(0.35)
            for med in parts["medians"]:
                med.set_color("black")
            for i, v in enumerate(values, start=1):
                xs = i + jitter.uniform(-0.12, 0.12, size=v.size)
                ax.scatter(xs, v, s=12, color=colors[present[i - 1]], edgecolor="black",
                           linewidth=0.4, zorder=3)
            ax.set_xticks(range(1, len(present) + 1),
                          [f"{b}\n(n={v.size})" for b, v in zip(present, values, strict=True)],
                          fontsize="small")
        ax.set_title(str(name))
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
    if title:
        _suptitle(fig, title)
    return fig


def plot_final_boxes(finals: pd.DataFrame, cases: Sequence[str] | None = None,
                     title: str | None = None) -> Figure:
    """Box plots of the final validation scores per configuration (the paper's Fig. 8b).

    Args:
        finals: One row per run with ``configuration`` and ``valid_<case>`` columns (the
            final validated generation of each run, :func:`matpg.analysis.run_stats.final_scores`).
        cases: Cases to draw, one panel each (default: every case present).
        title: Figure title.

    Returns:
        The figure.
    """
    cases = list(cases) if cases is not None else validation_cases(finals)
    parts = [finals[["configuration"]].assign(panel=case_label(c),
                                              value=pd.to_numeric(finals[f"valid_{c}"],
                                                                  errors="coerce"))
             for c in cases]
    long = (pd.concat(parts, ignore_index=True) if parts
            else pd.DataFrame(columns=["configuration", "panel", "value"]))
    return plot_boxes(long, ylabel="Final validation score", title=title,
                      panel_order=[case_label(c) for c in cases])


# --------------------------------------------------------------------- reference figures


def plot_body_size(ratios: pd.DataFrame, reference: str = "classic") -> Figure:
    """Fig. 3: mean score of each body variant relative to the classic body.

    Args:
        ratios: :func:`matpg.analysis.stats.body_size_ratios` output (index = variant such as
            ``"foot,big"``, columns ``mean`` and ``ratio``).
        reference: The reference body label (drawn as the dashed line at 1).

    Returns:
        The figure: one bar per variant grouped by body part (big / small), the ratio
        written above each bar, the classic mean in the title.
    """
    fig = Figure(figsize=(7.0, 3.8), layout="constrained")
    ax = fig.subplots()
    variants = [v for v in ratios.index if v != reference]
    parts = list(dict.fromkeys(v.split(",")[0] for v in variants))
    sizes = ["big", "small"]
    width = 0.38
    for j, size in enumerate(sizes):
        xs, ys = [], []
        for i, part in enumerate(parts):
            key = f"{part},{size}"
            if key in ratios.index:
                xs.append(i + (j - 0.5) * width)
                ys.append(float(ratios.loc[key, "ratio"]))
        bars = ax.bar(xs, ys, width=width, color=_COLORS[j], label=f"{size} body part")
        ax.bar_label(bars, fmt="%.2f", fontsize="small", padding=2)
    ax.axhline(1.0, color="black", linestyle="--", linewidth=1,
               label=f"{reference} body (= 1)")
    ax.set_xticks(range(len(parts)), [p.capitalize() for p in parts])
    ax.set_xlabel("Body part changed")
    ax.set_ylabel(f"Mean score / {reference} mean")
    low = min([0.0, *ratios["ratio"].to_numpy(dtype=np.float64)])
    ax.set_ylim(low - 0.1 if low < 0 else 0, max(1.3, float(ratios["ratio"].max()) + 0.15))
    ref_mean = float(ratios.loc[reference, "mean"]) if reference in ratios.index else np.nan
    ax.set_title(f"MAPLE trained on plain Half Cheetah, tested on changed bodies\n"
                 f"({reference} body mean score {ref_mean:.0f})")
    ax.legend(loc="upper center", ncols=3, fontsize="small")
    return fig


def _obstacle_label(key: object, names: Mapping[int, str]) -> str:
    if str(key).lower() == "none":
        return "None (plain)"
    try:
        return names[int(key)]
    except (KeyError, ValueError):
        return str(key)


def plot_transfer_matrix(raw: pd.DataFrame, normalised: pd.DataFrame | None = None,
                         order: Sequence[int] | None = DIFFICULTY_ORDER,
                         names: Mapping[int, str] = OBSTACLE_NAMES) -> Figure:
    """Fig. 6: train-on-one / test-on-all matrix, raw and row min-max normalised.

    Obstacles are named from their environment index (0 Wall, 1 Down, 2 Jump, 3 Stairs,
    4 Maze), not with the published figure's wrong labels (DATA.md section 0).

    Args:
        raw: :func:`matpg.analysis.stats.transfer_matrix` output: index = test obstacle (int),
            columns = training condition (``'0'..'4'``, ``'none'``).
        normalised: The normalised matrix (:func:`matpg.analysis.stats.minmax_normalise_rows`), or
            None for the raw panel only.
        order: Obstacle order on both axes (default: difficulty order Wall, Down, Maze,
            Jump, Stairs, as in the artifact figures), or None for the index order. The
            ``none`` training column goes last (obstacles not in it come after theirs).
        names: Obstacle index -> label (:func:`matpg.analysis.tables.obstacle_names` for a
            run's own obstacles).

    Returns:
        The figure.
    """
    matrices = [("Mean test score", raw, ".0f")]
    if normalised is not None:
        matrices.append(("Row min-max normalised", normalised, ".2f"))
    rows = list(raw.index)
    if order is not None:
        rows = [r for r in order if r in rows] + [r for r in rows if r not in order]
    cols = [c for r in rows for c in raw.columns if str(c) == str(r)]
    cols += [c for c in raw.columns if c not in cols]
    fig = Figure(figsize=(6.2 * len(matrices), 4.8), layout="constrained")
    axes = fig.subplots(1, len(matrices), squeeze=False)[0]
    for ax, (name, mat, fmt) in zip(axes, matrices, strict=True):
        values = mat.loc[rows, cols].to_numpy(dtype=np.float64)
        image = ax.imshow(values, cmap="viridis", aspect="auto")
        fig.colorbar(image, ax=ax, shrink=0.85)
        lo, hi = np.nanmin(values), np.nanmax(values)
        for i in range(values.shape[0]):
            for j in range(values.shape[1]):
                v = values[i, j]
                dark = (v - lo) / (hi - lo) < 0.6 if hi > lo else True
                ax.text(j, i, format(v, fmt), ha="center", va="center", fontsize="small",
                        color="white" if dark else "black")
        ax.set_xticks(range(len(cols)), [_obstacle_label(c, names) for c in cols], rotation=30,
                      ha="right")
        ax.set_yticks(range(len(rows)), [_obstacle_label(r, names) for r in rows])
        ax.set_xlabel("Obstacle trained on")
        ax.set_ylabel("Obstacle tested on")
        ax.set_title(name)
    fig.suptitle("Single-obstacle MAPLE agents: train on one, test on all")
    return fig


def plot_gecco_curves(
    logs: pd.DataFrame,
    overlay: pd.DataFrame | None = None,
    max_generation: int | None = None,
) -> Figure:
    """GECCO-2025 MAPLE Half Cheetah learning curves, optionally against matpg runs.

    Args:
        logs: :func:`matpg.analysis.tables.read_gecco_logs` output: one row per (seed, generation)
            with ``train_max`` and ``valid_max`` (empty on non-validated generations).
        overlay: Optional :func:`matpg.analysis.tables.load_runs` table of matpg runs; their
            ``train_max`` and ``valid_main`` are drawn as mean ± sd over their seeds, one
            curve per configuration.
        max_generation: Right end of the x axis (default: the longest curve), useful to
            zoom onto a short matpg run.

    Returns:
        The figure: panel 1 Train Max, panel 2 Valid Max.
    """
    fig, axes = new_figure(2, panel_size=(5.2, 3.6), sharey=True)
    specs = [("Training: best root (Train Max)", "train_max", "train_max"),
             ("Validation: best root (Valid Max)", "valid_max", "valid_main")]
    for k, (ax, (name, gecco_col, run_col)) in enumerate(zip(axes, specs, strict=True)):
        data = logs if max_generation is None else logs[logs["generation"] <= max_generation]
        stats = mean_sd_curve(data, "generation", gecco_col, "seed")
        _draw_band(ax, stats, "GECCO-2025 MAPLE (C++)", "black",
                   marker="o" if k == 1 and len(stats) <= 60 else None)
        if overlay is not None and run_col in overlay:
            confs = order_configurations(overlay["configuration"].astype(str))
            colors = _color_map(confs)
            for conf, part in overlay.groupby("configuration", sort=True):
                part = part.assign(_y=pd.to_numeric(part[run_col], errors="coerce"))
                if max_generation is not None:
                    part = part[part["generation"] <= max_generation]
                s = mean_sd_curve(part, "generation", "_y", "run")
                if not s.empty:
                    _draw_band(ax, s, f"matpg: {conf}", colors[str(conf)],
                               marker="o" if len(s) <= 60 else None)
        ax.set_title(name)
        ax.set_xlabel("Generation")
        ax.set_ylabel("Score (episode return)")
        ax.grid(alpha=0.3)
        if max_generation is not None:
            ax.set_xlim(-0.02 * max_generation, 1.02 * max_generation)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    _figure_legend(fig, axes)
    fig.suptitle("MAPLE on Half Cheetah: mean ± sd over seeds"
                 + (f" (generations 0-{max_generation})" if max_generation is not None else ""))
    return fig


def plot_single_obstacle_curves(logs: dict, difficulty: pd.DataFrame,
                                configuration: str = "Tourn. MAPLE") -> Figure:
    """Fig. 5: validation score of the runs trained on each obstacle, divided by mu_n.

    Args:
        logs: Obstacle -> log with ``run``, ``Gen``, ``ValidationScoreObs{t}``
            (:func:`matpg.analysis.run_stats.single_obstacle_logs`).
        difficulty: :func:`matpg.analysis.run_stats.difficulty_table` (its ``D`` = mu_n, ``auc``,
            ``coefficient``, ``last_generation``).
        configuration: Label of the curves.

    Returns:
        The figure: one panel per obstacle (difficulty order of the table, easiest first),
        mean ± sd over the runs, the AUC and coefficient in the panel title.
    """
    parts, names = [], []
    for t in difficulty.index:
        log = logs[t]
        log = log[log["Gen"] <= difficulty.loc[t, "last_generation"]]
        name = (f"{difficulty.loc[t, 'name']}: AUC {difficulty.loc[t, 'auc']:.1f}, "
                f"coef. {difficulty.loc[t, 'coefficient']:.2f}")
        names.append(name)
        parts.append(pd.DataFrame({"run": log["run"], "generation": log["Gen"],
                                   "configuration": configuration, "panel": name,
                                   "value": log[f"ValidationScoreObs{t}"]
                                   / difficulty.loc[t, "D"]}))
    data = (pd.concat(parts, ignore_index=True) if parts
            else pd.DataFrame(columns=["run", "generation", "configuration", "panel", "value"]))
    return plot_mean_sd_curves(data, panel_order=names,
                               ylabel="Validation score / final mean",
                               title="Single-obstacle training: validation score normalised "
                                     "by its final mean (difficulty AUC)")


def plot_sample_efficiency(table: pd.DataFrame) -> Figure:
    """Fig. 7: normalised validation score against environment steps and wall-clock time.

    Args:
        table: :func:`matpg.analysis.run_stats.sample_efficiency` output.

    Returns:
        The figure: per obstacle, a panel over training environment steps and one over
        wall-clock hours (both log scale), one line per configuration, mean ± sd.
    """
    obstacles = obstacle_order(table["obstacle"])
    fig, axes = new_figure(2 * max(len(obstacles), 1), panel_size=(4.6, 3.4), max_cols=2)
    confs = order_configurations(table["configuration"].astype(str))
    colors = _color_map(confs)
    for i, t in enumerate(obstacles):
        for ax, x, xlabel in ((axes[2 * i], "env_steps", "Training environment steps"),
                              (axes[2 * i + 1], "hours", "Wall-clock hours")):
            for conf in confs:
                part = table[(table["obstacle"] == t) & (table["configuration"] == conf)]
                if part.empty:
                    continue
                xs = part["env_steps"] if x == "env_steps" else part["seconds"] / 3600.0
                stats = pd.DataFrame({"mean": part["mean"].to_numpy(),
                                      "sd": part["sd"].to_numpy(), "n": part["n"].to_numpy()},
                                     index=xs.to_numpy(dtype=np.float64)).sort_index()
                _draw_band(ax, stats, conf, colors[conf], marker="o")
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel(xlabel)
            ax.set_ylabel("Validation score / D")
            ax.set_title(OBSTACLE_NAMES.get(int(t), str(t)))
            ax.grid(alpha=0.3)
    _figure_legend(fig, axes)
    _suptitle(fig, "Validation score normalised by MAPLE's mean final score, against the "
                   "environment steps and the time of training")
    return fig


def plot_decision_trace(trace: pd.DataFrame, centres: pd.DataFrame,
                        title: str | None = None,
                        names: Mapping[int, str] = OBSTACLE_NAMES) -> Figure:
    """The path that acts at each step over the torso's x position, obstacles marked (over
    the step for a task without a torso x, whose ``x`` is NaN: Pendulum-v1, ...).

    Args:
        trace: one row per step with ``x`` and ``path`` (``matpg.interpret.trace.play_episode``).
        centres: ``obstacle, centre`` of each obstacle met
            (``matpg.interpret.trace.obstacle_centres``).
        title: figure title.
        names: obstacle index -> label (the champion's registry for its own obstacles).
    """
    paths = sorted(trace["path"].unique(), key=lambda p: (len(p), p))
    fig, (ax,) = new_figure(1, panel_size=(9.0, 1.6 + 0.35 * len(paths)))
    row = {p: k for k, p in enumerate(paths)}
    colors = _color_map(paths)
    along = "x" if trace["x"].notna().any() else "step"
    for p in paths:
        steps = trace[trace["path"] == p]
        ax.scatter(steps[along], [row[p]] * len(steps), s=9, color=colors[p], label=p)
    for _, c in centres.iterrows():
        ax.axvline(c["centre"], color="0.35", linestyle="--", linewidth=1)
        ax.annotate(_obstacle_label(int(c["obstacle"]), names), (c["centre"], 1.0),
                    xycoords=("data", "axes fraction"), xytext=(3, -12),
                    textcoords="offset points", fontsize="small", color="0.25")
    ax.set_yticks(range(len(paths)), paths)
    ax.set_ylim(-0.6, len(paths) - 0.4 + 0.5)
    ax.set_xlabel("torso x position (m)" if along == "x" else "step")
    ax.set_ylabel("path")
    ax.set_title(title or "Which root-to-action path acts (obstacle centres dashed)",
                 fontsize="medium")
    return fig
