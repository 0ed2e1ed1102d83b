"""Statistics of the EuroGP-2026 tables and figures: the published data and matpg's runs.

Functions take pandas DataFrames (read by :mod:`matpg.analysis.tables`) and never import the
algorithms, so the same recipe serves the authors' CSVs in ``reference/eurogp2026`` and
matpg's own run tables. The recipes follow ``reference/DATA.md`` section 3, which
reproduces the published numbers:

* difficulty AUC and coefficients (Sec. 3a, SPEC 6): :func:`difficulty_auc`,
  :func:`difficulty_coefficients`, :func:`difficulty_auc_from_curves`;
* normalised scores, score / D_t (Sec. 3b2): :func:`normalised_scores`,
  :func:`single_task_denominators`, :data:`PUBLISHED_DENOMINATORS`;
* the train-on-one / test-on-all matrix of Fig. 6 (Sec. 3b1): :func:`transfer_matrix`,
  :func:`minmax_normalise_rows`;
* T1 second half and the Sec. 7 agent (Sec. 3c): :func:`mixed_training_table`,
  :func:`best_agent_scores`, :func:`format_mean_sd`, :func:`mean_sd`;
* learning curves, mean ± sd over seeds per generation: :func:`mean_sd_curve`;
* T2, Welch t-test and Cohen's d (Sec. 3d): :func:`welch_table`,
  :func:`welch_table_from_stats`, :func:`welch_from_stats`, :func:`cohens_d`;
* the body-size figure, Fig. 3 (Sec. 3e): :func:`body_size_ratios`;
* matpg's runs (a :func:`matpg.analysis.tables.load_runs` table): :func:`final_scores`,
  :func:`summarise_runs` (mean ± sd over seeds), :func:`final_samples` and
  :func:`welch_against` (T2's test), :func:`original_comparison` (against the original's
  per-generation logs);
* the GECCO-2025 MAPLE logs: :func:`gecco_final_scores`.

Obstacles are keyed by environment index everywhere (0 Wall, 1 Down, 2 Jump, 3 Stairs,
4 Maze, then a run's own 5, 6, ...), never by the (partly wrong) figure labels; see DATA.md
section 0. Functions that name obstacles take ``names`` (index -> name,
:func:`matpg.analysis.tables.obstacle_names`; default the built-in ones).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy import stats as sps

from matpg.analysis.tables import (
    DIFFICULTY_ORDER,
    OBSTACLE_NAMES,
)
from matpg.variant import Variant

MIXED_TEST = 1234
"""``obstacleTest`` value of the all-obstacle episodes in dataMultiObstacle.csv (01234)."""

PUBLISHED_DENOMINATORS: dict[int, float] = {
    0: 907.30,
    1: 1324.24,
    2: 1265.0,
    3: 795.0,
    4: 562.38,
}
"""D_t behind the published T1 (DATA.md 3b2). Wall, Down and Maze are exact; Jump (interval
1242.7-1289.2) and Stairs (791.2-799.4) are values inside the recovered intervals, and any
value in the interval reproduces T1 at its published rounding."""


# ----------------------------------------------------------------------- difficulty AUC


def difficulty_auc(mu: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Difficulty AUC per task: ``AUC_t = sum_i (mu_i,t - sigma_i,t) / mu_n,t``.

    A plain sum over the validation points (no trapezoid rule, no step width), gen 0
    included, divided by the last point's mean ``mu_n,t`` (DATA.md 3a: this reproduces the
    published 29.7 / 26.0 / 20.6 / 16.3 / 10.4; the trapezoid and dropping gen 0 do not).

    Args:
        mu: ``(n_points, n_tasks)`` float64, mean over seeds of the validation score on
            task t of the runs trained on t, at each validation point. A 1-D array is one
            task.
        sigma: Same shape, the std over seeds (the paper's notebook uses ddof=1).

    Returns:
        ``(n_tasks,)`` float64 AUC values (shape ``(1,)`` for 1-D input).

    Raises:
        ValueError: If the shapes differ or there are no points.
    """
    mu = np.asarray(mu, dtype=np.float64)
    sigma = np.asarray(sigma, dtype=np.float64)
    if mu.ndim == 1:
        mu = mu[:, None]
    if sigma.ndim == 1:
        sigma = sigma[:, None]
    if mu.shape != sigma.shape:
        raise ValueError(f"mu and sigma must have the same shape, found {mu.shape}, {sigma.shape}")
    if mu.ndim != 2 or mu.shape[0] == 0:
        raise ValueError(f"mu must be (n_points, n_tasks) with n_points >= 1, found {mu.shape}")
    return (mu - sigma).sum(axis=0) / mu[-1]


