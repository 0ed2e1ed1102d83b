"""Rules of jobs, behaviour sharing and prefix sharing, each against a hand-made oracle."""

import math

import numpy as np
import pytest

from matpg.core.policy import Policy
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.evaluate import prefix, sharing
from matpg.evaluate.jobs import (
    Jobs,
    Results,
    actor,
    lockstep,
    physics_seconds,
    row_actor,
)
from matpg.evaluate.rollout import play, rollout
from matpg.kernels.constants import ACTION_VERTEX, INSTRUCTIONS, TEAM_VERTEX

ADD, EXP_C, MUL_C, SUB_C = (INSTRUCTIONS.index(n) for n in ("add", "expC", "mulC", "subC"))


# ----------------------------------------------------------------------------- helpers
def _policy(programs, vertices, n_obs=3, n_actions=2) -> Policy:
    """A policy from compiled programs ``[(code rows, constants), ...]`` and vertices
    ``[(kind, [(program, target), ...]), ...]``."""
    code = [row for rows, _ in programs for row in rows]
    lengths = [len(rows) for rows, _ in programs]
    n_c = max(len(c) for _, c in programs)
    constants = np.zeros((len(programs), n_c))
    for p, (_, c) in enumerate(programs):
        constants[p, :len(c)] = c
    width = max(len(e) for _, e in vertices)
    edge_program = np.zeros((len(vertices), width), np.int32)
    edge_target = np.zeros((len(vertices), width), np.int32)
    for v, (_, edges) in enumerate(vertices):
        for i, (p, t) in enumerate(edges):
            edge_program[v, i], edge_target[v, i] = p, t
    return Policy(np.array(code, np.int32).reshape(-1, 6),
                  np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64),
                  np.array(lengths, np.int32), constants,
                  np.array([k for k, _ in vertices], np.int8),
                  np.array([len(e) for _, e in vertices], np.int32),
                  edge_program, edge_target, n_obs, n_actions)


def _jobs(roots, seeds, tasks, capture=None, group=None) -> Jobs:
    n = len(roots)
    return Jobs(np.asarray(roots, np.int32), np.asarray(seeds, np.int64),
                np.asarray(tasks, np.int32),
                np.full(n, -1, np.int32) if capture is None else np.asarray(capture, np.int32),
                None if group is None else np.asarray(group, np.int64))


def _population_policy():
    pop = Population(ProgramParams(n_obs=5, init_max_lines=6),
                     GraphParams(n_actions=6, n_roots=9, team_ratio=0.34))
    pop.initialise(np.random.default_rng(0))
    return pop.policy(), pop.roots().astype(np.int32)


# --------------------------------------------------------------------------- Jobs, Results
def test_jobs_take_keeps_every_column_including_the_group():
    jobs = _jobs([5, 6, 7], [10, 11, 12], [0, 1, 2], [-1, 3, -1], [0, 0, 1])
    part = jobs.take(np.array([2, 0]))
    assert len(part) == 2
    assert part.roots.tolist() == [7, 5] and part.seeds.tolist() == [12, 10]
    assert part.tasks.tolist() == [2, 0] and part.capture.tolist() == [-1, -1]
    assert part.group.tolist() == [1, 0]
    assert _jobs([1], [2], [0]).take(np.array([0])).group is None


def test_empty_results_are_zeros_with_nan_captures_and_zero_simulated():
    out = Results.empty(3, 4)
    assert out.returns.tolist() == [0.0] * 3 and out.returns.dtype == np.float64
    assert out.lengths.tolist() == [0] * 3 and out.lengths.dtype == np.int32
    assert out.captured.shape == (3, 4) and np.isnan(out.captured).all()
    assert out.info.tolist() == [0] * 3 and out.info.dtype == np.int32
    assert out.simulated.tolist() == [0] * 3 and out.simulated.dtype == np.int64
    assert out.physics_seconds == 0.0


def _results(n, base, simulated=True):
    return Results(base + np.arange(n, dtype=np.float64), (base + np.arange(n)).astype(np.int32),
                   base + np.arange(n * 2, dtype=np.float64).reshape(n, 2),
                   (base * 10 + np.arange(n)).astype(np.int32),
                   (base * 100 + np.arange(n)).astype(np.int64) if simulated else None)


