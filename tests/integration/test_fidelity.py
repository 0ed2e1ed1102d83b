"""Fidelity to the original (Gegelati, MAPLE / MATPG): one test per deviation found when
matpg was read against the original's code (issue 8). Each failed before its fix."""

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from matpg.config import load_config
from matpg.core.archive import BehaviourArchive
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams, mutate_unique
from matpg.evolve import train as train_module
from matpg.evolve.train import Run, SelectionOutcome, select
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX

ROOT = Path(__file__).resolve().parents[2]
OBSTACLES = ROOT / "experiments" / "obstacles"


# 1. Archive: equal only when abs(a - b) <= tau, so nan and infinities never match. These
# run the check training runs: ``mutate_unique`` (the Numba loop behind
# ``Population.mutated_program``), on a genome whose result is known: ``r0 = max(o0, o0)``,
# mutated on its constants only, so every round's copy returns o0 exactly.
COPY_O0 = np.array([[4, 0, 2, 0, 2, 0, 0, 0, 0, 0]], np.int32)
CONSTANTS_ONLY = ProgramParams(n_obs=2, p_delete=0.0, p_add=0.0, p_mutate=0.0, p_swap=0.0,
                               p_constant=1.0)
ROUNDS = 7


def _archive_verdict(entries, tolerance):
    """``(rounds, rejections, cap_hit)`` of ``mutate_unique`` of the o0 copier against an
    archive of ``entries`` (key, o0, archived result), the copy's result being o0."""
    archive = BehaviourArchive(size=10, tolerance=tolerance)
    for key, o0, result in entries:
        archive.add(key, np.array([o0, 0.0]), result)
    lines, constants, rounds, rejections, cap_hit = mutate_unique(
        COPY_O0, np.ones(10), CONSTANTS_ONLY, np.random.default_rng(0), archive, ROUNDS)
    assert np.array_equal(lines, COPY_O0)  # the copy still returns o0
    return int(rounds), int(rejections), int(cap_hit)


UNIQUE = (1, 0, 0)  # accepted at the first round
CLONE = (ROUNDS, ROUNDS, 1)  # every round rejected: the cap ends the loop


@pytest.mark.parametrize("entries, tolerance, verdict", [
    # an exact clone is a clone at tolerance 0 (``<`` would accept it)
    ([(0, 3.0, 3.0)], 0.0, CLONE),
    ([(0, 3.0, 3.0)], 1e-4, CLONE),
    # exactly tau away is a clone, just beyond is not (0.5 and 3.5 are exact in binary)
    ([(0, 3.0, 3.5)], 0.5, CLONE),
    ([(0, 3.0, 2.5)], 0.5, CLONE),
    ([(0, 3.0, np.nextafter(3.5, 4.0))], 0.5, UNIQUE),
    ([(0, 3.0, 3.0 + 1.1e-4)], 1e-4, UNIQUE),
    ([(0, 3.0, 3.0 + 0.9e-4)], 1e-4, CLONE),
    # nan never matches: not an archived nan, not a nan result, not even at tau = inf
    ([(0, 3.0, np.nan)], 1e-4, UNIQUE),
    ([(0, 3.0, np.nan)], np.inf, UNIQUE),
    ([(0, np.nan, np.nan)], 1e-4, UNIQUE),
    ([(0, np.nan, 3.0)], np.inf, UNIQUE),
    # infinities never match (inf - inf is nan), not even themselves
    ([(0, np.inf, np.inf)], 1e-4, UNIQUE),
    ([(0, -np.inf, -np.inf)], np.inf, UNIQUE),
    ([(0, 3.0, np.inf)], 1e-4, UNIQUE),
    # but tau = inf makes every finite result a clone
    ([(0, 3.0, -1e300)], np.inf, CLONE),
    # a group is matched only when all of its entries are: one miss makes the copy unique
    ([(0, 3.0, 3.0), (0, 1.0, 5.0)], 1e-4, UNIQUE),
    ([(0, 3.0, 3.0), (0, 1.0, 1.0)], 1e-4, CLONE),
    ([(0, 3.0, 3.0), (0, 1.0, np.nan)], 1e-4, UNIQUE),
    # a copy unlike one group but like another is a clone
    ([(0, 3.0, 9.0), (1, 1.0, 1.0)], 1e-4, CLONE),
    ([(0, 3.0, 9.0), (1, 1.0, np.nan), (2, 3.0, np.inf)], 1e-4, UNIQUE),
    # an empty archive accepts the first round
    ([], 0.0, UNIQUE),
])
def test_archive_check_of_training_never_matches_nan_or_infinities(entries, tolerance,
                                                                   verdict):
    assert _archive_verdict(entries, tolerance) == verdict


