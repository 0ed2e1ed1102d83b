"""Tests for matpg.analysis.stats: hand cases, and the published EuroGP numbers
(reference/DATA.md)."""


import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from matpg.analysis.stats import (
    MIXED_TEST,
    PUBLISHED_DENOMINATORS,
    best_agent_scores,
    body_size_ratios,
    cohens_d,
    curves_from_log,
    difficulty_auc,
    difficulty_auc_from_curves,
    difficulty_coefficients,
    format_mean_sd,
    minmax_normalise_rows,
    mixed_training_table,
    normalised_scores,
    single_task_denominators,
    t1_row_label,
    table1_mixed,
    transfer_matrix,
    welch_from_stats,
    welch_table,
    welch_table_from_stats,
)
from matpg.analysis.tables import OBSTACLE_NAMES, read_results_csv
from tests.helpers import REFERENCE, needs_reference

EUROGP = REFERENCE / "eurogp2026"
needs_reference = needs_reference("eurogp2026/dataMultiObstacle.csv")


@pytest.fixture(scope="module")
def multi():
    return read_results_csv(EUROGP / "dataMultiObstacle.csv")


# ------------------------------------------------------------------------ hand cases


def test_difficulty_auc_hand_case():
    mu = np.array([[1.0, 2.0], [2.0, 2.0], [4.0, 4.0]])
    sigma = np.array([[0.5, 0.0], [1.0, 1.0], [0.0, 2.0]])
    # task 0: (0.5 + 1 + 4) / 4 = 1.375; task 1: (2 + 1 + 2) / 4 = 1.25
    auc = difficulty_auc(mu, sigma)
    assert auc.dtype == np.float64
    np.testing.assert_allclose(auc, [1.375, 1.25])
    np.testing.assert_allclose(difficulty_coefficients(auc), [1.0, 1.25 / 1.375])
    np.testing.assert_allclose(difficulty_auc(mu[:, 0], sigma[:, 0]), [1.375])
    coeffs = difficulty_coefficients({0: 2.0, 4: 1.0})
    assert coeffs[4] == 0.5
    with pytest.raises(ValueError):
        difficulty_auc(mu, sigma[:2])


def test_difficulty_auc_from_curves_and_log():
    # 2 seeds x 3 points, one task: mean (1, 2, 4), ddof=1 std (0, 1.41421, 0)
    curves = np.array([[1.0, 1.0, 4.0], [1.0, 3.0, 4.0]])
    expected = (1.0 + (2.0 - np.sqrt(2.0)) + 4.0) / 4.0
    np.testing.assert_allclose(difficulty_auc_from_curves(curves), [expected])
    log = pd.DataFrame(
        {"seed": [0, 0, 0, 1, 1, 1], "Gen": [0, 50, 99] * 2, "v": curves.ravel()}
    )
    np.testing.assert_array_equal(curves_from_log(log, "v"), curves)
    with pytest.raises(ValueError):
        curves_from_log(log.iloc[:-1], "v")


def test_single_task_denominators_and_normalised_scores():
    log0 = pd.DataFrame({"seed": [0, 0, 1, 1], "Gen": [1999, 0, 0, 1999],
                         "ValidationScoreObs0": [10.0, 1.0, 2.0, 30.0]})
    log4 = pd.DataFrame({"seed": [0, 1], "Gen": [5, 5], "ValidationScoreObs4": [4.0, 8.0]})
    d = single_task_denominators({0: log0, 4: log4})
    assert d == {0: 20.0, 4: 6.0}
    np.testing.assert_allclose(normalised_scores([10.0, 3.0, 40.0], [0, 4, 0], d), [0.5, 0.5, 2.0])
    np.testing.assert_allclose(normalised_scores([12.0], 4, d), [2.0])
    np.testing.assert_allclose(normalised_scores([2.0, 2.0], [0, 1], np.array([1.0, 4.0])),
                               [2.0, 0.5])
    with pytest.raises(KeyError):
        normalised_scores([1.0], [3], d)


def test_minmax_normalise_rows_hand_case():
    raw = pd.DataFrame({"0": [10.0, 2.0], "1": [4.0, 8.0], "none": [2.0, 5.0]}, index=[0, 1])
    norm = minmax_normalise_rows(raw)
    np.testing.assert_allclose(norm.to_numpy(), [[1.0, 0.25, 0.0], [0.0, 1.0, 0.5]])