def test_put_writes_every_column_at_the_index_and_simulated_from_lengths_when_unknown():
    out = Results.empty(4, 2)
    out.put(np.array([3, 1]), _results(2, 5))
    assert out.returns.tolist() == [0.0, 6.0, 0.0, 5.0]
    assert out.lengths.tolist() == [0, 6, 0, 5]
    assert out.captured[3].tolist() == [5.0, 6.0] and out.captured[1].tolist() == [7.0, 8.0]
    assert np.isnan(out.captured[[0, 2]]).all()
    assert out.info.tolist() == [0, 51, 0, 50]
    assert out.simulated.tolist() == [0, 501, 0, 500]
    out.put(np.array([0]), _results(1, 9, simulated=False))  # unknown: its length
    assert out.simulated[0] == 9
    no_sim = _results(2, 1, simulated=False)
    no_sim.put(np.array([0]), _results(1, 4))
    assert no_sim.simulated is None and no_sim.returns[0] == 4.0


def test_results_take_keeps_simulated_and_forgets_the_physics_seconds():
    res = _results(3, 2)
    res.physics_seconds = 1.5
    part = res.take(np.array([2, 0]))
    assert part.returns.tolist() == [4.0, 2.0] and part.lengths.tolist() == [4, 2]
    assert part.captured.tolist() == [[6.0, 7.0], [2.0, 3.0]]
    assert part.info.tolist() == [22, 20] and part.simulated.tolist() == [202, 200]
    assert math.isnan(part.physics_seconds)
    assert _results(2, 0, simulated=False).take(np.array([1])).simulated is None


# --------------------------------------------------------------------------- actors
class _Counter:
    """An environment of ``n_obs`` observations with (or without) a physics counter."""

    n_obs = 5

    def __init__(self, seconds=None, info=False):
        if seconds is not None:
            self.physics_seconds = seconds
        if info:
            self.episode_info = lambda slot: 0


def test_actor_of_a_policy_is_its_act_and_checks_the_roots_once():
    policy, roots = _population_policy()
    obs = np.random.default_rng(1).normal(size=(len(roots), 5))
    jobs = _jobs(roots, np.zeros(len(roots)), np.zeros(len(roots)))
    act = actor(policy, jobs)
    assert np.array_equal(act(roots, obs), policy.act(roots, obs))
    with pytest.raises(ValueError, match="observations must be"):
        act(roots, obs[:, :4])
    n_vertices = len(policy.vertex_kind)
    actor(policy, _jobs([n_vertices - 1, 0], [0, 0], [0, 0]))  # the last vertex is one
    for bad in ([n_vertices], [0, -1]):
        with pytest.raises(ValueError, match="vertex ids"):
            actor(policy, _jobs(bad, [0] * len(bad), [0] * len(bad)))
        with pytest.raises(ValueError, match="vertex ids"):
            row_actor(policy, _jobs(bad, [0] * len(bad), [0] * len(bad)))


def test_row_actor_acts_on_the_rows_it_is_given():
    policy, roots = _population_policy()
    obs = np.random.default_rng(2).normal(size=(3, 5))
    rows = np.array([2, 0, 2, 1, 1, 0, 2, 0, 1])[:len(roots)]
    jobs = _jobs(roots, np.zeros(len(roots)), np.zeros(len(roots)))
    got = row_actor(policy, jobs)(roots, rows, obs)
    assert np.array_equal(got, policy.act(roots, obs[rows]))


def test_actors_of_other_controllers_call_their_act():
    class Controller:
        n_actions = 1

        def act(self, roots, observations):
            return observations[:, :1] * 2 + roots[:, None]

    c = Controller()
    jobs = _jobs([0, 1], [0, 0], [0, 0])
    obs = np.array([[1.0, 5.0], [3.0, 7.0]])
    assert actor(c, jobs)(np.array([0, 1]), obs).tolist() == [[2.0], [7.0]]
    assert row_actor(c, jobs)(np.array([0, 1]), np.array([1, 1]), obs).tolist() == [[6.0],
                                                                                    [7.0]]


def test_physics_seconds_is_the_counter_or_nan():
    assert physics_seconds(_Counter(2.5)) == 2.5
    assert math.isnan(physics_seconds(_Counter()))