def test_population_mutation_counts_an_exact_clone_at_tolerance_zero():
    """Through ``Population.mutated_program`` (training's call): the archive's own
    tolerance is the one checked, and an exact clone at tolerance 0 is rejected."""
    for tolerance, archived, rejected in ((0.0, 3.0, True), (0.0, np.nan, False),
                                          (0.25, 3.25, True), (0.25, 3.5, False)):
        pop = Population(CONSTANTS_ONLY, GraphParams(n_actions=6, n_roots=4,
                                                     archive_max_retries=ROUNDS))
        pop.archive = BehaviourArchive(size=5, tolerance=tolerance)
        pop.archive.add(0, np.array([3.0, 0.0]), archived)
        pid = pop.programs.add(COPY_O0, np.ones(10))
        pop.reset_mutation_stats()
        child = pop.mutated_program(pid, np.random.default_rng(1))
        assert np.array_equal(pop.programs.genome(child)[0], COPY_O0)
        s = pop.mutation_stats
        want = ((ROUNDS, ROUNDS, 1) if rejected else (1, 0, 0))
        assert (s["rounds"], s["rejections"], s["cap_hits"]) == want, (tolerance, archived)


def test_mutation_counts_archive_rejections_and_cap_hits():
    pop = Population(ProgramParams(n_obs=4, init_max_lines=5),
                     GraphParams(n_actions=6, n_roots=4, archive_max_retries=3))
    pop.initialise(np.random.default_rng(0))
    # An infinite tolerance makes every finite result a clone: only the cap ends the loop.
    pop.archive = BehaviourArchive(size=5, tolerance=np.inf)
    pop.archive.add(0, np.zeros(4), 0.0)
    pop.reset_mutation_stats()
    rng = np.random.default_rng(1)
    for pid in range(10):
        pop.mutated_program(pid, rng)
    s = pop.mutation_stats
    assert s["programs"] == 10
    assert s["cap_hits"] > 0
    # each round is rejected but the last of a loop that ended below the cap
    assert s["rounds"] - s["rejections"] == s["programs"] - s["cap_hits"]
    assert s["rounds"] <= 3 * s["programs"]


# 2. The tournament's mixed task: nbIterationsPerPolicyEvaluation (3) episodes.
def test_tournament_mixed_task_plays_three_episodes_not_three_per_obstacle():
    for name in ("paper_tourn_maple", "paper_lexi_matpg"):
        cfg = load_config(OBSTACLES / f"{name}.yaml", overrides={"env.obstacles": [0, 1]})
        run = Run(cfg, Path("unused"), workers=1)
        assert run.episodes == 3
        assert len(run.tasks) == (1 if "tourn" in name else 2)


# 3. Action-vertex edge mutation: after the first touched edge, one more with 0.25, 0.125.
def test_action_vertex_touches_more_edges_with_quarter_then_eighth():
    gp = GraphParams(n_actions=6, n_roots=1, p_action_edge_deletion=0.0,
                     p_action_edge_addition=0.0, p_action_class_swap=0.0,
                     p_change_action_class=0.0)
    pop = Population(ProgramParams(n_obs=4, init_max_lines=3), gp)
    pop.initialise(np.random.default_rng(0))
    calls = []
    pop.mutated_program = lambda pid, rng: (calls.append(pid), pid)[1]
    rng = np.random.default_rng(2)
    counts = Counter()
    n = 4000
    for _ in range(n):
        calls.clear()
        pop.mutate_action_vertex(0, rng)
        counts[len(calls)] += 1
    # exact law with 3 edges: 1 edge 0.75, 2 edges 0.25 * 0.875, 3 edges 0.25 * 0.125
    for k, p in ((1, 0.75), (2, 0.21875), (3, 0.03125)):
        assert abs(counts[k] / n - p) < 4 * np.sqrt(p * (1 - p) / n), (k, counts)


