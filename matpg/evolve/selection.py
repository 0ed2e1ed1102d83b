"""Root selection: tournament with elites, and epsilon-lexicase.

Pure NumPy functions over score arrays; they know nothing about graphs, programs or
configuration objects. The algorithm code calls them once per sub-population per
generation (MATPG selects its team roots and its action roots separately) and applies
the returned indices itself.

References:
    Tournament with elites, as in the original MAPLE / MATPG (GEGELATI, ``ratioDeletedRoots``
    0.95, ``sizeTournament`` 3): Vacher et al., "MAPLE: A Multi-Action Program through
    Linear Evolution for Continuous Multi-Action Reinforcement Learning", GECCO 2025.

    Epsilon-lexicase: La Cava, Spector and Danai, "Epsilon-Lexicase Selection for
    Regression", GECCO 2016; as used by Vacher et al., "Multi-Action Tangled Program Graphs
    for Multi-Task RL with Continuous Control", EuroGP 2026 (alpha = 0.1).

Conventions shared by every function here:

* Higher scores are better. ``nan`` counts as ``-inf`` (a root whose program produced
  nan never beats a root with a number).
* Returned indices are ``int64`` positions into the score array.
* All randomness comes from the ``np.random.Generator`` passed in; the same generator
  state gives the same result.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np

__all__ = [
    "TournamentResult",
    "epsilon_lexicase",
    "median_absolute_deviation",
    "n_survivors",
    "parents_for_offspring",
    "tournament",
]


def _check_rng(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, found {type(rng).__name__}")
    return rng


def _clean_scores(scores: np.ndarray, ndim: int) -> np.ndarray:
    """Copies ``scores`` to float64 with nan replaced by -inf, checking its rank."""
    arr = np.array(scores, dtype=np.float64, copy=True)
    if arr.ndim != ndim:
        raise ValueError(f"scores must be {ndim}-D, found shape {arr.shape}")
    arr[np.isnan(arr)] = -np.inf
    return arr


def n_survivors(n_roots: int, fraction: float = 0.05) -> int:
    """Number of roots a selection keeps out of ``n_roots``.

    ``max(1, floor(fraction * n_roots))`` in double arithmetic, capped at ``n_roots`` (0 for
    an empty population), as the original: its tournament keeps
    ``(size_t)(n * ratioSavedRoots)`` elites and its lexicase selects
    ``(size_t)(n * ratioSelectedRoots)`` roots, both truncations of the same product
    (50 of 1000, 24 of 499, 50 of 1001). The floor of one is ours: the original would
    keep no root of a population under 20, which leaves no parent.

    Args:
        n_roots: Population size, >= 0.
        fraction: Fraction kept, in [0, 1].

    Returns:
        The number of survivors, in ``[min(1, n_roots), n_roots]``.

    Raises:
        ValueError: If ``n_roots < 0`` or ``fraction`` is outside [0, 1].
    """
    if n_roots < 0:
        raise ValueError(f"n_roots must be >= 0, found {n_roots}")
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction must be in [0, 1], found {fraction}")
    if n_roots == 0:
        return 0
    k = math.floor(n_roots * fraction)
    return int(min(n_roots, max(1, k)))


class TournamentResult(NamedTuple):
    """Outcome of one tournament selection; every index appears in exactly one field.

    Attributes:
        elites: ``(n_elites,)`` int64, the best roots, best first (ties: lower index first).
            They survive unchanged into the next generation and are parents.
        winners: ``(n_groups,)`` int64, the best root of each tournament group, in group
            order. They are parents but are removed after the population step.
        losers: ``(n_losers,)`` int64, every other root, in ascending index order. They are
            removed.
    """

    elites: np.ndarray
    winners: np.ndarray
    losers: np.ndarray

    @property
    def parents(self) -> np.ndarray:
        """``(n_elites + n_groups,)`` int64: elites then winners, the offspring parent pool."""
        return np.concatenate([self.elites, self.winners])


def tournament(
    scores: np.ndarray,
    elite_fraction: float = 0.05,
    tournament_size: int = 3,
    *,
    rng: np.random.Generator,
) -> TournamentResult:
    """Tournament selection with elites, as in the original MAPLE / MATPG.

    1. The best ``n_survivors(n, elite_fraction)`` roots are elites (stable sort on the
       score, so equal scores rank by lower index).
    2. The remaining roots are shuffled with ``rng.permutation`` and cut into consecutive
       groups of ``tournament_size``; the last group may be smaller and still competes
       (a group of one has a winner and no loser).
    3. Each group's best root is a winner; ties go to the lower index, so the result
       depends on the shuffle only through the grouping. All other group members lose.

    Per the SPEC the next generation is elites + offspring, offspring parents being drawn
    from elites and winners (:func:`parents_for_offspring`); winners are removed after the
    population step.

    Args:
        scores: ``(n,)`` float64 fitness, higher is better; nan counts as -inf.
        elite_fraction: Fraction of roots kept as elites, in [0, 1] (at least one elite
            when ``n >= 1``).
        tournament_size: Group size, >= 1.
        rng: Generator used for the shuffle (one ``permutation`` call).

    Returns:
        A :class:`TournamentResult`; ``elites``, ``winners`` and ``losers`` partition
        ``range(n)``.

    Raises:
        ValueError: If ``scores`` is not 1-D, ``tournament_size < 1`` or
            ``elite_fraction`` is outside [0, 1].
        TypeError: If ``rng`` is not a ``np.random.Generator``.
    """
    _check_rng(rng)
    s = _clean_scores(scores, ndim=1)
    if tournament_size < 1:
        raise ValueError(f"tournament_size must be >= 1, found {tournament_size}")
    n = s.shape[0]
    n_elites = n_survivors(n, elite_fraction)

    # Descending stable order: negate, since argsort(kind="stable") keeps index order on ties.
    ranked = np.argsort(-s, kind="stable").astype(np.int64)
    elites = ranked[:n_elites]
    others = np.sort(ranked[n_elites:])
    if others.size == 0:
        empty = np.empty(0, dtype=np.int64)
        return TournamentResult(elites, empty, empty)

    shuffled = rng.permutation(others).astype(np.int64)
    group = np.arange(shuffled.size) // tournament_size
    # Within each group: best score first, then lower index (lexsort: last key is primary).
    order = np.lexsort((shuffled, -s[shuffled], group))
    sorted_members = shuffled[order]
    is_first = np.ones(sorted_members.size, dtype=bool)
    is_first[1:] = group[order][1:] != group[order][:-1]
    winners = sorted_members[is_first]
    losers = np.sort(sorted_members[~is_first])
    return TournamentResult(elites, winners, losers)


def parents_for_offspring(
    elites: np.ndarray,
    winners: np.ndarray,
    n_offspring: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """Draws offspring parents uniformly, with replacement, from elites and winners.

    The pool is ``concatenate([elites, winners])`` as given (an index listed twice is
    twice as likely); each offspring gets one parent, drawn with ``rng.integers``.

    Args:
        elites: ``(n_elites,)`` int indices.
        winners: ``(n_winners,)`` int indices.
        n_offspring: Number of parents to draw, >= 0.
        rng: Generator used for the draws.

    Returns:
        ``(n_offspring,)`` int64 parent indices.

    Raises:
        ValueError: If ``n_offspring < 0``, or ``n_offspring > 0`` with an empty pool.
        TypeError: If ``rng`` is not a ``np.random.Generator``.
    """
    _check_rng(rng)
    if n_offspring < 0:
        raise ValueError(f"n_offspring must be >= 0, found {n_offspring}")
    pool = np.concatenate(
        [np.asarray(elites, dtype=np.int64).ravel(), np.asarray(winners, dtype=np.int64).ravel()]
    )
    if n_offspring == 0:
        return np.empty(0, dtype=np.int64)
    if pool.size == 0:
        raise ValueError("cannot draw parents: elites and winners are both empty")
    return pool[rng.integers(0, pool.size, size=n_offspring)]


def median_absolute_deviation(x: np.ndarray) -> float:
    """Median absolute deviation ``median(|x - median(x)|)``, without scaling.

    Uses ``np.median``, so an even-sized set averages its two middle values (both for
    the median and for the median of the deviations). Non-finite inputs propagate:
    ``inf - inf`` gives nan, which :func:`epsilon_lexicase` treats as a zero band.

    Args:
        x: ``(m,)`` float64 values, ``m >= 1``.

    Returns:
        The MAD as a float (nan or inf possible with infinite inputs).
    """
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        return float(np.median(np.abs(x - np.median(x))))


def _band_floor(x: np.ndarray, mode: str, alpha: float, epsilon: float) -> float:
    """Lowest score kept on one task by the current candidates ``x`` (no nan in ``x``)."""
    best = float(x.max())
    if mode == "mad":
        with np.errstate(invalid="ignore", over="ignore"):
            margin = alpha * median_absolute_deviation(x)
    else:  # multiplicative: [best * epsilon, best] for best >= 0, mirrored below 0
        with np.errstate(invalid="ignore", over="ignore"):
            margin = (1.0 - epsilon) * abs(best)
    # An undefined or infinite band (inf - inf in the MAD, |inf| * (1 - eps)) would keep
    # nothing or everything; keep exactly the best-scoring candidates instead.
    if not math.isfinite(margin):
        margin = 0.0
    return best - margin


def epsilon_lexicase(
    scores: np.ndarray,
    n_select: int,
    alpha: float = 0.1,
    *,
    rng: np.random.Generator,
    mode: Literal["mad", "multiplicative"] = "mad",
    epsilon: float = 0.9,
) -> np.ndarray:
    """Epsilon-lexicase selection of ``n_select`` distinct roots.

    Each selection, one at a time:

    1. draw a fresh task order with ``rng.permutation(n_tasks)``;
    2. candidates = every root not selected yet;
    3. for each task in that order, while more than one candidate is left, keep the
       candidates whose score on that task is ``>= floor``, where ``floor`` is computed
       from the *current* candidates' scores ``x`` on that task:

       * ``mode="mad"`` (the original code, default): ``floor = max(x) - alpha * MAD(x)``,
         ``MAD(x) = median(|x - median(x)|)`` (:func:`median_absolute_deviation`);
       * ``mode="multiplicative"`` (the EuroGP paper's wording, "scores in
         [max * epsilon, max]"): ``floor = max(x) - (1 - epsilon) * |max(x)|``. For a
         non-negative best this is exactly ``max * epsilon``. For a negative best the
         literal interval ``[max * epsilon, max]`` would be empty (``max * epsilon > max``
         when ``epsilon < 1``) and no root could survive, so we mirror it: the band keeps
         the same relative width ``(1 - epsilon) |max|`` below the best. A best of 0 keeps
         only the roots tied at 0. ``alpha`` is ignored in this mode.

    4. take the single survivor, or one drawn uniformly with ``rng.integers`` among the
       survivors (no draw when one is left).

    Non-finite scores: nan counts as -inf. The best candidate always survives, and a band
    that is not finite (a MAD of nan from ``inf - inf``, or an infinite MAD, or an
    infinite best in multiplicative mode) is replaced by a zero band, which keeps exactly
    the candidates tied with the best. Thus +inf scores beat everything, -inf scores
    never survive next to a finite one, and all-(-inf) candidates all survive the task.

    Cost: at most ``n_select * n_tasks`` medians over <= n values.

    Args:
        scores: ``(n, n_tasks)`` float64 per-task scores (a 1-D array is one task),
            higher is better.
        n_select: Number of roots to select, ``0 <= n_select <= n``.
        alpha: MAD multiplier (0.1 in the paper: "we multiply the epsilon coefficient by
            0.1"), >= 0. ``alpha = 0`` is plain lexicase (exact ties only).
        rng: Generator for the task orders and the final random picks.
        mode: ``"mad"`` or ``"multiplicative"``.
        epsilon: Multiplicative band factor in [0, 1] (only for ``mode="multiplicative"``).

    Returns:
        ``(n_select,)`` int64 distinct root indices, in selection order.

    Raises:
        ValueError: On a bad shape, ``n_select`` outside ``[0, n]``, ``alpha < 0``,
            ``epsilon`` outside [0, 1] or an unknown ``mode``.
        TypeError: If ``rng`` is not a ``np.random.Generator``.
    """
    _check_rng(rng)
    raw = np.asarray(scores)
    if raw.ndim == 1:
        raw = raw[:, None]
    s = _clean_scores(raw, ndim=2)
    n, n_tasks = s.shape
    if not 0 <= n_select <= n:
        raise ValueError(f"n_select must be in [0, {n}], found {n_select}")
    if n_tasks < 1 and n_select > 0:
        raise ValueError("scores must have at least one task column")
    if mode not in ("mad", "multiplicative"):
        raise ValueError(f"mode must be 'mad' or 'multiplicative', found {mode!r}")
    if alpha < 0:
        raise ValueError(f"alpha must be >= 0, found {alpha}")
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must be in [0, 1], found {epsilon}")

    # Column-major copy: each filtering step reads one task's column.
    s_by_task = np.ascontiguousarray(s.T)
    available = np.ones(n, dtype=bool)
    selected = np.empty(n_select, dtype=np.int64)
    for k in range(n_select):
        order = rng.permutation(n_tasks)
        candidates = np.flatnonzero(available)
        for task in order:
            if candidates.size <= 1:
                break
            x = s_by_task[task, candidates]
            candidates = candidates[x >= _band_floor(x, mode, alpha, epsilon)]
        if candidates.size == 1:
            pick = candidates[0]
        else:
            pick = candidates[rng.integers(0, candidates.size)]
        selected[k] = pick
        available[pick] = False
    return selected