def test_lockstep_set_up_and_its_physics_seconds_since_then():
    policy, roots = _population_policy()
    env = _Counter(10.0, info=True)
    jobs = _jobs(roots[:3], [1, 2, 3], [0, 0, 0])
    run = lockstep(env, policy, jobs, actor)
    assert run.out.captured.shape == (3, 5) and run.act is not None
    assert run.job_roots.dtype == np.int32 and run.job_roots.tolist() == roots[:3].tolist()
    assert run.has_info and run.physics_before == 10.0
    env.physics_seconds = 12.25
    assert run.finish(env).physics_seconds == 2.25
    assert not lockstep(_Counter(0.0), policy, jobs, actor).has_info
    empty = lockstep(env, policy, _jobs([10**6], [0], [0]).take(np.zeros(0, int)), actor)
    assert empty.act is None and len(empty.out.returns) == 0  # no roots checked, no actor
    with pytest.raises(ValueError, match="vertex ids"):
        lockstep(env, policy, _jobs([10**6], [0], [0]), actor)


# --------------------------------------------------------------------------- behaviour ids
def _programs():
    """Compiled programs: rows (instruction, destination, a, b, c, d)."""
    return [
        ([[ADD, 0, 8, 9, 0, 0]], [0.5, 0.25, 2.0, 4.0]),        # 0: r0 = o0 + o1
        ([[ADD, 0, 8, 9, 0, 0]], [-7.0, 3.0, 1.0, 8.0]),        # 1: 0, other constants
        ([[ADD, 0, 8, 10, 0, 0]], [0.5, 0.25, 2.0, 4.0]),       # 2: r0 = o0 + o2
        ([[EXP_C, 0, 8, 0, 3, 0]], [0.5, 0.25, 2.0, 4.0]),      # 3: exp(o0 * c3)
        ([[EXP_C, 0, 8, 0, 3, 0]], [9.0, 0.25, 2.0, 4.0]),      # 4: 3, c0 changed
        ([[EXP_C, 0, 8, 0, 3, 0]], [0.5, 0.25, 2.0, -4.0]),     # 5: 3, c3 changed
        ([[SUB_C, 0, 8, 9, 1, 2]], [0.5, 0.25, 2.0, 4.0]),      # 6: o0*c1 - o1*c2
        ([[SUB_C, 0, 8, 9, 1, 2]], [0.5, 0.25, 3.0, 4.0]),      # 7: 6, c2 changed
        ([[SUB_C, 0, 8, 9, 1, 2]], [0.5, 0.25, 2.0, 5.0]),      # 8: 6, c3 changed
        ([[MUL_C, 0, 8, 9, 1, 0]], [0.5, 0.25, 2.0, 4.0]),      # 9: o0*o1*c1
        ([[MUL_C, 0, 8, 9, 1, 3]], [0.5, 0.25, 2.0, 4.0]),      # 10: 9, d field unread
        ([[MUL_C, 0, 8, 9, 1, 0]], [0.5, 0.75, 2.0, 4.0]),      # 11: 9, c1 changed
        ([[ADD, 1, 8, 9, 0, 0]], [0.5, 0.25, 2.0, 4.0]),        # 12: 0 into r1
    ]


def _action(p, cls=0):
    return (ACTION_VERTEX, [(p, cls)])


@pytest.mark.parametrize("a,b,same", [
    (0, 1, True),     # add reads no constant
    (0, 2, False),    # another observation
    (3, 4, True),     # expC reads c3 only
    (3, 5, False),
    (6, 7, False),    # subC reads c1 and c2
    (6, 8, True),
    (9, 10, True),    # mulC reads c only: its d index is no part of the key
    (9, 11, False),
    (0, 12, False),   # another destination register
], ids=lambda x: str(x))
def test_a_program_key_is_its_code_and_the_constants_it_reads(a, b, same):
    policy = _policy(_programs(), [_action(p) for p in range(len(_programs()))])
    ids = sharing.behaviour_ids(policy, np.array([a, b]))
    assert (ids[0] == ids[1]) == same


def test_ids_are_dense_in_order_of_first_appearance():
    programs = _programs()
    vertices = [_action(0), _action(2), _action(1), _action(3), _action(4)]
    policy = _policy(programs, vertices)
    # vertex behaviours: 0 ~ 2, 3 ~ 4; 1 alone
    ids = sharing.behaviour_ids(policy, np.array([3, 1, 0, 3, 4, 2, 1]))
    assert ids.dtype == np.int64
    assert ids.tolist() == [0, 1, 2, 0, 0, 2, 1]
    assert sharing.behaviour_ids(policy, np.array([1, 0, 2])).tolist() == [0, 1, 1]
    assert sharing.behaviour_ids(policy, np.zeros(0, np.int32)).tolist() == []


