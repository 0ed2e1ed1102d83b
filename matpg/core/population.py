"""The population: program pool, graph, per-root scores, initialisation and mutation.

One class serves MAPLE (roots are action vertices only) and MATPG (a third of the roots
are teams). Everything is arrays (``ProgramPool``, ``Graph``); this module is the
orchestration that edits them, with an explicit ``numpy.random.Generator``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from matpg.config import ExperimentConfig, GraphConfig
from matpg.core.archive import BehaviourArchive
from matpg.core.graph import MAX_EDGES, Graph
from matpg.core.policy import Policy
from matpg.core.program import ProgramParams, ProgramPool, mutate_unique, random_program
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX
from matpg.rng import choice_two


@dataclass(frozen=True)
class GraphParams(GraphConfig):
    """The graph configuration (SPEC sections 2 and 3) plus what the config leaves fixed:
    the action count, the edge bounds and the archive's retry cap.

    The mutation probabilities and their defaults are declared once, in ``GraphConfig``.
    ``team_ratio`` here is the resolved fraction (:func:`build_params` gives the config's
    ``resolved_team_ratio``).
    """

    team_ratio: float = 0.0
    n_actions: int = field(kw_only=True)
    max_action_edges: int = 6
    min_team_edges: int = 2
    archive_max_retries: int = 100

    def __post_init__(self):
        """No config checks: params may describe any population (tests build single roots
        and teams without ``algorithm``); :func:`build_params` starts from a checked config."""

    @property
    def n_team_roots(self) -> int:
        """T = floor(n_roots * ratio) team roots (499 of 1500 for ratio 0.33333)."""
        return int(math.floor(self.n_roots * self.team_ratio))

    @property
    def n_action_roots(self) -> int:
        """Target number of action roots after the first generation: floor(n_roots *
        (1 - ratio)) as the original's populateTPG (1000 of 1500 and 100 of 150 for
        ratio 0.33333, where ``n_roots - T`` would give 1001 and 101). Initialisation
        creates ``n_roots - T``, as SPEC section 3."""
        return int(math.floor(self.n_roots * (1.0 - self.team_ratio)))


def build_params(cfg: ExperimentConfig, n_obs: int, n_actions: int):
    """``(ProgramParams, GraphParams)`` of a config for an environment's sizes."""
    pp = ProgramParams(n_obs=n_obs, **asdict(cfg.program))
    gp = GraphParams(n_actions=n_actions,
                     **(asdict(cfg.graph) | {"team_ratio": cfg.graph.resolved_team_ratio}))
    return pp, gp