def test_welch_table_from_samples_matches_scipy_and_stats():
    rng = np.random.default_rng(1234)
    samples = {"ref": rng.normal(10, 2, 10), "a": rng.normal(7, 1, 10), "b": rng.normal(9, 3, 12)}
    table = welch_table(samples, "ref")
    assert list(table.index) == ["a", "b"] and table.attrs["reference"] == "ref"
    for name in ("a", "b"):
        x, y = samples["ref"], samples[name]
        res = welch_from_stats(x.mean(), x.std(ddof=1), x.size, y.mean(), y.std(ddof=1), y.size)
        row = table.loc[name]
        assert row["t"] == pytest.approx(res.t)
        assert row["df"] == pytest.approx(res.df)
        assert row["p"] == pytest.approx(res.p)
        assert row["d"] == pytest.approx(cohens_d(x, y))
        assert row["significant"] == (row["p"] < 0.005)
    # equal n: average-variance pooling == classic pooled sd
    x, y = samples["ref"], samples["a"]
    pooled = np.sqrt(((x.size - 1) * x.var(ddof=1) + (y.size - 1) * y.var(ddof=1)) / 18)
    assert cohens_d(x, y) == pytest.approx((x.mean() - y.mean()) / pooled)
    with pytest.raises(KeyError):
        welch_table(samples, "missing")


def test_welch_table_needs_two_values_per_sample():
    table = welch_table({"ref": [1.0, 2.0], "a": [3.0, 5.0]}, "ref")
    assert table.loc["a", "n"] == 2 and table.loc["a", "n_ref"] == 2
    for samples in ({"ref": [1.0], "a": [3.0, 5.0]}, {"ref": [1.0, 2.0], "a": [3.0]}):
        with pytest.raises(ValueError, match=">= 2 values"):
            welch_table(samples, "ref")


def test_format_mean_sd():
    assert format_mean_sd(0.2391, 0.2312) == "0.24±0.2"
    assert format_mean_sd(0.102, 0.049) == "0.10±0.0"


# ------------------------------------------------ published numbers (reference CSVs)


def test_welch_table_published_t2():
    """DATA.md 3d: Lexi.MATPG vs the three others, from the Fig. 8a means and sds."""
    summary = {
        "Lexi.MATPG": (552.9, 193.8, 10),
        "Tourn.MAPLE": (157.3, 77.4, 10),
        "Tourn.MATPG": (160.9, 125.0, 10),
        "Lexi.MAPLE": (239.3, 55.5, 10),
    }
    table = welch_table_from_stats(summary, "Lexi.MATPG")
    expected = {  # t, df, p, d (DATA.md), published p to 3 decimals, d to 2
        "Tourn.MAPLE": (5.994, 11.8, 0.000067, 2.681, 0.000, 2.68),
        "Tourn.MATPG": (5.375, 15.4, 0.000071, 2.404, 0.000, 2.40),
        "Lexi.MAPLE": (4.920, 10.5, 0.000529, 2.200, 0.001, 2.20),
    }
    for name, (t, df, p, d, p_pub, d_pub) in expected.items():
        row = table.loc[name]
        assert row["t"] == pytest.approx(t, abs=2e-3)
        assert round(row["df"], 1) == df
        assert row["p"] == pytest.approx(p, rel=0.02)
        assert row["d"] == pytest.approx(d, abs=1e-3)
        assert round(row["p"], 3) == p_pub and round(row["d"], 2) == d_pub
        assert row["significant"] and row["alpha_corrected"] == pytest.approx(0.005)


@needs_reference
def test_body_size_fig3():
    ratios = body_size_ratios(read_results_csv(EUROGP / "dataBodyChanged.csv"))
    assert round(ratios.loc["classic", "mean"]) == 3622
    assert ratios.loc["classic", "mean"] == pytest.approx(3621.97, abs=0.01)
    expected = {
        "foot,big": 0.681, "foot,small": 0.754, "shin,big": 0.786, "shin,small": 0.759,
        "thigh,big": 0.944, "thigh,small": 0.718, "torso,big": 0.807, "torso,small": 0.579,
    }
    for body, ratio in expected.items():
        assert ratios.loc[body, "ratio"] == pytest.approx(ratio, abs=1e-3)
        assert round(ratios.loc[body, "ratio"], 2) == round(ratio, 2)
    assert (ratios["n"] == 150).all()


@needs_reference
def test_transfer_matrix_fig6():
    raw = transfer_matrix(read_results_csv(EUROGP / "dataOneObstacle.csv"))
    assert list(raw.columns) == ["0", "1", "2", "3", "4", "none"]
    assert list(raw.index) == [0, 1, 2, 3, 4]
    diagonal = {0: 735.66, 1: 1280.27, 2: 661.79, 3: 467.64, 4: 374.76}
    for t, value in diagonal.items():
        assert raw.loc[t, str(t)] == pytest.approx(value, abs=0.005), OBSTACLE_NAMES[t]
    norm = minmax_normalise_rows(raw)
    for t in diagonal:
        assert norm.loc[t, str(t)] == pytest.approx(1.0)
        assert norm.loc[t].min() == pytest.approx(0.0)
    pd.testing.assert_frame_equal(
        norm, transfer_matrix(read_results_csv(EUROGP / "dataOneObstacle.csv"), normalise=True)
    )