def test_ids_follow_the_roots_order_not_the_order_vertices_were_keyed():
    """Team 2's children are keyed before it (1, then 0): roots (2, 1, 0) still get ids
    0, 1, 2."""
    vertices = [_action(0), _action(2), (TEAM_VERTEX, [(0, 0), (2, 1)])]
    policy = _policy(_programs(), vertices)
    assert sharing.behaviour_ids(policy, np.array([2, 1, 0])).tolist() == [0, 1, 2]
    assert sharing.behaviour_ids(policy, np.array([2, 0, 1, 2])).tolist() == [0, 1, 2, 0]


def test_action_vertex_key_is_its_class_program_edges_in_order():
    vertices = [
        (ACTION_VERTEX, [(0, 0), (2, 1)]),
        (ACTION_VERTEX, [(1, 0), (2, 1)]),   # same behaviour: program 1 ~ 0
        (ACTION_VERTEX, [(0, 1), (2, 1)]),   # another class
        (ACTION_VERTEX, [(2, 1), (0, 0)]),   # the edges in another order
        (ACTION_VERTEX, [(0, 0)]),           # an edge fewer
    ]
    ids = sharing.behaviour_ids(_policy(_programs(), vertices), np.arange(5))
    assert ids.tolist() == [0, 0, 1, 2, 3]


def test_team_key_is_its_program_destination_edges_in_order_through_equal_children():
    vertices = [
        _action(0, 0),                                   # 0
        _action(1, 0),                                   # 1: same as 0
        _action(2, 1),                                   # 2: another
        (TEAM_VERTEX, [(0, 0), (2, 2)]),                 # 3
        (TEAM_VERTEX, [(1, 1), (2, 2)]),                 # 4: same programs, equal child
        (TEAM_VERTEX, [(2, 2), (0, 0)]),                 # 5: edges swapped
        (TEAM_VERTEX, [(0, 2), (2, 0)]),                 # 6: destinations swapped
        (TEAM_VERTEX, [(0, 3), (2, 2)]),                 # 7: a team below
        (TEAM_VERTEX, [(0, 4), (2, 2)]),                 # 8: an equal team below
        (TEAM_VERTEX, [(0, 5), (2, 2)]),                 # 9: another team below
    ]
    ids = sharing.behaviour_ids(_policy(_programs(), vertices), np.arange(3, 10))
    assert ids.tolist() == [0, 0, 1, 2, 3, 3, 4]


def test_a_team_and_an_action_vertex_of_equal_edge_numbers_differ():
    """Action vertex 0 has edge (class 0, program 0), team 1 edge (program 0, vertex 0):
    the same numbers, another kind of vertex."""
    vertices = [_action(0, 0), (TEAM_VERTEX, [(0, 0)])]
    ids = sharing.behaviour_ids(_policy(_programs(), vertices), np.array([0, 1]))
    assert ids.tolist() == [0, 1]


def test_ids_of_a_deep_chain_of_teams():
    """A chain of 3000 teams (no recursion limit): equal chains share an id, a chain one
    team shorter does not."""
    n = 3000
    vertices = [_action(0), _action(1)]
    for base in (0, 1):
        for k in range(n):
            below = base if k == 0 else len(vertices) - 1
            vertices.append((TEAM_VERTEX, [(0, below), (2, below)]))
    policy = _policy(_programs(), vertices)
    top_a, top_b = 2 + n - 1, 2 + 2 * n - 1
    ids = sharing.behaviour_ids(policy, np.array([top_a, top_b, top_b - 1]))
    assert ids.tolist() == [0, 0, 1]


# ------------------------------------------------------------------------------ share
def _reference_share(jobs: Jobs, ids: np.ndarray):
    """The played jobs as the docstring of ``share`` says: per (id, seed, task), the first
    job of each capture step; a group without captures, its first job."""
    def group(j):
        return int(ids[j]), int(jobs.seeds[j]), int(jobs.tasks[j])
    capturing = {group(j) for j in range(len(jobs)) if jobs.capture[j] >= 0}
    seen, played = set(), []
    for j in range(len(jobs)):
        g, c = group(j), int(jobs.capture[j])
        key = (g, c) if c >= 0 else (g, None)
        if (c < 0 and g in capturing) or key in seen:
            continue
        seen.add(key)
        played.append(j)
    return played


