"""Tests for matpg.evolve.selection against hand-computed cases."""

import copy

import numpy as np
import pytest

from matpg.evolve.selection import (
    TournamentResult,
    epsilon_lexicase,
    median_absolute_deviation,
    n_survivors,
    parents_for_offspring,
    tournament,
)

SEEDS = range(200)


def rng_(seed=1234):
    return np.random.default_rng(seed)


# ----------------------------------------------------------------------------- n_survivors


@pytest.mark.parametrize(
    ("n", "fraction", "expected"),
    [(1000, 0.05, 50), (500, 0.05, 25), (1500, 0.05, 75), (499, 0.05, 24), (1001, 0.05, 50),
     (10, 0.05, 1), (30, 0.05, 1), (1, 0.05, 1), (0, 0.05, 0), (7, 1.0, 7), (7, 0.0, 1)],
)
def test_n_survivors(n, fraction, expected):
    assert n_survivors(n, fraction) == expected


def test_n_survivors_is_the_originals_truncation():
    # GEGELATI keeps (size_t)(n * ratioSavedRoots) elites, selects (size_t)(n *
    # ratioSelectedRoots) lexicase parents (issue 8, deviation 6).
    for n in (20, 49, 100, 101, 499, 500, 1000, 1001, 1500, 2000):
        assert n_survivors(n) == max(1, int(n * 0.05))


def test_n_survivors_rejects_bad_input():
    with pytest.raises(ValueError):
        n_survivors(-1)
    with pytest.raises(ValueError):
        n_survivors(10, 1.5)


# ------------------------------------------------------------------------------ tournament


def _check_partition(res: TournamentResult, n: int):
    all_idx = np.concatenate([res.elites, res.winners, res.losers])
    assert sorted(all_idx.tolist()) == list(range(n))
    for arr in res:
        assert arr.dtype == np.int64


def test_tournament_hand_case_elites_and_groups():
    # 20 roots -> 1 elite (index 7), 19 others -> groups 3,3,3,3,3,3,1 -> 7 winners.
    scores = np.arange(20, dtype=np.float64)
    scores[7] = 100.0
    for seed in range(20):
        res = tournament(scores, rng=rng_(seed))
        _check_partition(res, 20)
        assert res.elites.tolist() == [7]
        assert res.winners.size == 7
        assert res.losers.size == 12
        # Reconstruct the groups from the same shuffle and check each winner is its max.
        others = np.array([i for i in range(20) if i != 7])
        shuffled = rng_(seed).permutation(others)
        groups = [shuffled[i : i + 3] for i in range(0, shuffled.size, 3)]
        assert res.winners.tolist() == [int(g[np.argmax(scores[g])]) for g in groups]


def test_tournament_elites_are_top_scores_stable_ties():
    scores = np.array([5.0, 9.0, 9.0, 1.0, 9.0, 2.0, 3.0, 0.0] * 5)  # 40 roots -> 2 elites
    res = tournament(scores, rng=rng_())
    # Ties at 9.0 at indices 1, 2, 4, 9, ...: lowest indices first.
    assert res.elites.tolist() == [1, 2]
    _check_partition(res, 40)


def test_tournament_nan_counts_as_minus_inf():
    scores = np.array([np.nan, 1.0, -np.inf, 0.5])
    res = tournament(scores, elite_fraction=0.25, tournament_size=3, rng=rng_())
    assert res.elites.tolist() == [1]
    # The only group is {0, 2, 3}: 3 wins; nan (0) and -inf (2) tie, both lose.
    assert res.winners.tolist() == [3]
    assert res.losers.tolist() == [0, 2]


def test_tournament_tie_in_group_goes_to_lower_index():
    scores = np.array([10.0, 1.0, 1.0, 1.0])  # elite 0, one group {1, 2, 3} all tied
    for seed in range(10):
        res = tournament(scores, elite_fraction=0.25, rng=rng_(seed))
        assert res.winners.tolist() == [1]
        assert res.losers.tolist() == [2, 3]