class Population:
    """Programs, graph and scores of every vertex (see module docstring)."""

    def __init__(self, program_params: ProgramParams, graph_params: GraphParams,
                 n_tasks: int = 1):
        self.pp = program_params
        self.gp = graph_params
        self.n_tasks = n_tasks
        self.programs = ProgramPool(program_params.n_constants)
        self.graph = Graph()
        self.archive = BehaviourArchive(graph_params.archive_size,
                                        graph_params.archive_tolerance)
        self.score_sum = np.zeros((len(self.graph.kind), n_tasks))
        self.score_count = np.zeros(len(self.graph.kind), dtype=np.int32)
        self.generation = 0
        # Vertices that existed before the current population step (destinations allowed).
        self._frozen = 0
        self._deleted: np.ndarray = np.zeros(0, dtype=np.int64)
        self._doomed: np.ndarray = np.zeros(0, dtype=np.int64)
        self._pre_existing_action_roots: np.ndarray = np.zeros(0, dtype=np.int64)
        # Tables of pre-existing vertices, valid during one populate step (else None).
        self._step_cache: dict | None = None
        self.reset_mutation_stats()

    # ----------------------------------------------------------------- structure
    def _new_vertex(self, kind, programs, targets) -> int:
        v = self.graph.add_vertex(kind, programs, targets)
        if len(self.score_count) < len(self.graph.kind):
            grow = len(self.graph.kind) - len(self.score_count)
            self.score_sum = np.concatenate([self.score_sum, np.zeros((grow, self.n_tasks))])
            self.score_count = np.concatenate([self.score_count, np.zeros(grow, np.int32)])
        self.score_sum[v] = 0.0
        self.score_count[v] = 0
        return v

    def roots(self) -> np.ndarray:
        """Root vertex ids, ascending (int64)."""
        return self.graph.roots()

    def root_kinds(self, roots: np.ndarray) -> np.ndarray:
        """``kernels.ACTION_VERTEX`` or ``TEAM_VERTEX`` of each root."""
        return self.graph.kind[roots]

    def policy(self) -> Policy:
        """A frozen snapshot of every agent, compiled for the kernels."""
        code, start, length = self.programs.compile(self.pp.n_obs)
        n = self.programs.n_programs
        constants = self.programs.constants[:n]
        if constants.shape[1] == 0:
            constants = np.zeros((n, 1))
        nv = self.graph.n_vertices
        return Policy(code, start, length, np.ascontiguousarray(constants),
                      self.graph.kind[:nv].copy(), self.graph.n_edges[:nv].copy(),
                      self.graph.edge_program[:nv].copy(), self.graph.edge_target[:nv].copy(),
                      self.pp.n_obs, self.gp.n_actions)

    # ----------------------------------------------------------------- scores
    def record(self, roots: np.ndarray, sums: np.ndarray, counts: np.ndarray) -> None:
        """Merge new episode returns: ``sums (n, n_tasks)`` over ``counts (n,)`` episodes."""
        self.score_sum[roots] += sums
        self.score_count[roots] += counts

    def record_gegelati(self, roots: np.ndarray, sums: np.ndarray, counts: np.ndarray) -> None:
        """Merge new episode returns as the original's ``LexicaseEvaluationResult::operator+=``
        merges a root's task scores: its count is updated before it weighs, so with ``m``
        the new mean over ``c`` episodes and ``m0`` the old over ``n``, the merged mean is
        ``(m (c + n) + m0 n) / (c + 2 n)`` over ``c + n`` episodes (stored as mean x count)."""
        n = self.score_count[roots].astype(np.float64)[:, None]
        c = counts.astype(np.float64)[:, None]
        new = sums / c
        with np.errstate(invalid="ignore", divide="ignore"):
            old = self.score_sum[roots] / n
            merged = np.where(n > 0, (new * (c + n) + old * n) / (c + 2 * n), new)
        self.score_count[roots] += counts
        self.score_sum[roots] = merged * self.score_count[roots][:, None]

    def mean_scores(self, roots: np.ndarray) -> np.ndarray:
        """``(n, n_tasks)`` mean return per task (-inf for never-evaluated roots)."""
        counts = self.score_count[roots][:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            means = self.score_sum[roots] / counts
        return np.where(counts > 0, means, -np.inf)

    # ----------------------------------------------------------------- programs
    def _random_program(self, rng) -> int:
        return self.programs.add(*random_program(self.pp, rng))

    def mutated_program(self, pid: int, rng) -> int:
        """Id of a new, mutated copy of program ``pid``, unique against the archive.

        As the original, a copy that behaves like an archived program gets another full
        round of mutation, on top of the previous ones, until it is unique. The original
        has no cap; ``archive_max_retries`` rounds is only a safety net, and every time it
        ends the loop is counted in ``mutation_stats["cap_hits"]``.
        """
        lines, constants = self.programs.genome(pid)
        lines, constants, rounds, rejections, cap_hit = mutate_unique(
            lines, constants, self.pp, rng, self.archive, self.gp.archive_max_retries)
        stats = self.mutation_stats
        stats["programs"] += 1
        stats["rounds"] += int(rounds)
        stats["rejections"] += int(rejections)
        stats["cap_hits"] += int(cap_hit)
        return self.programs.add(lines, constants)

    def reset_mutation_stats(self) -> None:
        """Zero the per-generation counters of :meth:`mutated_program`."""
        self.mutation_stats = {"programs": 0, "rounds": 0, "rejections": 0, "cap_hits": 0}

    # ----------------------------------------------------------------- initialisation
    def _random_action_vertex(self, rng) -> int:
        classes = rng.choice(self.gp.n_actions, size=min(self.gp.init_action_edges,
                                                          self.gp.n_actions), replace=False)
        programs = [self._random_program(rng) for _ in classes]
        return self._new_vertex(ACTION_VERTEX, programs, classes)

    def initialise(self, rng: np.random.Generator) -> None:
        """T teams, each with two fresh edges to two private action vertices, then
        ``n_roots - T`` root action vertices, each with distinct random classes."""
        for _ in range(self.gp.n_team_roots):
            targets = [self._random_action_vertex(rng) for _ in range(2)]
            programs = [self._random_program(rng) for _ in range(2)]
            self._new_vertex(TEAM_VERTEX, programs, targets)
        for _ in range(self.gp.n_roots - self.gp.n_team_roots):
            self._random_action_vertex(rng)

    # ----------------------------------------------------------------- mutation
    def _clone(self, v: int) -> int:
        programs, targets = self.graph.edges(v)
        return self._new_vertex(int(self.graph.kind[v]), programs, targets)

    def _step_table(self, key: tuple, build):
        """``build()``, computed once per population step (see :meth:`populate`)."""
        if self._step_cache is None:
            return build()
        if key not in self._step_cache:
            self._step_cache[key] = build()
        return self._step_cache[key]

    def _pre_existing(self, kind: int) -> np.ndarray:
        """Vertices of ``kind`` that existed before this population step and are not
        deleted (ascending)."""
        def build():
            ids = np.flatnonzero(self.graph.kind[:self._frozen] == kind)
            return np.setdiff1d(ids, self._deleted, assume_unique=True)

        return self._step_table(("pre", kind), build)

    def _destination_teams(self) -> np.ndarray:
        """Pre-existing teams a new edge may point at: not deleted, not to be removed."""
        return self._step_table(
            ("destinations",),
            lambda: np.setdiff1d(self._pre_existing(TEAM_VERTEX), self._doomed))

    def _pre_existing_edges(self, kind: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(vertex, program, target)`` of every edge of :meth:`_pre_existing` vertices,
        vertex by vertex and edge by edge (the order of ``np.nonzero`` on their
        ``(vertex, edge)`` table), int64."""
        def build():
            ids = self._pre_existing(kind)
            mask = np.arange(MAX_EDGES)[None, :] < self.graph.n_edges[ids][:, None]
            rows, cols = np.nonzero(mask)
            return (ids[rows], self.graph.edge_program[ids[rows], cols].astype(np.int64),
                    self.graph.edge_target[ids[rows], cols].astype(np.int64))

        return self._step_table(("edges", kind), build)

    def mutate_action_vertex(self, v: int, rng) -> None:
        """Action-vertex mutation (SPEC section 3), in place on vertex ``v``."""
        gp = self.gp
        programs, classes = (list(x) for x in self.graph.edges(v))
        p = gp.p_action_edge_deletion
        while len(programs) > 1 and rng.random() < p:
            k = int(rng.integers(len(programs)))
            del programs[k], classes[k]
            p *= gp.p_action_edge_deletion
        p = gp.p_action_edge_addition
        while len(programs) < min(gp.max_action_edges, gp.n_actions) and rng.random() < p:
            # An edge of another pre-existing action vertex with an absent class.
            vertex, program, target = self._pre_existing_edges(ACTION_VERTEX)
            present = np.zeros(gp.n_actions, dtype=bool)
            present[classes] = True
            candidates = np.flatnonzero((vertex != v) & ~present[target])
            if len(candidates):
                k = candidates[int(rng.integers(len(candidates)))]
                programs.append(int(program[k]))
                classes.append(int(target[k]))
            p *= gp.p_action_edge_addition
        p = gp.p_action_class_swap
        while len(programs) > 2 and rng.random() < p:
            i, j = choice_two(rng, len(programs))  # rng.choice(n, 2, replace=False)
            classes[i], classes[j] = classes[j], classes[i]
            p *= gp.p_action_class_swap
        # As the original: repeat until one edge is touched; inside, each further edge is
        # touched with a probability that starts at p_action_edge_mutation (0.5) and is
        # multiplied by it after each touched edge, so after the first the chance of a
        # second is 0.25, then 0.125, ...
        touched: set[int] = set()
        while not touched:
            p = gp.p_action_edge_mutation
            while len(touched) < len(programs) and rng.random() < p:
                untouched = [k for k in range(len(programs)) if k not in touched]
                k = untouched[int(rng.integers(len(untouched)))]
                touched.add(k)
                programs[k] = self.mutated_program(programs[k], rng)
                absent = [c for c in range(gp.n_actions) if c not in classes]
                if absent and rng.random() < gp.p_change_action_class:
                    classes[k] = absent[int(rng.integers(len(absent)))]
                p *= gp.p_action_edge_mutation
        self.graph.set_edges(v, programs, classes)

    def mutate_team(self, v: int, rng) -> None:
        """Team mutation (SPEC section 3), in place on team ``v``."""
        gp = self.gp
        programs, targets = (list(x) for x in self.graph.edges(v))
        p = 1.0
        while len(programs) > gp.min_team_edges and rng.random() < p:
            k = int(rng.integers(len(programs)))
            del programs[k], targets[k]
            p *= gp.p_edge_deletion
        p = 1.0
        while len(programs) < gp.max_team_edges and rng.random() < p:
            # A copy of an edge of a pre-existing team, not pointing at this team.
            _, program, target = self._pre_existing_edges(TEAM_VERTEX)
            candidates = np.flatnonzero(target != v)
            if len(candidates):
                k = candidates[int(rng.integers(len(candidates)))]
                programs.append(int(program[k]))
                targets.append(int(target[k]))
            p *= gp.p_edge_addition
        touched = False
        while not touched:
            for k in range(len(programs)):
                if rng.random() >= gp.p_program_mutation:
                    continue
                touched = True
                if (self.graph.kind[targets[k]] == ACTION_VERTEX
                        and rng.random() < gp.p_clone_action_vertex):
                    clone = self._clone(targets[k])
                    self.mutate_action_vertex(clone, rng)
                    targets[k] = clone
                    continue
                programs[k] = self.mutated_program(programs[k], rng)
                if rng.random() < gp.p_edge_destination_change:
                    if rng.random() < gp.p_destination_is_action:
                        roots = self._pre_existing_action_roots
                        if len(roots):
                            targets[k] = self._clone(int(roots[rng.integers(len(roots))]))
                    else:
                        candidates = self._destination_teams()
                        candidates = candidates[candidates != v]
                        if len(candidates):
                            targets[k] = int(candidates[rng.integers(len(candidates))])
        self.graph.set_edges(v, programs, targets)

    # ----------------------------------------------------------------- generation step
    def populate(self, parents: np.ndarray, rng: np.random.Generator,
                 removed: np.ndarray, deleted: np.ndarray | None = None) -> np.ndarray:
        """Add one mutated clone of each ``parents[i]``; return the new root ids.

        ``removed`` are the roots to be deleted after this step: they are never chosen
        as a destination, so removing them cannot break a new edge. ``deleted``
        (a subset of ``removed``; default all of it) are the roots the original has
        already deleted when it populates (lexicase's unselected roots, the tournament's
        losers): they are no source of edges or clones either. The others (the
        tournament's winners) are still in the original's graph while it populates, so
        their edges may be copied and, if they are action roots, they may be cloned.
        The action roots to clone are those left once ``deleted`` are gone (the action
        vertices their deletion orphans are gone too, as the original).

        Raises:
            ValueError: a parent that is no vertex id.
        """
        removed = np.sort(np.asarray(removed, dtype=np.int64))
        deleted = removed if deleted is None else np.sort(np.asarray(deleted, np.int64))
        parents = np.asarray(parents, dtype=np.int64)
        n = self.graph.n_vertices
        bad = parents[(parents < 0) | (parents >= n)]
        if len(bad):  # e.g. ids from before a removal, which renumbers the vertices
            raise ValueError(f"populate: parent {int(bad[0])} is no vertex id "
                             f"(0..{n - 1})")
        self._frozen = self.graph.n_vertices
        # The action vertices orphaned by the deleted roots are gone as well. ``_doomed``
        # only filters destination teams, so the orphans (action vertices) need no place.
        self._deleted = np.union1d(deleted, self.orphaned_actions(deleted))
        self._doomed = removed
        roots = self.roots_after_removal(deleted)
        self._pre_existing_action_roots = roots[self.graph.kind[roots] == ACTION_VERTEX]
        # Pre-existing vertices do not change during the step (only clones are mutated),
        # so what is drawn from them is tabulated once per step.
        self._step_cache = {}
        children = []
        try:
            for parent in parents:
                child = self._clone(int(parent))
                if self.graph.kind[child] == TEAM_VERTEX:
                    self.mutate_team(child, rng)
                else:
                    self.mutate_action_vertex(child, rng)
                children.append(child)
        finally:
            self._step_cache = None
        self._frozen = self.graph.n_vertices
        self._deleted = self._doomed = np.zeros(0, dtype=np.int64)
        return np.array(children, dtype=np.int64)

    def _incoming_after(self, removed: np.ndarray) -> np.ndarray:
        """``(n_vertices,)`` incoming-edge counts once the teams in ``removed`` are gone."""
        g = self.graph
        after = g.incoming()
        removed = np.asarray(removed, dtype=np.int64)
        teams = removed[g.kind[removed] == TEAM_VERTEX]
        if len(teams):
            after -= g.count_targets(teams, len(after))
        return after

    def orphaned_actions(self, removed: np.ndarray) -> np.ndarray:
        """Action vertices that lose their last incoming edge when ``removed`` go, ascending.

        The original deletes them with the team (Gegelati's ``TPGGraph::removeEdge``
        removes an action vertex left without incoming edges in a continuous-action
        environment), so they never become roots.
        """
        g = self.graph
        before = g.incoming()
        after = self._incoming_after(removed)
        kind = g.kind[:g.n_vertices]
        return np.flatnonzero((after == 0) & (before > 0) & (kind == ACTION_VERTEX))

    def roots_after_removal(self, removed: np.ndarray) -> np.ndarray:
        """Roots once ``removed`` are deleted, ascending: the other roots plus the teams
        that lose their last incoming edge (emergent roots). Action vertices that lose
        theirs are deleted with them (:meth:`orphaned_actions`)."""
        g = self.graph
        after = self._incoming_after(removed)
        kind = g.kind[:g.n_vertices]
        mask = (after == 0) & ((g.incoming() == 0) | (kind == TEAM_VERTEX))
        mask[np.asarray(removed, dtype=np.int64)] = False
        return np.flatnonzero(mask)

    def refill(self, pools: dict, targets: dict, removed: np.ndarray,
               rng: np.random.Generator, max_rounds: int = 20,
               deleted: np.ndarray | None = None) -> np.ndarray:
        """Populate until each sub-population will hold its target number of roots.

        Args:
            pools: kind -> parent ids; parents are drawn uniformly with replacement.
            targets: kind -> number of roots wanted after ``removed`` are deleted.
            removed: roots to delete after this step.
            deleted: the part of ``removed`` already gone in the original (see
                :meth:`populate`); default all of ``removed``.

        A new team may point at an existing root team, which then stops being a root, so
        the counts are checked again after each round.

        Returns:
            The new root ids (int64).
        """
        children = []
        for _ in range(max_rounds):
            after = self.roots_after_removal(removed)
            kinds = self.graph.kind[after]
            parents = []
            for kind, target in targets.items():
                pool = pools.get(kind, np.zeros(0, np.int64))
                n_off = target - int(np.sum(kinds == kind))
                if n_off > 0 and len(pool):
                    parents.append(pool[rng.integers(len(pool), size=n_off)])
            if not parents:
                break
            children.append(self.populate(np.concatenate(parents), rng, removed, deleted))
        return np.concatenate(children) if children else np.zeros(0, np.int64)

    def remove_roots(self, removed: np.ndarray) -> np.ndarray:
        """Delete roots and their edges; renumber vertices and programs.

        A team that loses its last incoming edge becomes a root and competes in its
        sub-population; an action vertex that does is deleted too, as the original
        (:meth:`orphaned_actions`). Programs no longer used by any edge are freed.

        Returns:
            ``(old_n_vertices,)`` int32 map old vertex id -> new id (-1 for removed).

        Raises:
            RuntimeError: if a vertex to remove has incoming edges.
        """
        removed = np.asarray(removed, dtype=np.int64)
        if len(removed):
            incoming = self.graph.incoming()
            if np.any(incoming[removed] > 0):
                raise RuntimeError("only roots can be removed")
            removed = np.union1d(removed, self.orphaned_actions(removed))
        keep = np.setdiff1d(np.arange(self.graph.n_vertices), removed)
        remap = self.graph.compact(keep)
        self.score_sum[:len(keep)] = self.score_sum[keep]
        self.score_count[:len(keep)] = self.score_count[keep]
        prog_remap = self.programs.compact(self.graph.live_programs())
        self.graph.remap_programs(prog_remap)
        self.archive.remap(prog_remap)
        self._frozen = self.graph.n_vertices
        return remap

    # ----------------------------------------------------------------- checkpoint
    def to_arrays(self) -> dict:
        """Every array of the population, for ``.npz`` checkpoints and champion files."""
        n, nv = self.programs.n_programs, self.graph.n_vertices
        out = {
            "program_lines": self.programs.lines[:self.programs.n_lines].copy(),
            "program_start": self.programs.start[:n].copy(),
            "program_length": self.programs.length[:n].copy(),
            "program_constants": self.programs.constants[:n].copy(),
            "vertex_kind": self.graph.kind[:nv].copy(),
            "vertex_n_edges": self.graph.n_edges[:nv].copy(),
            "edge_program": self.graph.edge_program[:nv].copy(),
            "edge_target": self.graph.edge_target[:nv].copy(),
            "score_sum": self.score_sum[:nv].copy(),
            "score_count": self.score_count[:nv].copy(),
            "generation": np.array(self.generation),
        }
        out.update(self.archive.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, arrays: dict, program_params: ProgramParams,
                    graph_params: GraphParams) -> Population:
        """Inverse of :meth:`to_arrays`."""
        n_tasks = arrays["score_sum"].shape[1]
        pop = cls(program_params, graph_params, n_tasks)
        lines = arrays["program_lines"]
        for s, length, c in zip(arrays["program_start"], arrays["program_length"],
                                arrays["program_constants"], strict=True):
            pop.programs.add(lines[s:s + length], c)
        for v in range(len(arrays["vertex_kind"])):
            n = arrays["vertex_n_edges"][v]
            pop._new_vertex(int(arrays["vertex_kind"][v]), arrays["edge_program"][v, :n],
                            arrays["edge_target"][v, :n])
        nv = pop.graph.n_vertices
        pop.score_sum[:nv] = arrays["score_sum"]
        pop.score_count[:nv] = arrays["score_count"]
        pop.generation = int(arrays["generation"])
        if "archive_keys" in arrays:
            pop.archive.load_arrays(arrays)
        pop._frozen = nv
        return pop


__all__ = [
    "GraphParams",
    "build_params",
    "Population",
]