def _check_share(jobs, ids):
    played, source = sharing.share(jobs, ids)
    want = _reference_share(jobs, ids)
    assert source.dtype == np.int64 and source.shape == (len(jobs),)
    for name in ("roots", "seeds", "tasks", "capture"):
        assert np.array_equal(getattr(played, name), getattr(jobs, name)[want]), name
    if jobs.group is not None:
        assert np.array_equal(played.group, jobs.group[want])
    for j in range(len(jobs)):
        k = int(source[j])
        p = want[k]
        assert (ids[p], jobs.seeds[p], jobs.tasks[p]) == (ids[j], jobs.seeds[j],
                                                           jobs.tasks[j]), j
        if jobs.capture[j] >= 0:
            # the first job of this group with the same capture step
            assert p == min(i for i in range(len(jobs)) if ids[i] == ids[j]
                            and jobs.seeds[i] == jobs.seeds[j]
                            and jobs.tasks[i] == jobs.tasks[j]
                            and jobs.capture[i] == jobs.capture[j]), j
    return played, source


def test_share_plays_one_job_per_behaviour_seed_and_task_by_hand():
    # job:    0   1   2   3   4   5   6   7
    ids = np.array([0, 0, 1, 0, 0, 0, 1, 0])
    jobs = _jobs(roots=[4, 5, 6, 4, 5, 4, 6, 5], seeds=[1, 1, 1, 1, 2, 1, 1, 1],
                 tasks=[0, 0, 0, 1, 0, 0, 0, 0], capture=[-1, -1, -1, -1, -1, -1, -1, -1])
    played, source = _check_share(jobs, ids)
    # groups (0,1,0): jobs 0,1,5,7; (1,1,0): 2,6; (0,1,1): 3; (0,2,0): 4
    assert played.roots.tolist() == [4, 6, 4, 5]
    assert source.tolist() == [0, 0, 1, 2, 3, 0, 1, 0]


def test_share_plays_each_capture_step_of_a_group_once_and_no_job_without_one():
    ids = np.zeros(6, np.int64)
    jobs = _jobs(roots=[1, 2, 3, 4, 5, 6], seeds=[7] * 6, tasks=[0] * 6,
                 capture=[-1, 5, -1, 9, 5, -1])
    played, source = _check_share(jobs, ids)
    assert played.roots.tolist() == [2, 4]  # the capture jobs at 5 (first) and 9
    assert played.capture.tolist() == [5, 9]
    assert source[[1, 4]].tolist() == [0, 0] and source[3] == 1
    assert set(source[[0, 2, 5]].tolist()) <= {0, 1}


@pytest.mark.parametrize("trial", range(8))
def test_share_equals_its_reference_on_random_jobs(trial):
    rng = np.random.default_rng(trial)
    n = int(rng.integers(1, 60))
    roots = rng.integers(0, 6, n)
    behaviour = rng.integers(0, 3, 6)  # root -> id
    capture = np.where(rng.random(n) < 0.3, rng.integers(0, 3, n), -1)
    jobs = _jobs(roots, rng.integers(0, 3, n), rng.integers(0, 2, n), capture,
                 rng.integers(0, 4, n))
    _check_share(jobs, behaviour[roots])


@pytest.mark.parametrize("trial", range(4))
def test_expanded_results_equal_playing_every_job(trial):
    """If a job's result is a function of (behaviour, seed, task) and its capture a
    function of those and its capture step, expanding the played jobs' results gives every
    job its own, captures only where a job captures."""
    rng = np.random.default_rng(10 + trial)
    n = 40
    roots = rng.integers(0, 8, n)
    behaviour = rng.integers(0, 4, 8)
    capture = np.where(rng.random(n) < 0.4, rng.integers(0, 4, n), -1)
    jobs = _jobs(roots, rng.integers(0, 3, n), rng.integers(0, 2, n), capture)

    def outcome(j_roots, seeds, tasks, capture):
        b = behaviour[j_roots]
        returns = b * 100.0 + seeds * 10.0 + tasks
        lengths = (b * 7 + seeds * 3 + tasks).astype(np.int32)
        captured = np.stack([returns + capture, -returns], axis=1)
        captured[capture < 0] = np.nan
        return Results(returns, lengths, captured, (b + tasks).astype(np.int32),
                       lengths.astype(np.int64))

    played, source = sharing.share(jobs, behaviour[roots])
    res = outcome(played.roots, played.seeds, played.tasks, played.capture)
    before = res.captured.copy()
    out = sharing.expand(res, source, jobs)
    want = outcome(jobs.roots, jobs.seeds, jobs.tasks, jobs.capture)
    assert np.array_equal(out.returns, want.returns)
    assert np.array_equal(out.lengths, want.lengths)
    assert np.array_equal(out.info, want.info)
    assert np.array_equal(out.captured, want.captured, equal_nan=True)
    assert out.simulated is None  # not known for expanded results
    assert np.array_equal(res.captured, before, equal_nan=True)  # the played untouched