# 4. Validation: every root left after deletion (survivors, the tournament's winners,
# teams freed by deleted teams); the action vertices orphaned by deleted teams are deleted
# with them (Gegelati's TPGGraph::removeEdge), so they are neither validated nor roots.
def test_validation_plays_every_root_left_and_no_orphaned_action(tmp_path, monkeypatch):
    cfg = load_config(OBSTACLES / "smoke_lexi_matpg.yaml",
                      overrides={"env.obstacles": [0, 1], "generations": 1})
    seen = {}
    original = Run._validate

    def spy(self, evaluator, policy, candidates):
        seen["candidates"] = candidates.copy()
        seen["orphans"] = self.pop.orphaned_actions(
            np.setdiff1d(self.pop.roots(), candidates))
        return original(self, evaluator, policy, candidates)

    monkeypatch.setattr(Run, "_validate", spy)
    run = Run(cfg, tmp_path / "run", workers=1)
    run.run(progress=False)
    assert len(seen["orphans"]) > 0  # deleted teams did orphan action vertices
    assert not set(seen["orphans"].tolist()) & set(seen["candidates"].tolist())
    # 5 teams and 12 action roots kept 1 + 1 (floor(0.05 n), at least 1): 2 validated
    assert len(seen["candidates"]) == 2
    kinds = run.pop.graph.kind[run.pop.roots()]
    assert ((kinds == TEAM_VERTEX).sum(), (kinds == ACTION_VERTEX).sum()) == (5, 12)


def test_validation_plays_the_tournament_winners(tiny, tmp_path, monkeypatch):
    """Tournament: the winners are removed only after the population step, so they are
    among the roots left and are validated with the elites; the losers are not. For MAPLE
    (no teams, so none freed) the candidates are exactly the parent pool."""
    cfg = load_config(tiny, {"generations": 1})
    assert cfg.selection.method == "tournament" and cfg.graph.algorithm == "maple"
    seen = {}
    original_select, original_validate = train_module.select, Run._validate

    def select_spy(*args, **kwargs):
        seen["outcome"] = outcome = original_select(*args, **kwargs)
        return outcome

    def validate_spy(self, evaluator, policy, candidates):
        seen["candidates"] = candidates.copy()
        return original_validate(self, evaluator, policy, candidates)

    monkeypatch.setattr(train_module, "select", select_spy)
    monkeypatch.setattr(Run, "_validate", validate_spy)
    Run(cfg, tmp_path / "run", workers=1).run(progress=False)
    outcome = seen["outcome"]
    parents = np.concatenate(list(outcome.parent_pool.values()))
    winners = np.setdiff1d(parents, outcome.survivors)
    assert len(winners) > 0 and len(outcome.deleted) > 0
    assert sorted(seen["candidates"].tolist()) == sorted(parents.tolist())
    assert not set(seen["candidates"].tolist()) & set(outcome.deleted.tolist())


def test_selection_outcome_deletes_losers_before_populating_and_winners_after():
    outcome = SelectionOutcome(
        survivors=np.array([1]), parent_pool={ACTION_VERTEX: np.array([1, 4, 7])},
        removed=np.array([2, 3, 4, 5, 6, 7]), targets={ACTION_VERTEX: 10})
    assert outcome.deleted.tolist() == [2, 3, 5, 6]


# 5. Pools: clone sources are the roots left after deletion; winners' edges may be copied.
def _matpg(n_roots=12, **kw):
    pop = Population(ProgramParams(n_obs=4, init_max_lines=3),
                     GraphParams(n_actions=6, n_roots=n_roots, team_ratio=0.34, **kw))
    pop.initialise(np.random.default_rng(0))
    return pop


