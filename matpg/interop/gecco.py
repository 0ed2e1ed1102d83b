"""The GECCO 2025 agents re-evaluated by matpg against their runs' logs
(``matpg gecco-agents``; results/gecco_agents).

Each published agent (``{agents}/{MAPLE,MATPG}/{task}/out_best.{seed}.dot``) is imported
(:func:`matpg.interop.gegelati_champion.import_dot`, with the run's
``exported_params.json``) and played by ``matpg evaluate``'s engine
(:func:`matpg.evaluate.retest.retest`) on the application's 20 validation episodes (hash
seeds ``6416846135168433 + i``). Its run's log (GECCO-2025 ``logs/{algo}/{task}/
out.{seed}.p0.{task}.std``) gives the validation score of the best root at the last
generation: the ``Valid Max`` column (``U_Max`` where the log has utilities) of its last row.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

ALGORITHMS = ("MAPLE", "MATPG")
COLUMNS = ["task", "algorithm", "seed", "matpg_mean_return", "logged_validation_score",
           "ratio", "logged_training_score", "ratio_training", "logged_generation", "episodes",
           "matpg_min_return", "matpg_max_return"]
"""Columns of the table: ``ratio`` = ``matpg_mean_return / logged_validation_score``;
``logged_training_score`` is the log's last ``Train Max``, the training record of the best
root, the root ``out_best`` holds (``keepBestPolicy``; its ``bestPolicyStats`` agree), while
the validation maximum may be another root's."""


def read_log(path: str | Path) -> dict:
    """The last validated generation of a run log: ``{"generation", "valid_max",
    "valid_avg", "train_max"}``, the maximum (and mean) over the surviving roots of their
    validation means and the best training record, utility (``U_``) columns when the log
    has both utility and score.

    Raises:
        ValueError: no row with a validation block.
    """
    lines = Path(path).read_text().splitlines()
    header = lines[1].split()
    utility = "U_Max" in header
    n_fields = len(header)
    last = None
    for line in lines[2:]:
        fields = line.split()
        if len(fields) == n_fields:
            last = fields
    if last is None:
        raise ValueError(f"{path}: no generation with a validation score")
    # The Valid block is the second Min/Avg/Max (U_ then R_ where both are logged).
    if utility:
        avg, top = 11, 12
    else:
        avg, top = 8, 9
    return {"generation": int(last[0]), "valid_avg": float(last[avg]),
            "valid_max": float(last[top]), "train_max": float(last[6])}


def logged_scores(logs: str | Path, tasks: Sequence[str], algorithms=ALGORITHMS,
                  seeds=range(10)) -> pd.DataFrame:
    """``task, algorithm, seed, logged_generation, logged_validation_score`` of every run
    log found under ``logs``: GECCO-2025's ``logs/`` layout (``{algo}/{task}/
    out.N.p0.{task}.std``), or the reference folder's (``{algo}/{task}/out.N.std`` beside the
    agents, as ``matpg reference fetch`` keeps them)."""
    rows = []
    for task in tasks:
        for algo in algorithms:
            for seed in seeds:
                folder = Path(logs) / algo / task
                path = folder / f"out.{seed}.p0.{task}.std"
                if not path.is_file():
                    path = folder / f"out.{seed}.std"
                if path.is_file():
                    r = read_log(path)
                    rows.append({"task": task, "algorithm": algo, "seed": seed,
                                 "logged_generation": r["generation"],
                                 "logged_validation_score": r["valid_max"],
                                 "logged_training_score": r["train_max"]})
    return pd.DataFrame(rows, columns=["task", "algorithm", "seed", "logged_generation",
                                       "logged_validation_score", "logged_training_score"])


def evaluate_agents(agents: str | Path, tasks: Sequence[str], algorithms=ALGORITHMS,
                    seeds=range(10), episodes: int = 20,
                    capsule_inertia: str = "mujoco210") -> pd.DataFrame:
    """One row per episode of every agent found: ``task, algorithm, seed, episode, return,
    steps`` on the application's validation episodes (as ``matpg evaluate CHAMPION --seed
    6416846135168433 --episodes 20`` after ``matpg import``), the bodies' capsules with
    ``capsule_inertia`` (:mod:`obstacles.mujoco210`)."""
    from matpg.envs.gegelati_app import VALIDATION_SEED
    from matpg.evaluate.retest import PLAIN, retest
    from matpg.interop.gegelati_champion import import_dot

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for task in tasks:
            for algo in algorithms:
                folder = Path(agents) / algo / task
                params = folder / "exported_params.json"
                for seed in seeds:
                    dot = folder / f"out_best.{seed}.dot"
                    if not dot.is_file():
                        continue
                    champion = Path(tmp) / f"{algo}_{task}_{seed}.npz"
                    import_dot(dot, task, champion, params if params.is_file() else None, seed,
                               capsule_inertia=capsule_inertia)
                    table = retest([champion], [PLAIN], episodes, VALIDATION_SEED)
                    for e, r in enumerate(table.itertuples()):
                        rows.append({"task": task, "algorithm": algo, "seed": seed,
                                     "episode": e, "return": float(r.score),
                                     "steps": int(r.steps)})
    return pd.DataFrame(rows, columns=["task", "algorithm", "seed", "episode", "return",
                                       "steps"])


