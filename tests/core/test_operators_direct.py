"""Direct assertions on the variation operators and the bookkeeping that the pinned
digests (tests/core/test_pinned.py) otherwise guard alone: each states what broke."""

import contextlib
import signal

import numpy as np

from matpg.config import load_config
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams, random_lines
from matpg.evolve.selection import tournament
from matpg.evolve.train import select
from matpg.kernels.constants import (
    ACTION_VERTEX,
    OPERAND_TYPES,
    SOURCE_OBSERVATION,
    SOURCE_REGISTERS,
)
from tests.helpers import ROOT


def _maple(n_roots=20, **kw):
    pop = Population(ProgramParams(n_obs=4, init_max_lines=3),
                     GraphParams(n_actions=6, n_roots=n_roots, **kw))
    pop.initialise(np.random.default_rng(0))
    return pop


@contextlib.contextmanager
def _returns_within(seconds: float, what: str):
    """Fail with ``what`` instead of hanging when the code inside does not return."""
    def expired(*_):
        raise AssertionError(what)

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _classes(pop, v):
    return pop.graph.edges(v)[1].tolist()


def test_action_vertices_keep_an_edge_and_distinct_classes():
    # Deletion certain until one edge is left, addition certain while a class is absent:
    # never an action vertex without an edge, never two edges of one class.
    # The kernels compiled first (a cold Numba cache takes seconds): the guard below times
    # the operator, never a compilation.
    warm = _maple(n_roots=4)
    warm.populate(warm.roots(), np.random.default_rng(1), np.zeros(0, np.int64))
    pop = _maple(p_action_edge_deletion=1.0, p_action_edge_addition=0.0)
    # (an action vertex left without edges has no edge to touch: its mutation never ends;
    # the guard is a deadline for a hang, generous on any machine)
    with _returns_within(120.0, "an action vertex lost its last edge"):
        children = pop.populate(pop.roots(), np.random.default_rng(1), np.zeros(0, np.int64))
    assert [len(_classes(pop, c)) for c in children] == [1] * len(children)
    pop = _maple(p_action_edge_deletion=0.0, p_action_edge_addition=1.0)
    children = pop.populate(pop.roots(), np.random.default_rng(1), np.zeros(0, np.int64))
    for c in children:
        classes = _classes(pop, c)
        assert len(classes) == len(set(classes)) == 6, classes  # all 6 classes, once each


def test_removing_roots_keeps_every_vertexs_scores_with_it():
    pop = _maple()
    roots = pop.roots()
    pop.record(roots, np.arange(len(roots), dtype=np.float64)[:, None] * 10.0,
               np.arange(len(roots), dtype=np.int32) + 1)
    removed = roots[::3]
    remap = pop.remove_roots(removed)
    for old in np.setdiff1d(roots, removed):
        new = remap[old]
        i = int(np.flatnonzero(roots == old)[0])
        assert pop.score_count[new] == i + 1 and pop.score_sum[new, 0] == i * 10.0


def test_tournament_parents_are_the_elites_and_the_group_winners():
    cfg = load_config(ROOT / "experiments" / "obstacles" / "smoke_tourn_maple.yaml")
    assert cfg.selection.method == "tournament"
    pop = _maple(n_roots=40)
    roots = pop.roots()
    scores = np.random.default_rng(3).normal(size=(len(roots), 1))
    outcome = select(cfg, pop, roots, scores, np.random.default_rng(4))
    res = tournament(scores.mean(axis=1), cfg.selection.survivor_fraction,
                     cfg.selection.tournament_size, rng=np.random.default_rng(4))
    assert len(res.winners) > 0
    parents = outcome.parent_pool[ACTION_VERTEX]
    assert sorted(parents.tolist()) == sorted(roots[res.parents].tolist())
    assert sorted(outcome.survivors.tolist()) == sorted(roots[res.elites].tolist())
    # winners breed, then go; losers go
    assert sorted(outcome.removed.tolist()) == sorted(
        roots[np.concatenate([res.winners, res.losers])].tolist())


def test_value_operands_read_registers_and_observations_half_and_half():
    params = ProgramParams(n_obs=5)
    lines = random_lines(params, np.random.default_rng(0), 20000)
    value = OPERAND_TYPES[lines[:, 0]] == 1
    sources = lines[:, 2::2][value]
    assert set(np.unique(sources).tolist()) == {SOURCE_REGISTERS, SOURCE_OBSERVATION}
    share = np.mean(sources == SOURCE_REGISTERS)
    assert abs(share - 0.5) < 4 * np.sqrt(0.25 / len(sources))
