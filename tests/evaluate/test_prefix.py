"""Prefix sharing: episodes that act alike are simulated once, with the results of playing
each alone, bit for bit (``matpg.evaluate.prefix``)."""

from pathlib import Path

import numpy as np
import pytest

from matpg import kernels
from matpg.envs.batch import EnvSpec, make_batch_env
from matpg.envs.obstacle_batch import ENV_ID
from matpg.evaluate import prefix
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.processes import Chunks, Evaluator
from matpg.evaluate.rollout import play, rollout
from tests.envs.test_obstacle_engine import Gait

HC = EnvSpec("HalfCheetah-v5", {"ctrl_cost_weight": 0.5}, max_steps=150)
OBSTACLES = EnvSpec(ENV_ID, {"obstacles": [0, 1, 4], "ground": "plane"}, max_steps=400)
OPTIONS = [{"obstacles": [0]}, {"obstacles": [1, 4]}, None]


class Diverging(Gait):
    """Agents that act alike until they do not: every root follows the fixed gait of
    ``tests/test_obstacle_engine.py`` (it runs about 20 m in 1000 steps), and root ``r``
    flips its first action's sign once the forward velocity (observation 8) exceeds
    ``threshold[r]`` (inf: never, so it shares its whole episode). Rows are computed
    independently, so a batch of n observations gives the actions of n single calls, bit
    for bit."""

    threshold = np.array([np.inf, np.inf, 1.0, 1.0, 2.0, 3.0, 0.5, -np.inf])

    def act(self, roots, obs):
        out = super().act(roots, obs)
        flip = obs[:, 8] > self.threshold[roots]
        out[flip, 0] = -out[flip, 0]
        return out


def _jobs(n_seeds: int, n_tasks: int) -> Jobs:
    """Every root on every (seed, task), roots interleaved; four jobs in five capture, at
    steps spread over the episode, so that some job captures at most steps (forks and
    episode ends among them: the countdowns of ``shared_rollout`` are recomputed there)."""
    n_roots = len(Diverging.threshold)
    seeds = np.repeat(np.arange(n_seeds, dtype=np.int64) * 17 + 3, n_tasks)
    tasks = np.tile(np.arange(n_tasks, dtype=np.int32), n_seeds)
    r = np.tile(np.arange(n_roots, dtype=np.int32), len(seeds))
    s, t = np.repeat(seeds, n_roots), np.repeat(tasks, n_roots)
    capture = np.where(np.arange(len(r)) % 5 != 4, (np.arange(len(r)) * 7) % 120, -1)
    return Jobs(r, s, t, capture.astype(np.int32))


def _equal(a, b):
    assert np.array_equal(a.returns, b.returns)
    assert np.array_equal(a.lengths, b.lengths)
    assert np.array_equal(a.info, b.info)
    assert np.array_equal(a.captured, b.captured, equal_nan=True)


def test_fork_classes_finds_the_first_job_acting_alike():
    live_slot = np.array([0, 0, 0, 0, 2, 5, 5], dtype=np.int64)
    acts = np.array([[1.0, 2.0], [1.0, 2.0], [1.0, 3.0], [1.0, 3.0], [4.0, 4.0],
                     [0.0, 1.0], [-0.0, 1.0]])
    out = np.zeros((6, 2))
    rep = np.zeros(7, dtype=np.int64)
    forked = kernels.fork_classes(live_slot, acts.view(np.int64), out.view(np.int64), rep)
    assert forked == 3  # jobs 2 and 3 (slot 0), job 6 (slot 5: -0.0 is not 0.0 in bits)
    assert rep.tolist() == [0, 0, 2, 2, 4, 5, 6]
    assert out[[0, 2, 5]].tolist() == [[1.0, 2.0], [4.0, 4.0], [0.0, 1.0]]


def test_fork_classes_equals_a_plain_python_grouping():
    rng = np.random.default_rng(4)
    for _ in range(50):
        m = int(rng.integers(1, 30))
        live_slot = np.sort(rng.integers(0, 6, m)).astype(np.int64)
        acts = rng.choice([0.25, -0.5, 1.0], size=(m, 3))
        rep = np.zeros(m, dtype=np.int64)
        forked = kernels.fork_classes(live_slot, acts.view(np.int64),
                                      np.zeros((6, 3), dtype=np.int64), rep)
        want, n = [], 0
        for i in range(m):
            same = [r for r in range(i) if live_slot[r] == live_slot[i]
                    and acts[r].tobytes() == acts[i].tobytes()]
            want.append(same[0] if same else i)
            first = min(r for r in range(m) if live_slot[r] == live_slot[i])
            n += want[-1] != first
        assert rep.tolist() == want
        assert forked == n


def test_arrange_groups_jobs_by_seed_task_and_first_action():
    env = make_batch_env(OBSTACLES, 1)
    jobs = _jobs(2, 3)
    arranged, order = prefix.arrange(env, Diverging(), jobs, OPTIONS)
    assert sorted(order.tolist()) == list(range(len(jobs)))
    assert np.array_equal(arranged.roots, jobs.roots[order])
    ends = prefix.group_ends(arranged)
    starts = np.concatenate([[0], ends[:-1]])
    # Per (seed, task): root 7 flips at once, the others start with the gait's action.
    assert np.diff(np.concatenate([[0], ends])).tolist() == [7, 1] * 6
    for a, b in zip(starts, ends, strict=True):
        assert len(set(arranged.seeds[a:b])) == 1 and len(set(arranged.tasks[a:b])) == 1
        assert np.all(np.diff(order[a:b]) > 0)  # members in job order


