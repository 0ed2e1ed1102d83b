"""Statistics of the EuroGP-2026 tables and figures: the published data and matpg's runs.

Functions take pandas DataFrames (read by :mod:`matpg.results`) and never import the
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
* matpg's runs (a :func:`matpg.results.load_runs` table): :func:`final_scores`,
  :func:`summarise_runs` (mean ± sd over seeds), :func:`final_samples` and
  :func:`welch_against` (T2's test), :func:`original_comparison` (against the original's
  per-generation logs);
* the GECCO-2025 MAPLE logs: :func:`gecco_final_scores`.

Obstacles are keyed by environment index everywhere (0 Wall, 1 Down, 2 Jump, 3 Stairs,
4 Maze), never by the (partly wrong) figure labels; see DATA.md section 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy import stats as sps

from .results import (
    CONFIG_ORDER,
    DIFFICULTY_ORDER,
    GROUP_KEYS,
    OBSTACLE_NAMES,
    RUN_KEYS,
    order_configurations,
    validation_cases,
)

__all__ = [
    "MIXED_TEST",
    "PUBLISHED_DENOMINATORS",
    "T1_ROWS",
    "WelchResult",
    "best_agent_scores",
    "body_size_ratios",
    "cohens_d",
    "cohens_d_from_stats",
    "common_finals",
    "curves_from_log",
    "difficulty_auc",
    "difficulty_auc_from_curves",
    "difficulty_coefficients",
    "difficulty_table",
    "final_samples",
    "final_scores",
    "format_mean_sd",
    "gecco_final_scores",
    "mean_sd",
    "mean_sd_curve",
    "minmax_normalise_rows",
    "mixed_training_table",
    "named_transfer",
    "normalised_scores",
    "original_comparison",
    "sample_efficiency",
    "seed_power",
    "single_obstacle_logs",
    "single_task_denominators",
    "summarise_runs",
    "table1_mixed",
    "table1_population",
    "transfer_matrix",
    "transfer_tables",
    "welch_against",
    "welch_from_stats",
    "welch_table",
    "welch_table_from_stats",
]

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


def named_transfer(matrix: pd.DataFrame) -> pd.DataFrame:
    """A transfer matrix with obstacle names: index ``tested_on``, columns ``trained_on``
    (``None`` for the plain environment).
    """
    m = matrix.rename(index=lambda k: OBSTACLE_NAMES[int(k)],
                      columns=lambda c: "None" if str(c) == "none" else OBSTACLE_NAMES[int(c)])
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
    "naive_tournament_maple": "MAPLE Tourn.",
    "naive_tournament_matpg": "MATPG Tourn.",
    "naive_lexicase_maple": "MAPLE Lexi.",
    "naive_lexicase_matpg": "MATPG Lexi.",
}
"""Configuration folder (dataMultiObstacle.csv's and matpg's re-tests') -> T1 row label, in
T1's row order."""


def table1_mixed(
    df: pd.DataFrame,
    denominators: Mapping[int, float] = PUBLISHED_DENOMINATORS,
    rows: Mapping[str, str] = T1_ROWS,
    obstacles: tuple[int, ...] = DIFFICULTY_ORDER,
) -> pd.DataFrame:
    """T1 second half as a table: :func:`mixed_training_table` with T1's rows and cells.

    Args:
        df: One row per test episode (dataMultiObstacle.csv layout, or matpg's re-tests).
        denominators: Obstacle -> D_k.
        rows: Folder -> row label, in row order; folders without rows are left out.
        obstacles: Columns, in order (the paper's: Wall, Down, Maze, Jump, Stairs).

    Returns:
        Columns ``Algo Sel., folder``, one cell per obstacle named as the obstacle and
        formatted as the paper (``0.24±0.2``, empty without episodes), then
        ``<Obstacle>_mean``, ``<Obstacle>_sd``, ``<Obstacle>_n``.
    """
    table = mixed_training_table(df, denominators)
    out = []
    for folder, label in rows.items():
        if folder not in table.index.get_level_values(0):
            continue
        row: dict[str, object] = {"Algo Sel.": label, "folder": folder}
        cells = {}
        for k in obstacles:
            name = OBSTACLE_NAMES[k]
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


# ------------------------------------------------------------- matpg's runs (load_runs)


def final_scores(df: pd.DataFrame) -> pd.DataFrame:
    """The final validation scores of each run: its last validated generation.

    A run validates every k generations and at its last one, so for a finished run this
    is its last generation; for a run still going, the latest validated one. The last
    generation is taken per case (a case validated at every validation point gives the
    same row for every case).

    Args:
        df: :func:`matpg.results.load_runs` table.

    Returns:
        One row per run: the run keys, ``last_generation`` (last logged generation),
        ``final_generation`` (generation of the scores), ``valid_<case>`` and
        ``valid_sections_<case>`` for every case.
    """
    rows = []
    cases = validation_cases(df)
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
    rank = CONFIG_ORDER.index(conf) if conf in CONFIG_ORDER else len(CONFIG_ORDER)
    return (n, obstacles, rank, conf)


def summarise_runs(df: pd.DataFrame) -> pd.DataFrame:
    """Per configuration and obstacle set: seeds and final validation scores.

    Args:
        df: :func:`matpg.results.load_runs` table.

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
    cases = validation_cases(df)
    rows = []
    for keys, part in finals.groupby(GROUP_KEYS, sort=False):
        row = dict(zip(GROUP_KEYS, keys, strict=True))
        row["n_seeds"] = int(part["seed"].nunique())
        row["seeds"] = ",".join(str(s) for s in sorted(part["seed"].unique()))
        gens = part["final_generation"].dropna()
        row["final_generation"] = int(gens.min()) if len(gens) else np.nan
        row["final_generation_max"] = int(gens.max()) if len(gens) else np.nan
        for case in cases:
            mean, sd, n = mean_sd(part[f"valid_{case}"])
            row[f"valid_{case}_mean"] = mean
            row[f"valid_{case}_sd"] = sd
            # One seed has no sd: the cell shows the mean alone.
            if n > 1:
                row[f"valid_{case}"] = format_mean_sd(mean, sd, 1, 1).replace("±", " ± ")
            else:
                row[f"valid_{case}"] = f"{mean:.1f}" if n else ""
            mean, sd, _ = mean_sd(part[f"valid_sections_{case}"])
            row[f"sections_{case}_mean"] = mean
            row[f"sections_{case}_sd"] = sd
        rows.append(row)
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    order = sorted(range(len(out)), key=lambda i: _group_order(tuple(out.loc[i, GROUP_KEYS])))
    return out.iloc[order].reset_index(drop=True)


def common_finals(finals: pd.DataFrame) -> pd.DataFrame:
    """The :func:`final_scores` rows validated at their obstacle set's latest final generation.

    A study in progress holds runs whose latest validation is earlier (generation 0 of a
    run just started): comparing those with finished runs would compare different
    generations, so the Welch samples leave them out.

    Args:
        finals: :func:`final_scores` table.

    Returns:
        The rows of ``finals`` whose ``final_generation`` is the largest of their
        ``(n_obstacles, obstacles)``.
    """
    if finals.empty:
        return finals
    latest = finals.groupby(["n_obstacles", "obstacles"])["final_generation"].transform("max")
    return finals[finals["final_generation"] == latest]


def final_samples(df: pd.DataFrame, case: str) -> dict[tuple[int, str], dict[str, np.ndarray]]:
    """The samples of the Welch test: final scores of ``case`` over seeds (n >= 1).

    Only runs validated at their obstacle set's latest final generation count
    (:func:`common_finals`), so every sample is taken at the same generation.

    Args:
        df: :func:`matpg.results.load_runs` table.
        case: Validation case.

    Returns:
        ``(n_obstacles, obstacles)`` -> configuration (paper order) -> ``(n_seeds,)``
        float64 final scores (:func:`final_scores`).
    """
    return {key: samples for key, (_, samples) in _final_samples(df, case).items()}


def _final_samples(df: pd.DataFrame, case: str
                   ) -> dict[tuple[int, str], tuple[int, dict[str, np.ndarray]]]:
    """:func:`final_samples` with the generation of each obstacle set's scores."""
    finals = common_finals(final_scores(df))
    col = f"valid_{case}"
    if col not in finals:
        return {}
    out: dict[tuple[int, str], tuple[int, dict[str, np.ndarray]]] = {}
    for (n, obstacles), part in finals.groupby(["n_obstacles", "obstacles"], sort=True):
        samples = {}
        for conf in order_configurations(part["configuration"].astype(str)):
            v = part.loc[part["configuration"] == conf, col].dropna().to_numpy(np.float64)
            if v.size:
                samples[conf] = v
        if samples:
            out[(int(n), str(obstacles))] = (int(part["final_generation"].max()), samples)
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
    (:func:`final_scores`), as in DATA.md 3d, taken at the obstacle set's latest final
    generation (:func:`common_finals`: runs not validated there yet are left out).
    Configurations are compared within one obstacle set only; configurations with fewer
    than 2 seeds are left out. Recipe: :func:`welch_table` (two-sided Welch, Cohen's d
    with the average-variance pooling, Bonferroni ``alpha / n_comparisons``).

    Args:
        df: :func:`matpg.results.load_runs` table.
        reference: Reference configuration label.
        case: Validation case (``mixed``; ``main`` for plain envs).
        alpha: Family-wise significance level.
        n_comparisons: Bonferroni divisor (10 in the paper).

    Returns:
        One row per (obstacle set, other configuration): ``n_obstacles, obstacles,
        reference, other, case, generation`` (of the compared scores) and the columns
        of :func:`welch_table` (``mean_ref, sd_ref, n_ref, mean, sd, n, t, df, p, d,
        alpha_corrected, significant``).

    Raises:
        ValueError: If no obstacle set has the reference with >= 2 seeds and another
            configuration with >= 2 seeds.
    """
    tables = []
    for (n, obstacles), (generation, samples) in _final_samples(df, case).items():
        samples = {k: v for k, v in samples.items() if v.size >= 2}
        if reference not in samples or len(samples) < 2:
            continue
        table = welch_table(samples, reference, alpha=alpha, n_comparisons=n_comparisons)
        table = table.reset_index()
        table.insert(0, "generation", generation)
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
    front = ["n_obstacles", "obstacles", "reference", "other", "case", "generation"]
    return out[front + [c for c in out.columns if c not in front]]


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
        runs: :func:`matpg.results.load_runs` table.
        all_data: the original's ``all_data.csv`` (:func:`matpg.results.read_results_csv`).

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
        for case in validation_cases(part):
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


def seed_power(all_data: pd.DataFrame, generation: int, task_group: str = "twoTasks",
               reference: str = "Lexi.MATPG", n_seeds: tuple[int, ...] = (3, 5),
               draws: int = 4000, alpha: float = 0.05, seed: int = 0) -> pd.DataFrame:
    """How many seeds the original's ordering needs, from its own spread across seeds.

    From the original's per-seed mixed validation scores at ``generation``
    (``all_data.csv``, the ``Naive`` configurations of ``task_group``), draws ``n`` seeds of
    each configuration without replacement, ``draws`` times, and counts how often the
    reference comes out ahead: first of all configurations by the mean, and ahead of each
    other one by a two-sided Welch t-test at ``alpha`` and at Bonferroni's ``alpha / (k - 1)``
    (its mean higher and p below the level).

    Args:
        all_data: the original's ``all_data.csv`` (:func:`matpg.results.read_results_csv`).
        generation: the validated generation (0, 50, 100, ...).
        task_group: ``twoTasks`` (Wall and Down) or ``threeTasks``.
        reference: the configuration (``folder`` column) tested against the others.
        n_seeds: seed counts to draw.
        draws: draws per seed count.
        alpha: the test's level.
        seed: seeds the draws' generator.

    Returns:
        One row per (other configuration, n): ``other, n, first_share, welch_share,
        bonferroni_share``, then ``n = all seeds`` with the test's p on all of them in
        ``p_all``; empty when the generation has no validation.
    """
    rows = all_data[(all_data["taskGroup"] == task_group) & (all_data["Type"] == "Naive")
                    & (all_data["Gen"] == generation)]
    column = "ValidationScoreObs01" if task_group == "twoTasks" else "ValidationScoreObs014"
    rows = rows[rows[column].notna()]
    samples = {f: g.sort_values("seed")[column].to_numpy(float)
               for f, g in rows.groupby("folder")}
    if reference not in samples or len(samples) < 2:
        return pd.DataFrame(columns=["other", "n", "first_share", "welch_share",
                                     "bonferroni_share", "p_all"])
    others = [f for f in samples if f != reference]
    rng = np.random.default_rng(seed)
    out = []
    for n in n_seeds:
        if n > min(len(v) for v in samples.values()):
            continue
        drawn = {f: v[np.argsort(rng.random((draws, len(v))), axis=1)[:, :n]]
                 for f, v in samples.items()}
        means = {f: d.mean(axis=1) for f, d in drawn.items()}
        first = np.all([means[reference] > means[o] for o in others], axis=0)
        for o in others:
            p = sps.ttest_ind(drawn[reference], drawn[o], axis=1, equal_var=False).pvalue
            ahead = means[reference] > means[o]
            out.append({"other": o, "n": n, "first_share": float(first.mean()),
                        "welch_share": float(np.mean(ahead & (p < alpha))),
                        "bonferroni_share": float(np.mean(ahead & (p < alpha / len(others)))),
                        "p_all": np.nan})
    for o in others:
        p = float(sps.ttest_ind(samples[reference], samples[o], equal_var=False).pvalue)
        out.append({"other": o, "n": len(samples[reference]), "first_share": np.nan,
                    "welch_share": np.nan, "bonferroni_share": np.nan, "p_all": p})
    return pd.DataFrame(out)


# ------------------------------------- matpg's studies: single obstacle, T1 first half, SAC


def single_obstacle_logs(runs: pd.DataFrame, configuration: str = "Tourn. MAPLE"
                         ) -> dict[int, pd.DataFrame]:
    """matpg's single-obstacle runs as the published per-generation logs (all_data.csv's
    names), the input of :func:`curves_from_log` and :func:`single_task_denominators`.

    Args:
        runs: :func:`matpg.results.load_runs` table.
        configuration: The runs' configuration (the paper's study: tournament MAPLE).

    Returns:
        Obstacle t -> one row per (run, validated generation) with ``run``, ``seed``,
        ``Gen``, ``ValidationScoreObs{t}`` and ``ValidationSuccessObs{t}``; obstacles without
        such runs are absent.
    """
    sel = runs[(runs["n_obstacles"] == 1) & (runs["configuration"] == configuration)]
    out: dict[int, pd.DataFrame] = {}
    for t in sorted({int(o) for o in sel["obstacles"]}):
        part = sel[sel["obstacles"] == str(t)]
        name = OBSTACLE_NAMES[t].lower()
        if f"valid_{name}" not in part:
            continue
        score = pd.to_numeric(part[f"valid_{name}"], errors="coerce")
        ok = score.notna()
        sections = pd.to_numeric(part.get(f"valid_sections_{name}"), errors="coerce")
        out[t] = pd.DataFrame({
            "run": part.loc[ok, "run"].to_numpy(), "seed": part.loc[ok, "seed"].to_numpy(),
            "Gen": part.loc[ok, "generation"].to_numpy(),
            f"ValidationScoreObs{t}": score[ok].to_numpy(np.float64),
            f"ValidationSuccessObs{t}": np.asarray(sections[ok], dtype=np.float64)})
    return out


def _common_generations(log: pd.DataFrame, unit: str, gen_col: str) -> pd.DataFrame:
    """The rows at the generations every unit logged (unfinished runs cut the others)."""
    gens = None
    for _, part in log.groupby(unit):
        g = set(part[gen_col])
        gens = g if gens is None else gens & g
    return log[log[gen_col].isin(gens or set())]


def difficulty_table(logs: Mapping[int, pd.DataFrame], seed_col: str = "run",
                     gen_col: str = "Gen", ddof: int = 1) -> pd.DataFrame:
    """The difficulty study (Fig. 5, SPEC 6): AUC, coefficient and D_t per obstacle.

    For obstacle t, the curves of ``ValidationScoreObs{t}`` over the runs trained on t
    (the generations every run logged) give ``AUC_t`` (:func:`difficulty_auc_from_curves`;
    with a single run, its curve with no sd),
    the coefficient ``AUC_t / max AUC`` (:func:`difficulty_coefficients`) and D_t, the mean
    final score (:func:`single_task_denominators`, the mu_n of the AUC).

    Args:
        logs: Obstacle -> log (:func:`single_obstacle_logs`, or the published format).
        seed_col: Column naming the repetitions.
        gen_col: Generation column.
        ddof: Delta degrees of freedom of the std over seeds.

    Returns:
        Indexed by obstacle, easiest (largest AUC) first: ``name, n_seeds, n_points,
        last_generation, auc, coefficient, D, final_sd, rank`` (1 = easiest).
    """
    rows = []
    for t, log in logs.items():
        col = f"ValidationScoreObs{t}"
        log = _common_generations(log, seed_col, gen_col)
        if log.empty:
            continue
        curves = curves_from_log(log, col, seed_col, gen_col)
        d = single_task_denominators({t: log}, col, seed_col, gen_col)[int(t)]
        if curves.shape[0] > 1:
            auc = float(difficulty_auc_from_curves(curves, ddof)[0])
        else:  # one seed: no spread, the AUC of its curve alone
            auc = float(difficulty_auc(curves[0], np.zeros(curves.shape[1]))[0])
        rows.append({"obstacle": int(t), "name": OBSTACLE_NAMES.get(int(t), str(t)),
                     "n_seeds": curves.shape[0], "n_points": curves.shape[1],
                     "last_generation": int(log[gen_col].max()),
                     "auc": auc,
                     "D": d,
                     "final_sd": float(curves[:, -1].std(ddof=ddof))
                     if curves.shape[0] > 1 else math.nan})
    columns = ["name", "n_seeds", "n_points", "last_generation", "auc", "coefficient", "D",
               "final_sd", "rank"]
    if not rows:
        return pd.DataFrame(columns=columns).rename_axis("obstacle")
    table = pd.DataFrame(rows).set_index("obstacle").sort_values("auc", ascending=False)
    table["coefficient"] = difficulty_coefficients(table["auc"])
    table["rank"] = np.arange(1, len(table) + 1)
    return table[columns]


def table1_population(
    runs: pd.DataFrame,
    denominators: Mapping[int, float] = PUBLISHED_DENOMINATORS,
    obstacles: tuple[int, ...] = DIFFICULTY_ORDER,
) -> pd.DataFrame:
    """T1 first half: best score by any agent of the population, per trained obstacle.

    DATA.md 3c: per multi-obstacle run, the final ``valid_<obstacle k>`` (the best root's
    validation score on obstacle k; all_data.csv's ``ValidationScoreObs{k}``) divided by
    D_k; mean and sd (ddof=1) over the seeds of each configuration.

    Args:
        runs: :func:`matpg.results.load_runs` table.
        denominators: Obstacle -> D_k.
        obstacles: Columns, in order.

    Returns:
        One row per (obstacle set, configuration) of runs with >= 2 obstacles:
        ``n_obstacles, obstacles, configuration, Algo Sel.`` (T1's label, ``MAPLE
        Tourn.``), ``n_seeds``, a cell per trained obstacle (``0.81±0.1``), then
        ``<Obstacle>_mean``, ``<Obstacle>_sd``, ``<Obstacle>_n``.
    """
    finals = final_scores(runs)
    finals = finals[finals["n_obstacles"] >= 2]
    rows = []
    for (n, obstacle_set), part in finals.groupby(["n_obstacles", "obstacles"], sort=True):
        trained = {int(o) for o in str(obstacle_set).split(",")}
        for conf in order_configurations(part["configuration"].astype(str)):
            sub = part[part["configuration"] == conf]
            row: dict[str, object] = {"n_obstacles": int(n), "obstacles": obstacle_set,
                                      "configuration": conf,
                                      "Algo Sel.": " ".join(reversed(conf.split(" ", 1))),
                                      "n_seeds": int(sub["seed"].nunique())}
            cells = {}
            for k in obstacles:
                name = OBSTACLE_NAMES[k]
                col = f"valid_{name.lower()}"
                if k not in trained or col not in sub or k not in denominators:
                    continue
                values = normalised_scores(sub[col].to_numpy(np.float64), k, denominators)
                mean, sd, m = mean_sd(values)
                row[name] = format_mean_sd(mean, sd) if m > 1 else (f"{mean:.2f}" if m else "")
                cells.update({f"{name}_mean": mean, f"{name}_sd": sd, f"{name}_n": m})
            rows.append({**row, **cells})
    return pd.DataFrame(rows)


def sample_efficiency(
    runs: pd.DataFrame,
    denominators: Mapping[int, float],
    configurations: tuple[str, ...] = ("SAC", "Tourn. MAPLE"),
) -> pd.DataFrame:
    """Fig. 7: validation scores normalised by D_t against environment steps and time.

    For the single-obstacle runs of each configuration: at each validated generation, the
    validation score on the run's obstacle t divided by D_t (MAPLE's mean final score on t),
    the environment steps of training so far (cumulated ``env_steps``: the steps the
    population's roots, or SAC, took; validation episodes are not counted) and the seconds
    so far (``eval_seconds + other_seconds + valid_seconds``). Mean and sd over the runs at
    each generation (ddof=1); steps and seconds are the mean over the runs.

    Args:
        runs: :func:`matpg.results.load_runs` table.
        denominators: Obstacle -> D_t.
        configurations: Configurations compared (absent ones are skipped).

    Returns:
        Columns ``configuration, obstacle, generation, env_steps, seconds, mean, sd, n``.
    """
    rows = []
    sel = runs[(runs["n_obstacles"] == 1) & runs["configuration"].isin(configurations)]
    for run, part in sel.groupby("run", sort=False):
        part = part.sort_values("generation")
        t = int(part["obstacles"].iloc[0])
        if t not in denominators:
            continue
        name = OBSTACLE_NAMES[t].lower()
        steps = pd.to_numeric(part["env_steps"], errors="coerce").fillna(0).cumsum()
        secs = sum(pd.to_numeric(part.get(c), errors="coerce").fillna(0)
                   for c in ("eval_seconds", "other_seconds", "valid_seconds")
                   if c in part).cumsum()
        score = pd.to_numeric(part[f"valid_{name}"], errors="coerce")
        ok = score.notna()
        rows.append(pd.DataFrame({
            "configuration": part["configuration"].iloc[0], "obstacle": t, "run": run,
            "generation": part.loc[ok, "generation"].to_numpy(),
            "env_steps": steps[ok].to_numpy(np.float64),
            "seconds": np.asarray(secs[ok], dtype=np.float64),
            "value": normalised_scores(score[ok].to_numpy(np.float64), t, denominators)}))
    columns = ["configuration", "obstacle", "generation", "env_steps", "seconds", "mean",
               "sd", "n"]
    if not rows:
        return pd.DataFrame(columns=columns)
    long = pd.concat(rows, ignore_index=True)
    g = long.groupby(["configuration", "obstacle", "generation"], sort=True)
    out = pd.DataFrame({"env_steps": g["env_steps"].mean(), "seconds": g["seconds"].mean(),
                        "mean": g["value"].mean(), "sd": g["value"].std(ddof=1),
                        "n": g["value"].size()}).reset_index()
    return out[columns]


# --------------------------------------------------------------------- GECCO MAPLE logs


def gecco_final_scores(logs: pd.DataFrame) -> pd.Series:
    """Final validation score per seed, the GECCO results.ipynb recipe (DATA.md 4.1).

    Rows with any missing value are dropped and the last remaining row's Valid Max is
    taken (the best surviving root, mean of 20 episodes).

    Args:
        logs: :func:`matpg.results.read_gecco_logs` table.

    Returns:
        Series seed -> final Valid Max.
    """
    full = logs.dropna()
    return full.sort_values(["seed", "generation"]).groupby("seed")["valid_max"].last()