def test_tournament_incomplete_last_group_competes():
    scores = np.arange(6, dtype=np.float64)  # 1 elite, 5 others -> groups of 3 and 2
    res = tournament(scores, elite_fraction=0.1, rng=rng_())
    assert res.winners.size == 2 and res.losers.size == 3
    res = tournament(np.arange(5.0), elite_fraction=0.2, tournament_size=3, rng=rng_())
    assert res.winners.size == 2 and res.losers.size == 2  # groups of 3 and 1


def test_tournament_paper_size_and_determinism():
    scores = rng_(0).normal(size=1000)
    a = tournament(scores, rng=rng_(42))
    b = tournament(scores, rng=rng_(42))
    c = tournament(scores, rng=rng_(43))
    _check_partition(a, 1000)
    assert a.elites.size == 50 and a.winners.size == 317 and a.losers.size == 633
    assert np.array_equal(a.elites, np.argsort(-scores)[:50])
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)
    assert not np.array_equal(a.winners, c.winners)
    # 950 non-elites -> 316 groups of 3 and one of 2.
    assert a.parents.size == 367
    assert np.array_equal(a.parents, np.concatenate([a.elites, a.winners]))


def test_tournament_small_populations():
    res = tournament(np.array([3.0]), rng=rng_())
    assert res.elites.tolist() == [0] and res.winners.size == 0 and res.losers.size == 0
    res = tournament(np.array([]), rng=rng_())
    assert all(arr.size == 0 for arr in res)


def test_tournament_bad_input():
    with pytest.raises(ValueError):
        tournament(np.zeros((3, 2)), rng=rng_())
    with pytest.raises(ValueError):
        tournament(np.zeros(3), tournament_size=0, rng=rng_())
    with pytest.raises(TypeError):
        tournament(np.zeros(3), rng=np.random.RandomState(0))


def test_parents_for_offspring():
    elites = np.array([3, 4])
    winners = np.array([10, 11, 12])
    parents = parents_for_offspring(elites, winners, 5000, rng_())
    assert parents.dtype == np.int64 and parents.shape == (5000,)
    values, counts = np.unique(parents, return_counts=True)
    assert values.tolist() == [3, 4, 10, 11, 12]
    assert np.all(np.abs(counts / 5000 - 0.2) < 0.03)  # uniform over the pool
    assert np.array_equal(parents, parents_for_offspring(elites, winners, 5000, rng_()))
    assert parents_for_offspring(elites, winners, 0, rng_()).size == 0
    with pytest.raises(ValueError):
        parents_for_offspring(np.array([], int), np.array([], int), 3, rng_())


# ----------------------------------------------------------------------- epsilon-lexicase


def _outcomes(scores, n_select=1, **kw):
    return {tuple(epsilon_lexicase(scores, n_select, rng=rng_(s), **kw).tolist()) for s in SEEDS}


def test_mad_even_sized_set_averages_middle_values():
    # median(0, 7.5, 8, 10) = 7.75; |dev| = 7.75, 0.25, 0.25, 2.25 -> median 1.25
    assert median_absolute_deviation(np.array([10.0, 8.0, 7.5, 0.0])) == pytest.approx(1.25)
    assert median_absolute_deviation(np.array([1.0, 2.0, 3.0])) == pytest.approx(1.0)
    assert median_absolute_deviation(np.array([4.0])) == 0.0


@pytest.mark.parametrize(
    ("alpha", "kept"),
    [
        (0.1, {0}),  # floor 10 - 0.125
        (1.7, {0, 1}),  # floor 10 - 2.125 = 7.875 (a lower-middle MAD of 1.5 would keep 2)
        (2.0, {0, 1, 2}),  # floor 7.5 exactly: >= keeps index 2
        (8.0, {0, 1, 2, 3}),  # floor 0
    ],
)
def test_lexicase_mad_band(alpha, kept):
    scores = np.array([[10.0], [8.0], [7.5], [0.0]])
    assert _outcomes(scores, alpha=alpha) == {(k,) for k in kept}


def test_lexicase_ties_are_broken_uniformly():
    scores = np.array([[5.0], [5.0], [5.0], [1.0]])
    picks = [epsilon_lexicase(scores, 1, rng=rng_(s))[0] for s in range(600)]
    values, counts = np.unique(picks, return_counts=True)
    assert values.tolist() == [0, 1, 2]
    assert np.all(np.abs(counts / 600 - 1 / 3) < 0.07)