@pytest.mark.parametrize("spec,options", [(HC, None), (OBSTACLES, OPTIONS)],
                         ids=["half-cheetah", "obstacles-plane"])
@pytest.mark.parametrize("sims", [3, 8, 64])
def test_shared_rollout_equals_playing_each_job_alone(spec, options, sims):
    policy = Diverging()
    jobs = _jobs(3, 3 if options else 1)
    env = make_batch_env(spec, sims)
    alone = rollout(env, policy, jobs, options)
    arranged, order = prefix.arrange(make_batch_env(spec, 1), policy, jobs, options)
    shared = play(env, policy, arranged, options).take(np.argsort(order))
    _equal(alone, shared)
    assert np.array_equal(alone.simulated, alone.lengths)
    # Roots 0 and 1 never fork, 2 and 3 fork together: at least 2 of 8 are never simulated.
    assert shared.simulated.sum() <= 0.75 * alone.lengths.sum()
    if sims == 3:  # fewer slots than forks: snapshots kept aside, restored later
        assert shared.simulated.sum() == _simulated(spec, options, policy, arranged, 64)


def _simulated(spec, options, policy, arranged, sims):
    return int(play(make_batch_env(spec, sims), policy, arranged, options).simulated.sum())


@pytest.mark.parametrize("kwargs", [{"obstacles": [0, 1], "ground": "reference"},
                                    {"obstacles": [2, 3, 4], "ground": "plane"},
                                    {"obstacles": [0, 1, 2, 3, 4], "ground": "plane"}])
def test_obstacle_snapshot_restore_continues_bit_for_bit(kwargs):
    """A simulation copied mid-episode (on open ground, on the pieces, after section
    changes) steps on exactly as the original."""
    env = make_batch_env(EnvSpec(ENV_ID, kwargs, 1000), 4)
    rng = np.random.default_rng(1)
    policy = Diverging()
    for trial in range(4):
        for s in range(4):
            env.reset(s, 100 + trial, None)
        k = int(rng.integers(1, 300))
        for _ in range(k):
            env.step(policy.act(np.zeros(4, np.int64), env.observations()), None)
        env.restore(2, env.snapshot(0))
        assert np.array_equal(env.observations()[2], env.observations()[0])
        for _ in range(300):
            r, done = env.step(policy.act(np.zeros(4, np.int64), env.observations()), None)
            assert np.array_equal(env.qpos[2], env.qpos[0])
            assert r[2] == r[0] and done[2] == done[0]
            assert np.array_equal(env.observations()[2], env.observations()[0])
            if done[0]:
                break
        assert env.episode_info(2) == env.episode_info(0)


def test_chunks_never_split_a_group():
    ends = np.array([3, 4, 40, 41, 90, 200], dtype=np.int64)
    chunks = Chunks(200, 2, 8, ends=ends)
    cuts = []
    while chunks:
        a, b = chunks.take()
        cuts.append(b)
    assert cuts[-1] == 200 and set(cuts) <= set(ends.tolist())


def test_workers_simulate_the_same_steps():
    """Groups go whole to one worker: results and simulated steps do not depend on the
    number of workers."""
    policy = Diverging()
    jobs = _jobs(4, 3)
    arranged, _ = prefix.arrange(make_batch_env(OBSTACLES, 1), policy, jobs, OPTIONS)
    with Evaluator(OBSTACLES, OPTIONS, workers=1, sims_per_worker=8) as one:
        a = one.run(policy, arranged)
    with Evaluator(OBSTACLES, OPTIONS, workers=2, sims_per_worker=8, min_chunk=1) as two:
        b = two.run(policy, arranged)
    _equal(a, b)
    assert np.array_equal(a.simulated, b.simulated)


def test_committed_generation_50_with_prefix_sharing_equals_the_paper_run():
    """``results/paper_lexi_matpg_prefix_gen50/``: the paper-scale lexicase MATPG run
    resumed from its generation-49 checkpoint and generation 50 played with prefix sharing.
    Everything but the timings and the simulated steps equals the run played without it."""
    import pandas as pd

    from matpg.evolve.train import SHARING_COLUMNS, TIMING_COLUMNS

    root = Path(__file__).resolve().parents[2] / "results"
    old = pd.read_csv(root / "paper_two_obstacles/paper_lexi_matpg_2obs_s0/metrics.csv")
    new = pd.read_csv(root / "paper_lexi_matpg_prefix_gen50/metrics.csv")
    drop = [*TIMING_COLUMNS, *SHARING_COLUMNS]
    pd.testing.assert_frame_equal(old.drop(columns=drop, errors="ignore"),
                                  new.drop(columns=drop, errors="ignore"))
    assert old["n_played"].iloc[50] == new["n_played"].iloc[50]  # the same episodes handed
    assert new["sim_steps"].iloc[50] < 0.8 * old["sim_steps"].iloc[50]
    a = (root / "paper_two_obstacles/paper_lexi_matpg_2obs_s0/champion.npz").read_bytes()
    assert a == (root / "paper_lexi_matpg_prefix_gen50/champion.npz").read_bytes()