def test_team_repointing_clones_only_roots_left_after_deletion():
    pop = _matpg(p_clone_action_vertex=0.0, p_edge_destination_change=1.0,
                 p_destination_is_action=1.0)
    roots = pop.roots()
    teams = roots[pop.graph.kind[roots] == TEAM_VERTEX]
    actions = roots[pop.graph.kind[roots] == ACTION_VERTEX]
    gone_team = int(teams[-1])
    orphans = pop.graph.edge_target[gone_team, :2].copy()
    deleted = np.concatenate([[gone_team], actions[:3]])
    doomed = np.array([int(actions[3])])  # a tournament winner: removed after populating
    sources = []
    clone = pop._clone

    def spy(v):
        if pop.graph.kind[v] == ACTION_VERTEX:
            sources.append(int(v))
        return clone(v)

    pop._clone = spy
    rng = np.random.default_rng(3)
    for _ in range(60):
        pop.populate(teams[:1], rng, np.concatenate([deleted, doomed]), deleted)
    allowed = set(actions[3:].tolist())  # the action roots left, the winner included
    assert sources and set(sources) <= allowed
    assert int(doomed[0]) in sources
    assert not set(sources) & set(orphans.tolist())


def test_tournament_winners_edges_can_be_copied_but_losers_edges_cannot():
    def copies_from_other(deleted_other: bool) -> int:
        # one copied edge per team mutation, and no edge re-pointed afterwards
        pop = _matpg(p_edge_addition=0.0, p_clone_action_vertex=0.0,
                     p_edge_destination_change=0.0)
        roots = pop.roots()
        parent, other = (int(t) for t in roots[pop.graph.kind[roots] == TEAM_VERTEX][:2])
        other_targets = set(pop.graph.edges(other)[1].tolist())
        deleted = np.array([other]) if deleted_other else np.zeros(0, np.int64)
        children = pop.populate(np.full(40, parent), np.random.default_rng(4),
                                np.array([other]), deleted)
        return sum(bool(set(pop.graph.edges(int(c))[1].tolist()) & other_targets)
                   for c in children)

    assert copies_from_other(deleted_other=True) == 0  # a loser: gone before populating
    assert copies_from_other(deleted_other=False) > 0  # a winner: still there


# 6. Rounding: survivors floor(0.05 n) (in test_selection), action-root target
# floor(n (1 - ratio)).
def test_action_root_target_is_the_originals_truncation():
    cfg = load_config(OBSTACLES / "laptop_lexi_matpg.yaml", overrides={"env.obstacles": [0, 1]})
    run = Run(cfg, Path("unused"), workers=1)
    assert (run.gp.n_team_roots, run.gp.n_action_roots) == (49, 100)
    assert GraphParams(n_actions=6, n_roots=1500, team_ratio=0.33333).n_action_roots == 1000
    pop = Population(run.pp, run.gp, n_tasks=2)
    pop.initialise(np.random.default_rng(0))
    roots = pop.roots()
    assert len(roots) == 150  # initialisation: n_roots - T action roots
    scores = np.random.default_rng(1).normal(size=(len(roots), 2))
    outcome = select(cfg, pop, roots, scores, np.random.default_rng(2))
    assert outcome.targets == {TEAM_VERTEX: 49, ACTION_VERTEX: 100}
    pop.refill(outcome.parent_pool, outcome.targets, outcome.removed,
               np.random.default_rng(3), deleted=outcome.deleted)
    pop.remove_roots(outcome.removed)
    kinds = pop.graph.kind[pop.roots()]
    # orphaned action vertices are deleted with their teams: exactly the targets
    assert ((kinds == TEAM_VERTEX).sum(), (kinds == ACTION_VERTEX).sum()) == (49, 100)


# The archive records program executions (SPEC 3): any program the agent runs at the
# captured step, the action vertex's included, not only the root's own edges.
def test_executed_programs_follow_the_path_of_act():
    pop = _matpg(n_roots=30)
    policy = pop.policy()
    rng = np.random.default_rng(5)
    roots = pop.roots()
    teams = roots[pop.graph.kind[roots] == TEAM_VERTEX]
    for _ in range(50):
        root = int(teams[rng.integers(len(teams))])
        obs = rng.normal(size=4)
        executed = policy.executed_programs(root, obs)
        reached = int(policy.reached(np.array([root]), obs[None, :])[0])
        team_programs = pop.graph.edges(root)[0]
        action_programs = pop.graph.edges(reached)[0]
        assert executed.tolist() == [*team_programs.tolist(), *action_programs.tolist()]
    maple = _matpg(n_roots=6)
    action = int(maple.roots()[maple.graph.kind[maple.roots()] == ACTION_VERTEX][0])
    assert maple.policy().executed_programs(action, np.zeros(4)).tolist() == \
        maple.graph.edges(action)[0].tolist()