# DATA.md 3c, rows of T1's second half: (mean, sd) per obstacle index.
T1_SECOND_HALF = {
    "naive_tournament_maple": {0: (0.239, 0.231), 1: (0.251, 0.201), 4: (0.122, 0.132),
                               2: (0.128, 0.072), 3: (0.206, 0.229)},
    "naive_tournament_matpg": {0: (0.303, 0.234), 1: (0.155, 0.150), 4: (0.127, 0.159),
                               2: (0.122, 0.065), 3: (0.303, 0.293)},
    "naive_lexicase_maple": {0: (0.125, 0.187), 1: (0.604, 0.239), 4: (0.150, 0.242),
                             2: (0.102, 0.049), 3: (0.101, 0.136)},
    "naive_lexicase_matpg": {0: (0.464, 0.326), 1: (0.905, 0.210), 4: (0.242, 0.290),
                             2: (0.138, 0.091), 3: (0.452, 0.444)},
}
# The published cells (2 decimals for the mean, 1 for the sd), Wall Down Maze Jump Stairs.
T1_PUBLISHED = {
    "naive_tournament_maple": "0.24±0.2 0.25±0.2 0.12±0.1 0.13±0.1 0.21±0.2",
    "naive_tournament_matpg": "0.30±0.2 0.15±0.2 0.13±0.2 0.12±0.1 0.30±0.3",
    "naive_lexicase_maple": "0.12±0.2 0.60±0.2 0.15±0.2 0.10±0.0 0.10±0.1",
    "naive_lexicase_matpg": "0.46±0.3 0.91±0.2 0.24±0.3 0.14±0.1 0.45±0.4",
}


@needs_reference
def test_t1_second_half(multi):
    table = mixed_training_table(multi)
    assert MIXED_TEST not in table.index.get_level_values("obstacle")
    assert (table["n"] == 1000).all()
    for folder, cells in T1_SECOND_HALF.items():
        for k, (mean, sd) in cells.items():
            assert table.loc[(folder, k), "mean"] == pytest.approx(mean, abs=5e-4 + 1e-9)
            assert table.loc[(folder, k), "sd"] == pytest.approx(sd, abs=5e-4 + 1e-9)
        published = " ".join(
            format_mean_sd(*table.loc[(folder, k), ["mean", "sd"]]) for k in (0, 1, 4, 2, 3)
        )
        assert published == T1_PUBLISHED[folder]


@needs_reference
def test_t1_jump_stairs_robust_inside_denominator_intervals(multi):
    # Points just inside the intervals of DATA.md 3b2 (the endpoints are rounding edges).
    for jump, stairs in ((1243.0, 791.5), (1289.0, 799.2)):
        d = dict(PUBLISHED_DENOMINATORS) | {2: jump, 3: stairs}
        table = mixed_training_table(multi, d)
        for folder, cells in T1_PUBLISHED.items():
            got = " ".join(format_mean_sd(*table.loc[(folder, k), ["mean", "sd"]]) for k in (2, 3))
            assert got == " ".join(cells.split()[3:])


@needs_reference
def test_best_matpg_agent_sec7(multi):
    seed, scores = best_agent_scores(multi, "naive_lexicase_matpg")
    assert seed == 1
    expected = {0: 0.739, 1: 0.945, 4: 0.322, 2: 0.161, 3: 0.771}
    for k, value in expected.items():
        assert scores[k] == pytest.approx(value, abs=5e-4 + 1e-9)
    with pytest.raises(KeyError):
        best_agent_scores(multi, "no_such_folder")


def test_seed_power_counts_draws_that_show_the_reference_ahead():
    """Hand-made seeds: a reference far above the other is ahead in every draw; drawing all
    seeds (without replacement, so one possible draw) gives the test on all of them."""
    from scipy import stats as sps

    from matpg.analysis.run_stats import seed_power

    ref = [100.0, 101, 103, 104, 108, 109]
    close = [99.0, 102, 103, 105, 106, 107]
    low = [0.0, 1, 2, 3, 4, 5]
    rows = [{"taskGroup": "twoTasks", "Type": "Naive", "Gen": 50, "folder": f, "seed": i,
             "ValidationScoreObs01": v}
            for f, vals in (("Lexi.MATPG", ref), ("Lexi.MAPLE", close), ("Tourn.MAPLE", low))
            for i, v in enumerate(vals)]
    rows.append({"taskGroup": "twoTasks", "Type": "Naive", "Gen": 0, "folder": "Tourn.MAPLE",
                 "seed": 0, "ValidationScoreObs01": 1e6})  # another generation: ignored
    table = seed_power(pd.DataFrame(rows), 50, n_seeds=(3, 6), draws=500)
    low3 = table[(table.other == "Tourn.MAPLE") & (table.n == 3)].iloc[0]
    assert low3.welch_share == low3.bonferroni_share == 1.0
    close3 = table[(table.other == "Lexi.MAPLE") & (table.n == 3)].iloc[0]
    assert 0.0 < close3.first_share < 1.0 and close3.welch_share < 0.2
    p_all = sps.ttest_ind(ref, close, equal_var=False).pvalue
    close6 = table[(table.other == "Lexi.MAPLE") & (table.n == 6) & table.p_all.isna()].iloc[0]
    assert close6.first_share == float(np.mean(ref) > max(np.mean(close), np.mean(low)))
    assert close6.welch_share == float(p_all < 0.05)
    everything = table[table.p_all.notna()].set_index("other")
    assert everything.loc["Lexi.MAPLE", "p_all"] == pytest.approx(p_all, rel=1e-12)