def difficulty_auc_from_curves(curves: np.ndarray, ddof: int = 1) -> np.ndarray:
    """Difficulty AUC from per-seed curves: mean and std over seeds, then :func:`difficulty_auc`.

    Args:
        curves: ``(n_seeds, n_points, n_tasks)`` float64 validation scores (a
            ``(n_seeds, n_points)`` array is one task).
        ddof: Delta degrees of freedom of the std over seeds (1 as in the notebook).

    Returns:
        ``(n_tasks,)`` float64 AUC values.
    """
    curves = np.asarray(curves, dtype=np.float64)
    if curves.ndim == 2:
        curves = curves[:, :, None]
    return difficulty_auc(curves.mean(axis=0), curves.std(axis=0, ddof=ddof))


def difficulty_coefficients(auc: np.ndarray | Mapping | pd.Series) -> np.ndarray | pd.Series:
    """Normalises AUC values by the largest one (the paper's difficulty coefficients).

    Args:
        auc: ``(n_tasks,)`` AUC values, as an array, a Series or a mapping task -> AUC.

    Returns:
        ``auc / max(auc)``: a Series for Series or mapping input, else float64 array.
    """
    if isinstance(auc, Mapping):
        auc = pd.Series(auc, dtype=np.float64)
    if isinstance(auc, pd.Series):
        return auc / auc.max()
    auc = np.asarray(auc, dtype=np.float64)
    return auc / auc.max()


def curves_from_log(
    log: pd.DataFrame, column: str, seed_col: str = "seed", gen_col: str = "Gen"
) -> np.ndarray:
    """Pivots a tidy per-generation log into ``(n_seeds, n_points)`` curves of ``column``.

    Args:
        log: One row per (seed, logged generation).
        column: Value column, e.g. ``"ValidationScoreObs0"``.
        seed_col: Seed column.
        gen_col: Generation column.

    Returns:
        ``(n_seeds, n_points)`` float64, seeds and generations in ascending order.

    Raises:
        ValueError: If some seed misses a generation the others logged.
    """
    wide = log.pivot_table(index=seed_col, columns=gen_col, values=column, aggfunc="mean")
    wide = wide.sort_index().sort_index(axis=1)
    if wide.isna().to_numpy().any():
        raise ValueError(f"{column}: seeds were not logged at the same generations")
    return wide.to_numpy(dtype=np.float64)


# ------------------------------------------------------------------------ normalisation


def single_task_denominators(
    logs: Mapping[int, pd.DataFrame],
    column: str = "ValidationScoreObs{t}",
    seed_col: str = "seed",
    gen_col: str = "Gen",
) -> dict[int, float]:
    """D_t: mean over seeds of the last-generation validation score of single-task runs.

    The SPEC's reading of DATA.md 3b2: D_t = mean over the single-obstacle MAPLE seeds
    trained on t of ``ValidationScoreObs{t}`` at each seed's last logged generation (the
    ``mu_n`` that also normalises Fig. 5).

    Args:
        logs: Task t -> tidy log of the runs trained on t alone.
        column: Value column; ``{t}`` is replaced by the task index.
        seed_col: Seed column.
        gen_col: Generation column.

    Returns:
        Task -> D_t.
    """
    out = {}
    for t, log in logs.items():
        col = column.format(t=t)
        last = log.sort_values(gen_col).groupby(seed_col)[col].last()
        out[int(t)] = float(last.mean())
    return out