def test_lexicase_mad_recomputed_on_current_candidates():
    # Task 0: (10, 10, 10, 0, 0, 0, 0) -> median 0, MAD 0 -> keeps the tied {0, 1, 2}.
    # Task 1 over those three: (5, 4, 0) -> median 4, MAD median(1, 0, 4) = 1 -> floor 4
    # keeps {0, 1}. (A MAD over all seven roots, (5, 4, 0, 4, 4, 4, 4), would be 0 and keep
    # only 0.) Task 1 first: MAD 0 over all seven -> floor 5 keeps only 0.
    scores = np.array(
        [[10.0, 5.0], [10.0, 4.0], [10.0, 0.0], [0.0, 4.0], [0.0, 4.0], [0.0, 4.0], [0.0, 4.0]]
    )
    after_task0 = set()
    for seed in SEEDS:
        rng = rng_(seed)
        first_task = copy.deepcopy(rng).permutation(2)[0]  # the function's first draw
        pick = int(epsilon_lexicase(scores, 1, alpha=1.0, rng=rng)[0])
        if first_task == 0:
            after_task0.add(pick)
        else:
            assert pick == 0
    assert after_task0 == {0, 1}


def test_lexicase_no_duplicates_and_full_selection_is_permutation():
    scores = rng_(0).normal(size=(40, 3))
    scores[:10] = scores[0]  # some exact duplicates of a row
    for seed in range(10):
        sel = epsilon_lexicase(scores, 40, rng=rng_(seed))
        assert sel.dtype == np.int64
        assert sorted(sel.tolist()) == list(range(40))
        sel = epsilon_lexicase(scores, 7, rng=rng_(seed))
        assert len(set(sel.tolist())) == 7
    # Not any permutation: in a chain where each root beats the next on every task by far
    # more than the band, a full selection lists the roots best first (uniformly random
    # selection would shuffle them).
    rank = rng_(3).permutation(12)
    chain = (2.0 ** -rank)[:, None] * np.array([1.0, 3.0, 2.0])
    for seed in range(10):
        assert np.array_equal(epsilon_lexicase(chain, 12, rng=rng_(seed)), np.argsort(rank))


def test_lexicase_specialists_beat_generalists():
    # Generalists (4 on every task, mean 4) beat specialists on the mean (10, 0, 0 -> 3.3),
    # but the first task of any order keeps only its specialist.
    scores = np.full((10, 3), 4.0)
    scores[0] = [10.0, 0.0, 0.0]
    scores[1] = [0.0, 10.0, 0.0]
    scores[2] = [0.0, 0.0, 10.0]
    picks = [epsilon_lexicase(scores, 1, rng=rng_(s))[0] for s in SEEDS]
    assert set(picks) == {0, 1, 2}
    # With 3 selections the first is always a specialist.
    assert all(epsilon_lexicase(scores, 3, rng=rng_(s))[0] < 3 for s in range(20))


def test_lexicase_non_finite_scores():
    # nan is -inf: with a finite competitor it never survives.
    scores = np.array([[np.nan], [-np.inf], [1.0], [0.5]])
    assert _outcomes(scores, alpha=0.1) == {(2,)}
    # +inf beats everything; MAD of (inf, inf, 1) is nan -> zero band, both infs kept.
    scores = np.array([[np.inf], [np.inf], [1.0]])
    assert _outcomes(scores) == {(0,), (1,)}
    # Median -inf: |x - median| gives inf and nan -> zero band keeps the best only.
    scores = np.array([[-np.inf], [-np.inf], [-np.inf], [3.0], [2.9]])
    assert _outcomes(scores, alpha=100.0) == {(3,)}
    # All -inf on a task: all survive it, the next task decides.
    scores = np.array([[-np.inf, 1.0], [-np.inf, 2.0], [-np.inf, 0.0]])
    assert _outcomes(scores) == {(1,)}
    with np.errstate(all="raise"):  # no floating-point warnings escape
        epsilon_lexicase(np.array([[np.inf, -np.inf], [np.inf, np.nan]]), 2, rng=rng_())