# ------------------------------------------------------------------------ prefix sharing
class ToyEnv:
    """A deterministic batched environment with snapshots: per slot a position ``x`` and a
    time ``t``; observation ``(x, t, task shift)``; a step moves ``x`` by the first action
    and rewards the new ``x``; an episode ends when ``x`` passes ``end`` (terminated) or at
    ``max_steps``. ``episode_info`` is ``floor(x)``. Dyadic numbers: sums are exact."""

    n_obs = 3

    def __init__(self, n_sims, max_steps=6, end=100.0):
        self.n_sims, self.max_steps, self.end = n_sims, max_steps, end
        self.x = np.zeros(n_sims)
        self.t = np.zeros(n_sims)
        self.shift = np.zeros(n_sims)
        self.resets: list[tuple] = []
        self.events: list[tuple] = []
        self.steps = 0

    def reset(self, slot, seed, options=None):
        self.resets.append((slot, seed, None if options is None else options["shift"]))
        self.events.append(("reset", seed))
        self.shift[slot] = 0.0 if options is None else options["shift"]
        self.x[slot] = (seed % 8) * 0.5 + self.shift[slot]
        self.t[slot] = 0.0

    def observations(self):
        return np.stack([self.x, self.t, self.shift], axis=1)

    def step(self, actions, active):
        on = np.ones(self.n_sims, bool) if active is None else np.asarray(active)
        self.steps += 1
        # no test plays 2000 steps: an engine that misses the step limit fails, not hangs
        assert self.steps < 2000, "stepped past every episode's end"
        self.x = np.where(on, self.x + actions[:, 0], self.x)
        self.t = np.where(on, self.t + 1, self.t)
        return np.where(on, self.x, 0.0), on & (self.x > self.end)

    def episode_info(self, slot):
        return int(math.floor(self.x[slot]))

    def snapshot(self, slot):
        return (float(self.x[slot]), float(self.t[slot]), float(self.shift[slot]))

    def restore(self, slot, state):
        self.events.append(("restore", state[1]))
        self.x[slot], self.t[slot], self.shift[slot] = state


class Switching:
    """Root r moves +1 until step ``switch[r]``, then by ``after[r]``: memoryless (the
    step is observed)."""

    n_actions = 2

    def __init__(self, switch, after):
        self.switch, self.after = np.asarray(switch, float), np.asarray(after, float)

    def act(self, roots, observations):
        t = observations[:, 1]
        first = np.where(t < self.switch[roots], 1.0, self.after[roots])
        return np.stack([first, np.full(len(roots), 0.5)], axis=1)


def _alone(env_factory, policy, jobs, options, prefixes=None):
    """Each job played by itself in a plain loop: the results rollout promises. Adds to
    ``prefixes`` each step's (seed, task, actions so far): one simulated step each."""
    out = Results.empty(len(jobs), ToyEnv.n_obs)
    for j in range(len(jobs)):
        history = (int(jobs.seeds[j]), int(jobs.tasks[j]))
        env = env_factory(1)
        env.reset(0, int(jobs.seeds[j]), options[jobs.tasks[j]] if options else None)
        total, t = 0.0, 0
        while True:
            obs = env.observations()
            if t == jobs.capture[j]:
                out.captured[j] = obs[0]
            a = policy.act(jobs.roots[j:j + 1], obs)
            history += (a.tobytes(),)
            if prefixes is not None:
                prefixes.add(history)
            r, term = env.step(a, None)
            total += r[0]
            t += 1
            if term[0] or t >= env.max_steps:
                break
        out.returns[j], out.lengths[j], out.info[j] = total, t, env.episode_info(0)
    return out


