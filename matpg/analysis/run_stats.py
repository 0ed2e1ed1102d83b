"""Statistics of matpg's own runs and studies (tables of
:func:`matpg.analysis.tables.load_runs`), with the recipes of :mod:`matpg.analysis.stats`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pandas as pd
from scipy import stats as sps

from matpg.analysis.stats import (
    PUBLISHED_DENOMINATORS,
    curves_from_log,
    difficulty_auc,
    difficulty_auc_from_curves,
    difficulty_coefficients,
    format_mean_sd,
    mean_sd,
    normalised_scores,
    single_task_denominators,
    t1_label,
    welch_table,
)
from matpg.analysis.tables import (
    CONFIG_ORDER,
    GROUP_KEYS,
    OBSTACLE_NAMES,
    RUN_KEYS,
    obstacle_names,
    obstacle_order,
    order_configurations,
    validation_cases,
)

# ------------------------------------------------------------- matpg's runs (load_runs)


def final_scores(df: pd.DataFrame) -> pd.DataFrame:
    """The final validation scores of each run: its last validated generation.

    A run validates every k generations and at its last one, so for a finished run this
    is its last generation; for a run still going, the latest validated one. The last
    generation is taken per case (a case validated at every validation point gives the
    same row for every case).

    Args:
        df: :func:`matpg.analysis.tables.load_runs` table.

    Returns:
        One row per run: the run keys, ``last_generation`` (last logged generation),
        ``final_generation`` (generation of the scores), ``valid_<case>`` and
        ``valid_sections_<case>`` for every case.
    """
    rows = []
    cases = validation_cases(df)
    for _run, part in df.groupby("run", sort=False):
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
        df: :func:`matpg.analysis.tables.load_runs` table.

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
        df: :func:`matpg.analysis.tables.load_runs` table.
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
        df: :func:`matpg.analysis.tables.load_runs` table.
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
_TASK_SETS = {2: {0, 1}, 3: {0, 1, 4}}  # the original's obstacles of each task group


def original_comparison(runs: pd.DataFrame, all_data: pd.DataFrame) -> pd.DataFrame:
    """matpg's validation scores next to the original's at the same generations.

    For every (configuration, obstacle set, validation generation, case) of ``runs`` that
    the original's per-generation logs (``all_data.csv``, two and three obstacles) also
    hold (the original's obstacle sets: Wall and Down, and Maze with them): the original's
    mean, min and max over its seeds, and matpg's mean over its own seeds. Cases map to the
    original's columns as DATA.md 1.4: obstacle ``k`` to ``ValidationScoreObs<k>`` (best
    agent of the population on that obstacle), ``mixed`` to ``ValidationScoreObs<all
    obstacles>`` (best agent on mixed episodes).

    Args:
        runs: :func:`matpg.analysis.tables.load_runs` table.
        all_data: the original's ``all_data.csv`` (:func:`matpg.analysis.tables.read_results_csv`).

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
        if group and {int(o) for o in str(obstacles).split(",")} != _TASK_SETS[int(n)]:
            group = None  # other obstacles than the original's: nothing to compare with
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
        all_data: the original's ``all_data.csv`` (:func:`matpg.analysis.tables.read_results_csv`).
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
        runs: :func:`matpg.analysis.tables.load_runs` table.
        configuration: The runs' configuration (the paper's study: tournament MAPLE).

    Returns:
        Obstacle t -> one row per (run, validated generation) with ``run``, ``seed``,
        ``Gen``, ``ValidationScoreObs{t}`` and ``ValidationSuccessObs{t}``; obstacles without
        such runs are absent.
    """
    sel = runs[(runs["n_obstacles"] == 1) & (runs["configuration"] == configuration)]
    names = obstacle_names(runs)
    out: dict[int, pd.DataFrame] = {}
    for t in sorted({int(o) for o in sel["obstacles"]}):
        part = sel[sel["obstacles"] == str(t)]
        name = names[t].lower()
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
                     gen_col: str = "Gen", ddof: int = 1,
                     names: Mapping[int, str] | None = None) -> pd.DataFrame:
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
        names: Obstacle -> name (default the built-in ones,
            :func:`matpg.analysis.tables.obstacle_names` for a run's own).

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
        rows.append({"obstacle": int(t), "name": (names or OBSTACLE_NAMES).get(int(t), str(t)),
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
    obstacles: tuple[int, ...] | None = None,
) -> pd.DataFrame:
    """T1 first half: best score by any agent of the population, per trained obstacle.

    DATA.md 3c: per multi-obstacle run, the final ``valid_<obstacle k>`` (the best root's
    validation score on obstacle k; all_data.csv's ``ValidationScoreObs{k}``) divided by
    D_k; mean and sd (ddof=1) over the seeds of each configuration.

    Args:
        runs: :func:`matpg.analysis.tables.load_runs` table.
        denominators: Obstacle -> D_k.
        obstacles: Columns, in order (default: the runs' obstacles,
            :func:`matpg.analysis.tables.obstacle_order`).

    Returns:
        One row per (obstacle set, configuration) of runs with >= 2 obstacles:
        ``n_obstacles, obstacles, configuration, Algo Sel.`` (T1's label, ``MAPLE
        Tourn.``), ``n_seeds``, a cell per trained obstacle (``0.81±0.1``), then
        ``<Obstacle>_mean``, ``<Obstacle>_sd``, ``<Obstacle>_n``.
    """
    finals = final_scores(runs)
    finals = finals[finals["n_obstacles"] >= 2]
    names = obstacle_names(runs)
    if obstacles is None:
        obstacles = tuple(obstacle_order(int(o) for s in finals["obstacles"]
                                         for o in str(s).split(",")))
    rows = []
    for (n, obstacle_set), part in finals.groupby(["n_obstacles", "obstacles"], sort=True):
        trained = {int(o) for o in str(obstacle_set).split(",")}
        for conf in order_configurations(part["configuration"].astype(str)):
            sub = part[part["configuration"] == conf]
            row: dict[str, object] = {"n_obstacles": int(n), "obstacles": obstacle_set,
                                      "configuration": conf,
                                      "Algo Sel.": t1_label(conf),
                                      "n_seeds": int(sub["seed"].nunique())}
            cells = {}
            for k in obstacles:
                name = names[k]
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
        runs: :func:`matpg.analysis.tables.load_runs` table.
        denominators: Obstacle -> D_t.
        configurations: Configurations compared (absent ones are skipped).

    Returns:
        Columns ``configuration, obstacle, generation, env_steps, seconds, mean, sd, n``.
    """
    rows = []
    names = obstacle_names(runs)
    sel = runs[(runs["n_obstacles"] == 1) & runs["configuration"].isin(configurations)]
    for run, part in sel.groupby("run", sort=False):
        part = part.sort_values("generation")
        t = int(part["obstacles"].iloc[0])
        if t not in denominators:
            continue
        name = names[t].lower()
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
        logs: :func:`matpg.analysis.tables.read_gecco_logs` table.

    Returns:
        Series seed -> final Valid Max.
    """
    full = logs.dropna()
    return full.sort_values(["seed", "generation"]).groupby("seed")["valid_max"].last()


def gecco_training_table(logs: pd.DataFrame, runs: pd.DataFrame, max_generation: int
                         ) -> pd.DataFrame:
    """Best training score per generation (0 to ``max_generation``): the original's seeds
    (``Train Max``) next to matpg's runs (``train_max``), per configuration.

    Args:
        logs: :func:`matpg.analysis.tables.read_gecco_logs` table.
        runs: :func:`matpg.analysis.tables.load_runs` table.
        max_generation: Last generation of the table.

    Returns:
        One row per generation: ``original_mean``, ``original_min``, ``original_max``,
        ``original_seeds``, then for each configuration ``<configuration>_mean``, ``_min``,
        ``_max`` and ``_seeds`` (how many of its runs reached that generation), and one column
        per run (``<run>``) with its own value.
    """
    gens = pd.Index(range(max_generation + 1), name="generation")
    by_gen = logs[logs["generation"] <= max_generation].groupby("generation")["train_max"]
    out = pd.DataFrame({"original_mean": by_gen.mean(), "original_min": by_gen.min(),
                        "original_max": by_gen.max(), "original_seeds": by_gen.count()}
                       ).reindex(gens)
    for conf, part in runs.groupby("configuration", sort=True):
        part = part[part["generation"] <= max_generation]
        wide = part.pivot_table(index="generation", columns="run", values="train_max"
                                ).reindex(gens)
        out[f"{conf}_mean"] = wide.mean(axis=1)
        out[f"{conf}_min"] = wide.min(axis=1)
        out[f"{conf}_max"] = wide.max(axis=1)
        out[f"{conf}_seeds"] = wide.count(axis=1)
        for run in wide.columns:
            out[str(run)] = wide[run]
    return out.reset_index()


__all__ = [
    "common_finals",
    "difficulty_table",
    "final_samples",
    "final_scores",
    "gecco_final_scores",
    "gecco_training_table",
    "original_comparison",
    "sample_efficiency",
    "seed_power",
    "single_obstacle_logs",
    "summarise_runs",
    "table1_population",
    "welch_against",
]
