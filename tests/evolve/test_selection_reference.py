"""Tournament and epsilon-lexicase selection against slow pure-Python references written from
their docstrings (the same documented draws: one ``permutation`` per tournament, one per
lexicase pick and an ``integers`` draw among several survivors), on hundreds of random
populations with ties, nan and infinities."""

import math
import statistics

import numpy as np
import pytest

from matpg.evolve.selection import epsilon_lexicase, tournament


def _value(x: float) -> float:
    return -math.inf if math.isnan(x) else x


def reference_tournament(scores, elite_fraction, size, rng):
    s = [_value(float(v)) for v in scores]
    n = len(s)
    n_elites = 0 if n == 0 else min(n, max(1, math.floor(n * elite_fraction)))
    ranked = sorted(range(n), key=lambda i: (-s[i], i))
    elites, others = ranked[:n_elites], sorted(ranked[n_elites:])
    if not others:
        return elites, [], []
    shuffled = [int(i) for i in rng.permutation(np.array(others, dtype=np.int64))]
    winners, losers = [], []
    for start in range(0, len(shuffled), size):
        group = shuffled[start:start + size]
        best = max(group, key=lambda i: (s[i], -i))
        winners.append(best)
        losers += [i for i in group if i != best]
    return elites, winners, sorted(losers)


def _mad(x):
    med = statistics.median(x)
    return statistics.median([abs(v - med) for v in x])


def reference_lexicase(scores, n_select, alpha, rng, mode="mad", epsilon=0.9):
    rows = [[_value(float(v)) for v in row] for row in scores]
    n_tasks = len(rows[0])
    available = list(range(len(rows)))
    out = []
    for _ in range(n_select):
        order = rng.permutation(n_tasks)
        candidates = list(available)
        for task in order:
            if len(candidates) <= 1:
                break
            x = [rows[i][task] for i in candidates]
            best = max(x)
            if mode == "mad":
                with np.errstate(invalid="ignore"):
                    margin = alpha * _mad(x)
            else:
                margin = (1.0 - epsilon) * abs(best)
            if not math.isfinite(margin):
                margin = 0.0
            candidates = [i for i, v in zip(candidates, x, strict=True) if v >= best - margin]
        pick = candidates[0] if len(candidates) == 1 else \
            candidates[int(rng.integers(0, len(candidates)))]
        out.append(pick)
        available.remove(pick)
    return out


def _population(rng, n, n_tasks):
    """Scores with many ties (a few levels), some continuous values and a few non-finite."""
    levels = rng.choice([-3.0, 0.0, 1.0, 2.5, 7.0], size=(n, n_tasks))
    smooth = rng.normal(0.0, 5.0, size=(n, n_tasks))
    s = np.where(rng.random((n, n_tasks)) < 0.5, levels, smooth)
    odd = rng.random((n, n_tasks))
    s[odd < 0.04] = np.nan
    s[(odd >= 0.04) & (odd < 0.06)] = -np.inf
    s[(odd >= 0.06) & (odd < 0.07)] = np.inf
    return s


@pytest.mark.parametrize("case", range(300))
def test_tournament_equals_the_reference(case):
    draw = np.random.default_rng([7, case])
    n = int(draw.integers(1, 60))
    scores = _population(draw, n, 1)[:, 0]
    fraction = float(draw.choice([0.0, 0.05, 0.2, 0.5, 1.0]))
    size = int(draw.integers(1, 6))
    got = tournament(scores, fraction, size, rng=np.random.default_rng(case))
    want = reference_tournament(scores, fraction, size, np.random.default_rng(case))
    assert [list(map(int, a)) for a in got] == [list(a) for a in want]


@pytest.mark.parametrize("case", range(300))
def test_epsilon_lexicase_equals_the_reference(case):
    draw = np.random.default_rng([11, case])
    n, n_tasks = int(draw.integers(1, 40)), int(draw.integers(1, 6))
    scores = _population(draw, n, n_tasks)
    n_select = int(draw.integers(0, n + 1))
    mode = "mad" if case % 3 else "multiplicative"
    alpha = float(draw.choice([0.0, 0.1, 1.0, 3.0]))
    epsilon = float(draw.choice([0.0, 0.5, 0.9, 1.0]))
    got = epsilon_lexicase(scores, n_select, alpha, rng=np.random.default_rng(case), mode=mode,
                           epsilon=epsilon)
    want = reference_lexicase(scores, n_select, alpha, np.random.default_rng(case), mode,
                              epsilon)
    assert list(map(int, got)) == want


@pytest.mark.parametrize("method", ["tournament", "lexicase"])
@pytest.mark.parametrize("seed", range(4))
def test_a_generations_selection_works_on_each_sub_population_as_the_reference(method, seed):
    """``train.select``: team roots first, then action roots, each selected on its own rows
    with one shared generator; the tournament's survivors are its elites, its parents the
    elites and winners, its removed roots the winners and losers; lexicase keeps (and breeds
    from) its picks and removes the rest. ``deleted``: the removed roots that breed no one."""
    from pathlib import Path

    from matpg.config import load_config
    from matpg.core.population import Population, build_params
    from matpg.evolve.train import select
    from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX

    smoke = Path(__file__).resolve().parents[2] / "experiments" / "obstacles" / \
        "smoke_lexi_matpg.yaml"
    cfg = load_config(smoke, {"env.obstacles": [0, 1], "graph.n_roots": 40,
                              "selection.method": method, "selection.survivor_fraction": 0.2})
    pop = Population(*build_params(cfg, 19, 6), n_tasks=2)
    pop.initialise(np.random.default_rng(seed))
    roots = pop.roots()
    scores = _population(np.random.default_rng([5, seed]), len(roots), 2)
    out = select(cfg, pop, roots, scores, np.random.default_rng(seed))

    rng = np.random.default_rng(seed)
    kinds = pop.root_kinds(roots)
    want_survivors, want_removed, want_pools = [], [], {}
    for kind in (TEAM_VERTEX, ACTION_VERTEX):
        sub, s = roots[kinds == kind], scores[kinds == kind]
        assert len(sub) > 0
        if method == "tournament":
            with np.errstate(invalid="ignore"):  # inf - inf in a row: nan, so -inf
                means = s.mean(axis=1)
            elites, winners, losers = reference_tournament(
                means, 0.2, cfg.selection.tournament_size, rng)
            keep, pool, gone = elites, elites + winners, winners + losers
        else:
            k = max(1, math.floor(len(sub) * 0.2))
            keep = pool = reference_lexicase(s, k, cfg.selection.lexicase_alpha, rng)
            gone = sorted(set(range(len(sub))) - set(keep))
        want_survivors += [int(sub[i]) for i in keep]
        want_removed += [int(sub[i]) for i in gone]
        want_pools[kind] = [int(sub[i]) for i in pool]
    assert list(map(int, out.survivors)) == want_survivors
    assert list(map(int, out.removed)) == want_removed
    assert {k: list(map(int, v)) for k, v in out.parent_pool.items()} == want_pools
    parents = {r for pool in want_pools.values() for r in pool}
    assert list(map(int, out.deleted)) == sorted(set(want_removed) - parents)
    assert out.targets == {TEAM_VERTEX: pop.gp.n_team_roots,
                           ACTION_VERTEX: pop.gp.n_action_roots}