def _equal(a, b):
    assert np.array_equal(a.returns, b.returns)
    assert np.array_equal(a.lengths, b.lengths)
    assert np.array_equal(a.info, b.info)
    assert np.array_equal(a.captured, b.captured, equal_nan=True)


def test_group_ends_are_the_ends_of_runs_of_equal_groups():
    assert prefix.group_ends(_jobs([0], [0], [0])) is None
    cases = [([0], [1]), ([0, 0, 1, 1, 1, 2], [2, 5, 6]), ([3, 1, 3], [1, 2, 3]),
             ([5, 5, 5], [3])]
    for group, ends in cases:
        jobs = _jobs([0] * len(group), [0] * len(group), [0] * len(group), group=group)
        got = prefix.group_ends(jobs)
        assert got.dtype == np.int64 and got.tolist() == ends, group


def test_start_observations_are_each_jobs_reset_in_slot_0():
    env = ToyEnv(4)
    options = [{"shift": 0.25}, {"shift": 2.0}]
    jobs = _jobs([0, 1, 2, 3, 4], [3, 5, 3, 3, 9], [0, 0, 1, 0, 1])
    obs = prefix.start_observations(env, jobs, options)
    for j in range(5):
        one = ToyEnv(1)
        one.reset(0, int(jobs.seeds[j]), options[jobs.tasks[j]])
        assert np.array_equal(obs[j], one.observations()[0]), j
    assert {slot for slot, _, _ in env.resets} == {0}
    plain = prefix.start_observations(ToyEnv(1), jobs, None)
    assert plain[:, 2].tolist() == [0.0] * 5 and plain[0, 0] == 1.5


def _reference_arrange(env, policy, jobs, options):
    """Groups of equal (seed, task, first action bits), numbered by their first job,
    members in job order."""
    keys, group = {}, []
    for j in range(len(jobs)):
        one = ToyEnv(1)
        one.reset(0, int(jobs.seeds[j]), options[jobs.tasks[j]] if options else None)
        a = policy.act(jobs.roots[j:j + 1], one.observations())[0]
        key = (int(jobs.seeds[j]), int(jobs.tasks[j]), a.tobytes())
        group.append(keys.setdefault(key, len(keys)))
    order = sorted(range(len(jobs)), key=lambda j: (group[j], j))
    return order, [group[j] for j in order]


@pytest.mark.parametrize("trial", range(5))
def test_arrange_equals_its_reference(trial):
    rng = np.random.default_rng(trial)
    n = 30
    policy = Switching(switch=rng.integers(0, 2, 6), after=rng.choice([1.0, -1.0, 0.0, -0.0],
                                                                        6))
    options = [{"shift": 0.0}, {"shift": 1.0}]
    jobs = _jobs(rng.integers(0, 6, n), rng.integers(0, 3, n), rng.integers(0, 2, n),
                 np.where(rng.random(n) < 0.3, 2, -1))
    arranged, order = prefix.arrange(ToyEnv(1), policy, jobs, options)
    want_order, want_group = _reference_arrange(ToyEnv(1), policy, jobs, options)
    assert order.tolist() == want_order
    assert arranged.group.dtype == np.int64 and arranged.group.tolist() == want_group
    for name in ("roots", "seeds", "tasks", "capture"):
        assert np.array_equal(getattr(arranged, name), getattr(jobs, name)[order]), name


def test_arrange_tells_minus_zero_from_zero_and_keeps_an_empty_list_empty():
    policy = Switching(switch=[0, 0], after=[0.0, -0.0])
    jobs = _jobs([0, 1, 0], [1, 1, 1], [0, 0, 0])
    arranged, order = prefix.arrange(ToyEnv(1), policy, jobs, None)
    assert order.tolist() == [0, 2, 1] and arranged.group.tolist() == [0, 0, 1]
    empty, order = prefix.arrange(ToyEnv(1), policy, jobs.take(np.zeros(0, int)), None)
    assert len(empty) == 0 and empty.group.tolist() == [] and order.tolist() == []