def test_lexicase_multiplicative_mode():
    scores = np.array([[10.0], [9.5], [8.9], [-1.0]])
    assert _outcomes(scores, mode="multiplicative", epsilon=0.9) == {(0,), (1,)}
    # Negative best: mirrored band best - (1 - eps)|best| = -10 - 1 = -11.
    neg = np.array([[-10.0], [-10.5], [-11.0], [-11.5]])
    assert _outcomes(neg, mode="multiplicative", epsilon=0.9) == {(0,), (1,), (2,)}
    # Best 0 keeps only the zeros.
    zero = np.array([[0.0], [0.0], [-0.1]])
    assert _outcomes(zero, mode="multiplicative", epsilon=0.5) == {(0,), (1,)}


def test_lexicase_determinism_and_one_dimensional_input():
    scores = rng_(5).normal(size=(100, 5))
    a = epsilon_lexicase(scores, 10, rng=rng_(9))
    b = epsilon_lexicase(scores, 10, rng=rng_(9))
    assert np.array_equal(a, b)
    one = rng_(6).normal(size=50)
    assert np.array_equal(
        epsilon_lexicase(one, 5, rng=rng_(1)), epsilon_lexicase(one[:, None], 5, rng=rng_(1))
    )
    assert epsilon_lexicase(scores, 0, rng=rng_()).shape == (0,)
    # One task: alpha 0 (plain lexicase) takes the best roots in order; with the default
    # band, each pick scores within 0.1 MAD of the best root not yet selected.
    assert np.array_equal(epsilon_lexicase(one, 5, alpha=0.0, rng=rng_(1)), np.argsort(-one)[:5])
    for seed in range(20):
        left = np.ones(len(one), dtype=bool)
        for k in epsilon_lexicase(one, 10, rng=rng_(seed)):
            x = one[left]
            assert one[k] >= x.max() - 0.1 * np.median(np.abs(x - np.median(x)))
            left[k] = False


def test_lexicase_bad_input():
    s = np.zeros((4, 2))
    with pytest.raises(ValueError):
        epsilon_lexicase(s, 5, rng=rng_())
    with pytest.raises(ValueError):
        epsilon_lexicase(s, 1, rng=rng_(), mode="nope")
    with pytest.raises(ValueError):
        epsilon_lexicase(s, 1, alpha=-1.0, rng=rng_())
    with pytest.raises(ValueError):
        epsilon_lexicase(np.zeros((2, 2, 2)), 1, rng=rng_())
    with pytest.raises(TypeError):
        epsilon_lexicase(s, 1, rng=0)


def test_lexicase_paper_size_selects_distinct_roots():
    # Continuous scores at the paper's size: 1000 roots, 5 tasks, 50 selections.
    scores = rng_(0).normal(1000.0, 300.0, size=(1000, 5))
    sel = epsilon_lexicase(scores, 50, rng=rng_(1))
    assert len(set(sel.tolist())) == 50
    assert np.array_equal(sel, epsilon_lexicase(scores, 50, rng=rng_(1)))
    # Every pick is near the top of some task: the k-th (k < 50) is within a band of a
    # tenth of a MAD (sd 300: about 20) of the best root left on its first task, so among
    # the best 60 there. (A uniformly random root is in some task's best 60 with
    # probability 0.27, all 50 picks with probability 2e-29.)
    rank = (-scores).argsort(axis=0).argsort(axis=0)
    assert rank[sel].min(axis=1).max() < 60
    # A root best on every task, by far, is always selected first.
    planted = scores.copy()
    planted[617] = scores.max(axis=0) + 500.0
    assert {int(epsilon_lexicase(planted, 50, rng=rng_(s))[0]) for s in range(20)} == {617}


def test_lexicase_an_infinite_band_is_a_zero_band():
    # MAD of (inf, inf, -inf, -inf, 0): median 0, deviations (inf, inf, inf, inf, 0), MAD
    # inf; a band of alpha * inf would floor at inf - inf. Only the two +inf roots survive.
    scores = np.array([[np.inf], [np.inf], [-np.inf], [-np.inf], [0.0]])
    assert median_absolute_deviation(scores[:, 0]) == np.inf
    assert _outcomes(scores) == {(0,), (1,)}
    # Multiplicative band of an infinite best: (1 - epsilon) * inf.
    assert _outcomes(np.array([[np.inf], [1.0], [np.inf]]), mode="multiplicative") == {(0,), (2,)}