def gecco_table(episodes: pd.DataFrame, logged: pd.DataFrame) -> pd.DataFrame:
    """The table (:data:`COLUMNS`): each agent's mean return over its episodes next to its
    run's logged validation score."""
    per = (episodes.groupby(["task", "algorithm", "seed"], sort=False)["return"]
           .agg(matpg_mean_return="mean", matpg_min_return="min", matpg_max_return="max",
                episodes="size").reset_index())
    table = per.merge(logged, on=["task", "algorithm", "seed"], how="left")
    table["ratio"] = table["matpg_mean_return"] / table["logged_validation_score"]
    table["ratio_training"] = table["matpg_mean_return"] / table["logged_training_score"]
    return table[COLUMNS]


def medians(table: pd.DataFrame) -> pd.DataFrame:
    """Median ratio (and agents counted) per task and algorithm."""
    return (table.groupby(["task", "algorithm"], sort=False)
            .agg(median_ratio=("ratio", "median"),
                 median_ratio_training=("ratio_training", "median"),
                 agents=("ratio", "size")).reset_index())


def plot_table(table: pd.DataFrame):
    """matpg's mean return against the logged validation score, one point per agent with
    a logged score, the diagonal dashed; one panel per task."""
    from matplotlib.figure import Figure

    table = table[table["logged_validation_score"].notna()]
    tasks = list(dict.fromkeys(table["task"]))
    cols = min(len(tasks), 3)
    rows = -(-len(tasks) // cols)
    fig = Figure(figsize=(4.2 * cols, 4.0 * rows), layout="constrained")
    axes = list(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax in axes[len(tasks):]:
        ax.set_visible(False)
    axes = axes[:len(tasks)]
    markers = {"MAPLE": "o", "MATPG": "^"}
    for ax, task in zip(axes, tasks, strict=True):
        part = table[table["task"] == task]
        low = float(min(part["logged_validation_score"].min(), part["matpg_mean_return"].min()))
        high = float(max(part["logged_validation_score"].max(),
                         part["matpg_mean_return"].max()))
        pad = 0.05 * (high - low or 1.0)
        ax.plot([low - pad, high + pad], [low - pad, high + pad], "k--", lw=0.8,
                label="matpg = logged")
        for algo, rows in part.groupby("algorithm", sort=False):
            ax.scatter(rows["logged_validation_score"], rows["matpg_mean_return"],
                       marker=markers.get(algo, "s"), label=algo, alpha=0.8)
        ax.set_title(task)
        ax.set_xlabel("logged validation score (last generation)")
        ax.set_ylabel("matpg mean return (20 validation episodes)")
        ax.set_xlim(low - pad, high + pad)
        ax.set_ylim(low - pad, high + pad)
        ax.legend(fontsize=8)
    return fig


def write_report(table: pd.DataFrame, episodes: pd.DataFrame, out: str | Path,
                 command: str) -> list[Path]:
    """``table.csv``, ``episodes.csv``, ``README.md`` (medians, how it was made) and, with
    8 agents with a logged score or more, ``figure.png``/``.pdf`` in ``out``."""
    from matpg.run_folder import atomic_write_bytes

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "table.csv", out / "episodes.csv"]
    atomic_write_bytes(written[0], table.to_csv(index=False, float_format="%.6g").encode())
    atomic_write_bytes(written[1], episodes.to_csv(index=False, float_format="%.17g").encode())
    med = medians(table)
    lines = ["# The GECCO 2025 agents re-evaluated by matpg", "",
             "Each published best agent of the MAPLE paper's runs, imported with `matpg import` "
             "and played on the application's 20 validation episodes (hash seeds "
             "6416846135168433 + i, the same for every root and generation) in the "
             "application's tasks (`matpg.envs.gegelati_app`), against its run's logged "
             "validation score of the best root at the last generation (the `Valid Max`, "
             "`U_Max` where logged, of the log's last row). ratio = matpg mean / logged.", "",
             "The log's training maximum (`Train Max` of the last row) is the training "
             "record of the root the file holds (`out_best` is the best root by training; "
             "the run's `bestPolicyStats` describe the same programs); the validation "
             "maximum may belong to another root. ratio_training = matpg mean / that.", "",
             "| task | algorithm | agents | median ratio | median ratio_training |",
             "|---|---|---|---|---|"]
    lines += [f"| {r.task} | {r.algorithm} | {r.agents} | {r.median_ratio:.3f} | "
              f"{r.median_ratio_training:.3f} |" for r in med.itertuples()]
    lines += ["", "Made with (the agents and the runs' logs: gegelati/GECCO-2025 at bba6c39, "
              "as `matpg reference fetch` keeps them):", "", "```", command, "```", "",
              "`table.csv` has one row per agent, `episodes.csv` one per episode. "
              "`--capsule-inertia mujoco210` (the default) gives the bodies MuJoCo 2.1.0's "
              "capsule masses and inertias, which the runs had; `exact` the current "
              "MuJoCo's. Why the ratios are not 1: docs/gegelati.md (MuJoCo 4 instead of "
              "2.1.0, constants printed with 6 decimals, converted models for hopper and "
              "walker2d)."]
    if table["logged_validation_score"].notna().sum() >= 8:
        from matpg.analysis.plots import save

        written += save(plot_table(table), out / "figure")
        lines += ["", "![matpg vs logged](figure.png)"]
    atomic_write_bytes(out / "README.md", ("\n".join(lines) + "\n").encode())
    written.append(out / "README.md")
    return written


def ratios_summary(table: pd.DataFrame) -> str:
    """One line per task and algorithm: its median ratio."""
    return "\n".join(f"{r.task} {r.algorithm}: median ratio {r.median_ratio:.3f} "
                     f"({r.agents} agents)" for r in medians(table).itertuples())


__all__ = ["ALGORITHMS", "COLUMNS", "evaluate_agents", "gecco_table", "logged_scores",
           "medians", "plot_table", "ratios_summary", "read_log", "write_report"]