def normalised_scores(
    scores: np.ndarray | float,
    tasks: np.ndarray | int,
    denominators: Mapping[int, float] | np.ndarray = PUBLISHED_DENOMINATORS,
) -> np.ndarray:
    """Normalised score ``score / D_t``, D_t = mean single-obstacle MAPLE score on t.

    Args:
        scores: ``(m,)`` float64 scores (or a scalar).
        tasks: ``(m,)`` int task (obstacle) index of each score, or one int for all.
        denominators: Task -> D_t, as a mapping or an array indexed by task.

    Returns:
        ``(m,)`` float64 normalised scores (shape of the broadcast inputs).

    Raises:
        KeyError: If a task has no denominator.
    """
    scores = np.asarray(scores, dtype=np.float64)
    tasks = np.asarray(tasks, dtype=np.int64)
    if isinstance(denominators, Mapping):
        unique = np.unique(tasks)
        missing = [int(t) for t in unique if int(t) not in denominators]
        if missing:
            raise KeyError(f"no denominator for task(s) {missing}; known: {sorted(denominators)}")
        d = np.vectorize(lambda t: float(denominators[int(t)]), otypes=[np.float64])(tasks)
    else:
        d = np.asarray(denominators, dtype=np.float64)[tasks]
    return scores / d


# ----------------------------------------------------------------------- Fig. 6 matrix


def transfer_matrix(
    df: pd.DataFrame,
    train_col: str = "obstacleTrain",
    test_col: str = "obstacleTest",
    score_col: str = "score",
    normalise: bool = False,
) -> pd.DataFrame:
    """Train-on-one / test-on-all matrix of mean scores (Fig. 6).

    Raw cell (test t, train c) = mean score over every row with that pair (5 training
    seeds x 10 episodes in dataOneObstacle.csv). With ``normalise`` the rows are min-max
    normalised as in :func:`minmax_normalise_rows`.

    Args:
        df: One row per test episode (dataOneObstacle.csv layout).
        train_col: Training condition column (``'0'..'4'``, ``'none'``).
        test_col: Test obstacle column.
        score_col: Episode score column.
        normalise: Whether to min-max normalise each row.

    Returns:
        DataFrame indexed by test obstacle, one column per training condition (sorted).
    """
    raw = df.pivot_table(index=test_col, columns=train_col, values=score_col, aggfunc="mean")
    raw = raw.sort_index().sort_index(axis=1)
    return minmax_normalise_rows(raw) if normalise else raw


def _diagonal_column(matrix: pd.DataFrame, row: object) -> object:
    if row in matrix.columns:
        return row
    if str(row) in matrix.columns:
        return str(row)
    raise KeyError(f"no training column for test obstacle {row!r} in {list(matrix.columns)}")


def minmax_normalise_rows(raw: pd.DataFrame) -> pd.DataFrame:
    """Row-wise min-max normalisation of a transfer matrix (Fig. 6, DATA.md 3b1).

    ``(cell - row min) / (diagonal - row min)``, the row min taken over every training
    column (``none`` included) and the diagonal being the agent trained on the row's test
    obstacle; so the diagonal is 1 and the worst column 0. The column of test obstacle t
    is the one labelled ``t`` or ``str(t)``. (A plain ratio cell / diagonal does not
    reproduce the figure.)

    Args:
        raw: Matrix from :func:`transfer_matrix`.

    Returns:
        The normalised matrix, same labels.

    Raises:
        KeyError: If a row has no matching diagonal column.
    """
    out = raw.copy()
    for row in raw.index:
        values = raw.loc[row]
        low = values.min()
        out.loc[row] = (values - low) / (values[_diagonal_column(raw, row)] - low)
    return out