@pytest.mark.parametrize("n_sims", [1, 2, 3, 8])
def test_shared_rollout_credits_each_step_once_to_the_lowest_job_of_its_slot(n_sims):
    """Three jobs of one start: roots 1 and 2 act alike throughout, root 0 parts from them
    at step 3 of 6. Steps 0-2 are simulated once (for job 0), then job 0's slot and the
    copy for jobs 1 and 2 (credited to job 1) play 3 steps each: 6, 3, 0. With one slot
    the copy waits aside and plays after job 0 ends."""
    policy = Switching(switch=[10, 3, 3], after=[0.0, -1.0, -1.0])
    jobs = _jobs([0, 1, 2], [4, 4, 4], [0, 0, 0], capture=[5, 4, 3])
    arranged, order = prefix.arrange(ToyEnv(1), policy, jobs, None)
    assert arranged.group.tolist() == [0, 0, 0]
    env = ToyEnv(n_sims)
    shared = play(env, policy, arranged, None).take(np.argsort(order))
    _equal(shared, _alone(ToyEnv, policy, jobs, None))
    assert shared.simulated.tolist() == [6, 3, 0]
    # x starts at 2.0 (seed 4) and the reward is the new x
    assert shared.returns.tolist() == [3 + 4 + 5 + 6 + 7 + 8, 3 + 4 + 5 + 4 + 3 + 2,
                                       3 + 4 + 5 + 4 + 3 + 2]


def test_work_kept_aside_is_restored_before_a_new_group_starts():
    """One slot: the copy made when the first group forks (at step 3) waits aside, and is
    played as soon as the slot frees, before the second group's start."""
    policy = Switching(switch=[10, 3], after=[1.0, -1.0])
    jobs = _jobs([0, 1, 0], [4, 4, 5], [0, 0, 0], group=[0, 0, 1])
    env = ToyEnv(1)
    shared = prefix.shared_rollout(env, policy, jobs, None)
    _equal(shared, _alone(ToyEnv, policy, jobs, None))
    assert env.events == [("reset", 4), ("restore", 3.0), ("reset", 5)]


@pytest.mark.parametrize("n_sims", [1, 4])
def test_jobs_of_one_group_start_together_only_on_the_same_seed_and_task(n_sims):
    """``shared_rollout`` given a group that spans starts (not as ``arrange`` makes them):
    each run of equal (group, seed, task) is one start, and every job still gets its own
    results."""
    policy = Switching(switch=[10, 10], after=[1.0, 1.0])
    options = [{"shift": 0.0}, {"shift": 1.5}]
    jobs = _jobs([0, 1, 0, 1, 0, 1], [4, 4, 4, 4, 6, 6], [0, 0, 1, 1, 1, 1],
                 group=[0] * 6)
    env = ToyEnv(n_sims)
    shared = prefix.shared_rollout(env, policy, jobs, options)
    _equal(shared, _alone(ToyEnv, policy, jobs, options))
    assert shared.simulated.tolist() == [6, 0, 6, 0, 6, 0]
    assert sorted((seed, shift) for _, seed, shift in env.resets) == [(4, 0.0), (4, 1.5),
                                                                      (6, 1.5)]


@pytest.mark.parametrize("n_sims", [1, 2, 5, 16])
@pytest.mark.parametrize("trial", range(3))
def test_shared_rollout_equals_playing_each_job_alone(n_sims, trial):
    """Random roots on a few starts, tasks and capture steps, episodes that end early
    (terminated) or at the step limit: shared and plain rollouts give each job its own
    results."""
    rng = np.random.default_rng(100 + trial)
    n = 24
    policy = Switching(switch=rng.integers(0, 7, 5), after=rng.choice([1.0, -1.0, 2.0], 5))
    options = [{"shift": 0.0}, {"shift": 1.5}]
    jobs = _jobs(rng.integers(0, 5, n), rng.integers(0, 2, n), rng.integers(0, 2, n),
                 np.where(rng.random(n) < 0.5, rng.integers(0, 8, n), -1))

    def factory(k):
        return ToyEnv(k, max_steps=7, end=7.0)

    prefixes = set()
    alone = _alone(factory, policy, jobs, options, prefixes)
    _equal(rollout(factory(n_sims), policy, jobs, options), alone)
    arranged, order = prefix.arrange(factory(1), policy, jobs, options)
    shared = prefix.shared_rollout(factory(n_sims), policy, arranged, options)
    shared = shared.take(np.argsort(order))
    _equal(shared, alone)
    # every distinct (start, actions so far) is one simulated step, counted once
    assert shared.simulated.sum() == len(prefixes) < alone.lengths.sum()
    assert (shared.simulated >= 0).all()