def test_minmax_normalise_rows_divides_by_the_diagonal_not_the_row_max():
    # An agent trained on obstacle 1 does better on obstacle 0 than the one trained on 0.
    raw = pd.DataFrame({"0": [6.0], "1": [10.0], "none": [2.0]}, index=[0])
    np.testing.assert_allclose(minmax_normalise_rows(raw).to_numpy(), [[1.0, 2.0, 0.0]])


def test_welch_degrees_of_freedom_with_unequal_sizes():
    # Welch-Satterthwaite by hand: va = 2**2 / 5 = 0.8, vb = 1**2 / 10 = 0.1,
    # df = (va + vb)**2 / (va**2 / 4 + vb**2 / 9) = 0.81 / (0.16 + 0.01 / 9)
    df = 0.81 / (0.16 + 0.01 / 9)
    assert welch_from_stats(3.0, 2.0, 5, 1.0, 1.0, 10).df == pytest.approx(df, rel=1e-12)
    table = welch_table_from_stats({"ref": (3.0, 2.0, 5), "b": (1.0, 1.0, 10)}, "ref")
    assert table.loc["b", "df"] == pytest.approx(df, rel=1e-12)
    # and from samples: the df of scipy's own Welch test
    rng = np.random.default_rng(7)
    a, b = rng.normal(0, 3, 5), rng.normal(1, 1, 14)
    row = welch_table({"a": a, "b": b}, "a").loc["b"]
    assert row["df"] == pytest.approx(sps.ttest_ind(a, b, equal_var=False).df, rel=1e-9)


def test_t1_second_half_keeps_matpgs_variants_apart():
    # Champions of the same algorithm and selection that observe the structure, or select
    # on episode cases, get rows of their own after the paper's four, named as T1's first
    # half names them; a folder of another form is left out.
    episodes = []
    for folder, score in (("naive_lexicase_matpg", 907.3), ("naive_lexicase_matpg_structure",
                                                            453.65),
                          ("naive_lexicase_maple_episodes", 0.0), ("someone_else", 1.0)):
        episodes += [{"folder": folder, "obstacleTest": 0, "score": score}] * 2
    table = table1_mixed(pd.DataFrame(episodes), obstacles=(0,)).set_index("folder")
    assert table["Algo Sel."].to_dict() == {
        "naive_lexicase_matpg": "MATPG Lexi.",
        "naive_lexicase_maple_episodes": "MAPLE Lexi. ep.",
        "naive_lexicase_matpg_structure": "MATPG (structure) Lexi.",
    }
    assert table["Wall_mean"].tolist() == [1.0, 0.0, 0.5]
    assert t1_row_label("naive_tournament_matpg_a_b") is None


def test_seed_power_bonferroni_divides_by_the_comparisons_not_the_configurations():
    """Three configurations: the reference against two others, so Bonferroni's level is
    alpha / 2. All five seeds drawn (one possible draw): the close one's Welch p = 0.0207
    lies between alpha / 3 and alpha / 2, so it is ahead at the corrected level."""
    from matpg.analysis.run_stats import seed_power

    ref = [10.0, 12, 14, 16, 18]
    close = [v - 5.75 for v in ref]
    low = [0.0, 1, 2, 3, 4]
    p = sps.ttest_ind(ref, close, equal_var=False).pvalue
    assert 0.05 / 3 < p < 0.05 / 2
    rows = [{"taskGroup": "twoTasks", "Type": "Naive", "Gen": 50, "folder": f, "seed": i,
             "ValidationScoreObs01": v}
            for f, vals in (("Lexi.MATPG", ref), ("Lexi.MAPLE", close), ("Tourn.MAPLE", low))
            for i, v in enumerate(vals)]
    table = seed_power(pd.DataFrame(rows), 50, n_seeds=(5,), draws=3)
    row = table[(table.other == "Lexi.MAPLE") & table.p_all.isna()].iloc[0]
    assert (row.welch_share, row.bonferroni_share) == (1.0, 1.0)