def transfer_tables(df: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Fig. 6's two matrices: raw means (:func:`transfer_matrix`) and row min-max normalised
    (:func:`minmax_normalise_rows`).
    """
    raw = transfer_matrix(df)
    return raw, minmax_normalise_rows(raw)


def named_transfer(matrix: pd.DataFrame, names: Mapping[int, str] = OBSTACLE_NAMES
                   ) -> pd.DataFrame:
    """A transfer matrix with obstacle names: index ``tested_on``, columns ``trained_on``
    (``None`` for the plain environment).
    """
    m = matrix.rename(index=lambda k: names[int(k)],
                      columns=lambda c: "None" if str(c) == "none" else names[int(c)])
    return m.rename_axis(index="tested_on", columns="trained_on")


# ---------------------------------------------------------------------- T1, Sec. 7


def mixed_training_table(
    df: pd.DataFrame,
    denominators: Mapping[int, float] = PUBLISHED_DENOMINATORS,
    group_col: str = "folder",
    test_col: str = "obstacleTest",
    score_col: str = "score",
    ddof: int = 1,
) -> pd.DataFrame:
    """T1 second half: normalised per-obstacle scores of each run's best agent.

    For each configuration and test obstacle k (rows of dataMultiObstacle.csv with
    ``obstacleTest == k``): score / D_k, then the mean and the std over **all** episodes
    (10 training seeds x 100 episodes; the mean equals the mean of per-seed means, the std
    is over episodes, not over seeds: DATA.md 3c). Rows whose test has no denominator (the
    mixed episodes, :data:`MIXED_TEST`) are left out.

    Args:
        df: One row per test episode (dataMultiObstacle.csv layout).
        denominators: Obstacle -> D_k.
        group_col: Configuration column.
        test_col: Test obstacle column.
        score_col: Episode score column.
        ddof: Delta degrees of freedom of the std (1 reproduces the paper).

    Returns:
        DataFrame indexed by (configuration, obstacle) with columns ``mean``, ``sd``, ``n``.
    """
    rows = df[df[test_col].isin(list(denominators))].copy()
    rows["normalised"] = normalised_scores(rows[score_col], rows[test_col], denominators)
    grouped = rows.groupby([group_col, test_col])["normalised"]
    return pd.DataFrame(
        {"mean": grouped.mean(), "sd": grouped.std(ddof=ddof), "n": grouped.size()}
    ).rename_axis([group_col, "obstacle"])


def best_agent_scores(
    df: pd.DataFrame,
    group: str,
    denominators: Mapping[int, float] = PUBLISHED_DENOMINATORS,
    mixed_test: int = MIXED_TEST,
    group_col: str = "folder",
    seed_col: str = "seedTraining",
    test_col: str = "obstacleTest",
    score_col: str = "score",
) -> tuple[int, pd.Series]:
    """The best run of one configuration and its normalised per-obstacle scores (Sec. 7).

    The best run is the training seed with the highest mean score on the mixed episodes
    (``obstacleTest == mixed_test``); its per-obstacle scores are mean score / D_k.
    For ``naive_lexicase_matpg`` this gives seed 1 and 0.74, 0.95, 0.32, 0.16, 0.77.

    Args:
        df: dataMultiObstacle.csv layout.
        group: Configuration, e.g. ``"naive_lexicase_matpg"``.
        denominators: Obstacle -> D_k.
        mixed_test: Test value of the all-obstacle episodes.
        group_col: Configuration column.
        seed_col: Training seed column.
        test_col: Test obstacle column.
        score_col: Episode score column.

    Returns:
        ``(seed, scores)``: the training seed and a Series obstacle -> normalised mean.

    Raises:
        KeyError: If the configuration has no mixed-episode rows.
    """
    rows = df[df[group_col] == group]
    mixed = rows[rows[test_col] == mixed_test]
    if mixed.empty:
        raise KeyError(f"no rows with {group_col} == {group!r} and {test_col} == {mixed_test}")
    seed = int(mixed.groupby(seed_col)[score_col].mean().idxmax())
    agent = rows[(rows[seed_col] == seed) & rows[test_col].isin(list(denominators))]
    means = agent.groupby(test_col)[score_col].mean()
    scores = pd.Series(
        normalised_scores(means.to_numpy(), means.index.to_numpy(), denominators),
        index=means.index.rename("obstacle"),
        name=group,
    )
    return seed, scores


T1_ROWS: dict[str, str] = {
    v.folder: v.t1_label for v in (Variant("maple", "tournament"), Variant("matpg", "tournament"),
                                   Variant("maple", "lexicase"), Variant("matpg", "lexicase"))
}
"""Configuration folder (dataMultiObstacle.csv's and matpg's re-tests') -> T1 row label, in
T1's row order."""


def t1_label(configuration: str) -> str:
    """T1's "Algo Sel." label of a configuration: ``"Tourn. MAPLE"`` -> ``"MAPLE Tourn."``,
    ``"Lexi. MATPG (structure)"`` -> ``"MATPG (structure) Lexi."``, ``"Lexi. ep. MATPG"``
    -> ``"MATPG Lexi. ep."`` (the algorithm, with what it observes, then the selection)."""
    observation = ""
    if configuration.endswith(")") and " (" in configuration:
        configuration, observation = configuration.rsplit(" (", 1)
        observation = f" ({observation}"
    if " " not in configuration:
        return configuration + observation
    selection, algorithm = configuration.rsplit(" ", 1)
    return f"{algorithm}{observation} {selection}"


def t1_row_label(folder: str) -> str | None:
    """T1's row label of a re-test folder name, the paper's four and matpg's variants
    (:func:`matpg.evaluate.retest.champion_identity`): ``naive_lexicase_matpg_structure``
    -> ``"MATPG (structure) Lexi."``, ``naive_lexicase_matpg_episodes`` -> ``"MATPG Lexi.
    ep."``, as the first half names them (:func:`t1_label`); ``None`` for a name of another
    form."""
    variant = Variant.from_folder(folder)
    return None if variant is None else variant.t1_label


def table1_mixed(
    df: pd.DataFrame,
    denominators: Mapping[int, float] = PUBLISHED_DENOMINATORS,
    rows: Mapping[str, str] = T1_ROWS,
    obstacles: tuple[int, ...] = DIFFICULTY_ORDER,
    names: Mapping[int, str] = OBSTACLE_NAMES,
) -> pd.DataFrame:
    """T1 second half as a table: :func:`mixed_training_table` with T1's rows and cells.

    Args:
        df: One row per test episode (dataMultiObstacle.csv layout, or matpg's re-tests).
        denominators: Obstacle -> D_k.
        rows: Folder -> row label, in row order; other folders of ``df`` that
            :func:`t1_row_label` names follow them, folders of other names are left out.
        obstacles: Columns, in order (the paper's: Wall, Down, Maze, Jump, Stairs).
        names: Obstacle -> column name.

    Returns:
        Columns ``Algo Sel., folder``, one cell per obstacle named as the obstacle and
        formatted as the paper (``0.24±0.2``, empty without episodes), then
        ``<Obstacle>_mean``, ``<Obstacle>_sd``, ``<Obstacle>_n``.
    """
    table = mixed_training_table(df, denominators)
    # matpg's variants of the four (another observation, episode cases) follow them.
    found = set(table.index.get_level_values(0))
    extra = {f: t1_row_label(f) for f in sorted(found - set(rows))}
    rows = {**rows, **{f: label for f, label in extra.items() if label is not None}}
    out = []
    for folder, label in rows.items():
        if folder not in found:
            continue
        row: dict[str, object] = {"Algo Sel.": label, "folder": folder}
        cells = {}
        for k in obstacles:
            name = names[k]
            if (folder, k) in table.index:
                mean, sd, n = table.loc[(folder, k), ["mean", "sd", "n"]]
            else:
                mean, sd, n = math.nan, math.nan, 0
            row[name] = format_mean_sd(mean, sd) if n else ""
            cells.update({f"{name}_mean": float(mean), f"{name}_sd": float(sd),
                          f"{name}_n": int(n)})
        out.append({**row, **cells})
    return pd.DataFrame(out)


def format_mean_sd(mean: float, sd: float, mean_decimals: int = 2, sd_decimals: int = 1) -> str:
    """Formats a table cell as the paper does, e.g. ``0.24±0.2`` (T1: 2 and 1 decimals).

    Args:
        mean: Mean.
        sd: Standard deviation.
        mean_decimals: Decimals of the mean.
        sd_decimals: Decimals of the sd.

    Returns:
        The cell text.
    """
    return f"{mean:.{mean_decimals}f}±{sd:.{sd_decimals}f}"


def mean_sd(values) -> tuple[float, float, int]:
    """Mean, sd (ddof=1) and size of a sample, empty values dropped: every mean ± sd cell
    (over seeds or episodes), of matpg's runs and of the published data alike.

    Args:
        values: ``(n,)`` float64 sample (array, Series or list); NaN values are dropped.

    Returns:
        ``(mean, sd, n)``: the mean is NaN for an empty sample, the sd below 2 values.
    """
    v = np.asarray(values, dtype=np.float64)
    v = v[~np.isnan(v)]
    mean = float(v.mean()) if v.size else math.nan
    sd = float(v.std(ddof=1)) if v.size > 1 else math.nan
    return mean, sd, int(v.size)


def mean_sd_curve(data: pd.DataFrame, x: str, y: str, unit: str) -> pd.DataFrame:
    """Mean, sd (ddof=1) and count over units (seeds) of ``y`` at each ``x``: the band of
    every learning curve, of matpg's runs and of the GECCO logs alike.

    Args:
        data: Long table with columns ``x``, ``y`` and ``unit``; rows with an empty ``y``
            are skipped, and a unit's rows at one ``x`` are averaged first.
        x: X column (e.g. ``generation``).
        y: Value column.
        unit: Column naming the repetitions (runs, seeds).

    Returns:
        DataFrame indexed by ``x`` (ascending) with columns ``mean``, ``sd``, ``n``.
    """
    data = data[[x, y, unit]].dropna(subset=[y])
    per_unit = data.groupby([x, unit])[y].mean().reset_index()
    g = per_unit.groupby(x)[y]
    return pd.DataFrame({"mean": g.mean(), "sd": g.std(ddof=1), "n": g.size()}).sort_index()


# -------------------------------------------------------------------- T2: Welch test


class WelchResult(NamedTuple):
    """Welch t-test of a against b, with Cohen's d.

    Attributes:
        t: t statistic, positive when mean_a > mean_b.
        df: Welch-Satterthwaite degrees of freedom.
        p: Two-sided p-value.
        d: Cohen's d, ``(mean_a - mean_b) / sqrt((s_a^2 + s_b^2) / 2)``.
    """

    t: float
    df: float
    p: float
    d: float


def _welch_df(sd_a: float, n_a: int, sd_b: float, n_b: int) -> float:
    va, vb = sd_a**2 / n_a, sd_b**2 / n_b
    denom = va**2 / (n_a - 1) + vb**2 / (n_b - 1)
    return float((va + vb) ** 2 / denom) if denom > 0 else math.nan


def cohens_d_from_stats(mean_a: float, sd_a: float, mean_b: float, sd_b: float) -> float:
    """Cohen's d with the average-variance pooling ``sqrt((s_a^2 + s_b^2) / 2)``.

    This is the pooling of the DATA.md recipe (it reproduces the published 2.68 / 2.40 /
    2.20) and equals the classic pooled sd ``sqrt(((n_a-1)s_a^2 + (n_b-1)s_b^2) /
    (n_a+n_b-2))`` when ``n_a == n_b``, as in the paper (10 seeds each).

    Args:
        mean_a: Mean of sample a.
        sd_a: Std of sample a (ddof=1).
        mean_b: Mean of sample b.
        sd_b: Std of sample b (ddof=1).

    Returns:
        d, positive when a has the larger mean (nan when both sds are 0).
    """
    pooled = math.sqrt((sd_a**2 + sd_b**2) / 2.0)
    return (mean_a - mean_b) / pooled if pooled > 0 else math.nan


def cohens_d(a: np.ndarray, b: np.ndarray) -> float:
    """Cohen's d of two samples, ddof=1 sds, pooling of :func:`cohens_d_from_stats`.

    Args:
        a: ``(n_a,)`` float64 sample.
        b: ``(n_b,)`` float64 sample.

    Returns:
        d, positive when a has the larger mean.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return cohens_d_from_stats(a.mean(), a.std(ddof=1), b.mean(), b.std(ddof=1))


def welch_from_stats(
    mean_a: float, sd_a: float, n_a: int, mean_b: float, sd_b: float, n_b: int
) -> WelchResult:
    """Two-sided Welch t-test and Cohen's d from summary statistics.

    Uses ``scipy.stats.ttest_ind_from_stats(equal_var=False)``; this is what the T2 check
    needs, since the 5-obstacle training logs are not published and only the final means
    and sds (read from Fig. 8a) are known.

    Args:
        mean_a: Mean of sample a (the reference configuration).
        sd_a: Std of a, ddof=1.
        n_a: Size of a, >= 2.
        mean_b: Mean of sample b.
        sd_b: Std of b, ddof=1.
        n_b: Size of b, >= 2.

    Returns:
        A :class:`WelchResult`.

    Raises:
        ValueError: If a sample has fewer than 2 values.
    """
    if n_a < 2 or n_b < 2:
        raise ValueError(f"each sample needs >= 2 values, found n_a={n_a}, n_b={n_b}")
    res = sps.ttest_ind_from_stats(mean_a, sd_a, n_a, mean_b, sd_b, n_b, equal_var=False)
    return WelchResult(
        t=float(res.statistic),
        df=_welch_df(sd_a, n_a, sd_b, n_b),
        p=float(res.pvalue),
        d=cohens_d_from_stats(mean_a, sd_a, mean_b, sd_b),
    )


def _welch_frame(
    rows: list[dict], reference: str, alpha: float, n_comparisons: int
) -> pd.DataFrame:
    table = pd.DataFrame(rows).set_index("other")
    table.attrs["reference"] = reference
    table["alpha_corrected"] = alpha / n_comparisons
    table["significant"] = table["p"] < table["alpha_corrected"]
    return table


def welch_table(
    samples: Mapping[str, np.ndarray],
    reference: str,
    alpha: float = 0.05,
    n_comparisons: int = 10,
) -> pd.DataFrame:
    """T2: Welch t-test of the reference configuration against each other one.

    Two-tailed ``scipy.stats.ttest_ind(ref, other, equal_var=False)``; Welch-Satterthwaite
    df; Cohen's d with ddof=1 sds pooled as ``sqrt((s_a^2 + s_b^2) / 2)`` (see
    :func:`cohens_d_from_stats`); Bonferroni: significant when ``p < alpha /
    n_comparisons`` (0.05 / 10 = 0.005 in the paper, whose Table 2 caption gives
    "Bonferroni correction (N=10)" and whose text ties N to the 10 runs per method,
    although the table shows 3 comparisons; kept as a parameter). The paper's sample: per
    training seed, the last-generation validation score of the best agent on all-obstacle
    episodes (DATA.md 3d).

    Args:
        samples: Configuration -> ``(n,)`` float64 sample (finite values, n >= 2).
        reference: Key of the reference configuration (e.g. Lexi. MATPG).
        alpha: Family-wise significance level.
        n_comparisons: Bonferroni divisor.

    Returns:
        DataFrame indexed by the other configurations (in ``samples`` order) with columns
        ``mean_ref, sd_ref, n_ref, mean, sd, n, t, df, p, d, alpha_corrected,
        significant``; ``attrs["reference"]`` holds the reference name.

    Raises:
        KeyError: If ``reference`` is not in ``samples``.
        ValueError: If a sample has fewer than 2 values.
    """
    if reference not in samples:
        raise KeyError(f"reference {reference!r} not in samples {list(samples)}")
    a = np.asarray(samples[reference], dtype=np.float64).ravel()
    rows = []
    for name, values in samples.items():
        if name == reference:
            continue
        b = np.asarray(values, dtype=np.float64).ravel()
        if a.size < 2 or b.size < 2:
            raise ValueError(
                f"each sample needs >= 2 values ({reference}: {a.size}, {name}: {b.size})"
            )
        res = sps.ttest_ind(a, b, equal_var=False)
        sd_a, sd_b = a.std(ddof=1), b.std(ddof=1)
        rows.append(
            {
                "other": name,
                "mean_ref": a.mean(),
                "sd_ref": sd_a,
                "n_ref": a.size,
                "mean": b.mean(),
                "sd": sd_b,
                "n": b.size,
                "t": float(res.statistic),
                "df": _welch_df(sd_a, a.size, sd_b, b.size),
                "p": float(res.pvalue),
                "d": cohens_d_from_stats(a.mean(), sd_a, b.mean(), sd_b),
            }
        )
    return _welch_frame(rows, reference, alpha, n_comparisons)


def welch_table_from_stats(
    summary: Mapping[str, tuple[float, float, int]],
    reference: str,
    alpha: float = 0.05,
    n_comparisons: int = 10,
) -> pd.DataFrame:
    """:func:`welch_table` from summary statistics ``(mean, sd (ddof=1), n)``.

    Args:
        summary: Configuration -> ``(mean, sd, n)``.
        reference: Key of the reference configuration.
        alpha: Family-wise significance level.
        n_comparisons: Bonferroni divisor.

    Returns:
        The same columns as :func:`welch_table`.

    Raises:
        KeyError: If ``reference`` is not in ``summary``.
    """
    if reference not in summary:
        raise KeyError(f"reference {reference!r} not in summary {list(summary)}")
    mean_a, sd_a, n_a = summary[reference]
    rows = []
    for name, (mean_b, sd_b, n_b) in summary.items():
        if name == reference:
            continue
        res = welch_from_stats(mean_a, sd_a, n_a, mean_b, sd_b, n_b)
        rows.append(
            {
                "other": name,
                "mean_ref": mean_a,
                "sd_ref": sd_a,
                "n_ref": n_a,
                "mean": mean_b,
                "sd": sd_b,
                "n": n_b,
                **res._asdict(),
            }
        )
    return _welch_frame(rows, reference, alpha, n_comparisons)


# ----------------------------------------------------------------------- Fig. 3 body


def body_size_ratios(
    df: pd.DataFrame,
    reference: str = "classic",
    body_col: str = "bodyChanged",
    score_col: str = "score",
) -> pd.DataFrame:
    """Body-size generalisation (Fig. 3): mean score per body variant and ratio to classic.

    Mean over all rows of a variant (5 training seeds x 30 episodes in
    dataBodyChanged.csv), divided by the reference body's mean (3621.97 for classic).

    Args:
        df: dataBodyChanged.csv layout.
        reference: Reference body label.
        body_col: Body variant column (labels like ``"foot,big"``).
        score_col: Episode score column.

    Returns:
        DataFrame indexed by variant (sorted) with columns ``mean``, ``ratio``, ``n``.

    Raises:
        KeyError: If the reference body is absent.
    """
    grouped = df.groupby(body_col)[score_col]
    means = grouped.mean()
    if reference not in means.index:
        raise KeyError(f"reference body {reference!r} not in {list(means.index)}")
    return pd.DataFrame(
        {"mean": means, "ratio": means / means[reference], "n": grouped.size()}
    ).sort_index()


__all__ = [
    "MIXED_TEST",
    "WelchResult",
    "best_agent_scores",
    "body_size_ratios",
    "cohens_d",
    "cohens_d_from_stats",
    "curves_from_log",
    "difficulty_auc",
    "difficulty_auc_from_curves",
    "difficulty_coefficients",
    "format_mean_sd",
    "mean_sd",
    "mean_sd_curve",
    "minmax_normalise_rows",
    "mixed_training_table",
    "named_transfer",
    "normalised_scores",
    "single_task_denominators",
    "table1_mixed",
    "transfer_matrix",
    "transfer_tables",
    "welch_from_stats",
    "welch_table",
    "welch_table_from_stats",
]
