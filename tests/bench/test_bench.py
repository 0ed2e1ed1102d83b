"""The benchmark returns its documented numbers (a tiny budget; timings are not checked),
and its C loop steps the same episodes as the Python floor, bit for bit."""

import mujoco
import numpy as np
import pytest

from matpg.bench import c_loop as cloop
from matpg.bench import loops
from matpg.bench.throughput import format_bench, run_bench
from matpg.config import ExperimentConfig, GraphConfig
from matpg.core.population import Population, build_params
from matpg.evaluate.jobs import Jobs
from matpg.kernels.constants import TEAM_VERTEX
from obstacles import task
from obstacles.layout import Layout
from tests import naive

POSITIVE = ("floor_steps_per_s", "matpg_steps_per_s_1", "matpg_steps_per_s", "ratio",
            "scaling", "ratio_cpu", "utilization", "ns_per_instruction",
            "instructions_per_act", "act_us_per_obs")
C_KEYS = ("c_steps_per_s", "ratio_c", "ratio_c_cpu")
HAS_CC = cloop.find_compiler() is not None


@pytest.fixture(scope="module", autouse=True)
def _cache(tmp_path_factory):
    """Compiled C loops go to a folder of the test session, not the user's cache."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MATPG_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
        yield


def test_run_bench_returns_positive_numbers():
    r = run_bench("HalfCheetah-v5", workers=2, seconds=0.05, n_roots=12, sims=4, repeats=1,
                  max_steps=20)
    assert r["env"] == "HalfCheetah-v5" and r["workers"] == 2
    for key in POSITIVE:
        assert r[key] > 0, key
    assert r["ns_per_instruction_marginal"] >= 0
    assert r["steps"] == r["episodes"] * 20
    text = format_bench(r)
    assert "floor" in text
    if HAS_CC:
        for key in C_KEYS:
            assert r[key] > 0, key
        assert r["c_note"] is None and "C loop (mj_step in C" in text


def test_bench_agents_act_as_the_reference_interpreter():
    """What the bench times is matpg's agents acting: every action it records (and the
    floor and C loop replay) is, per class, tanh of the program of the root's edge on
    the observation met, as the pure-Python reference computes it (tests/naive.py)."""
    be = loops.bench_env("HalfCheetah-v5", 30)
    policy, roots = loops.maple_population(be.n_obs, be.n_actions, 20,
                                           np.random.default_rng(4))
    # The same population, built as the bench builds it, to read its genomes and edges.
    cfg = ExperimentConfig(graph=GraphConfig(algorithm="maple", n_roots=20))
    pop = Population(*build_params(cfg, be.n_obs, be.n_actions))
    pop.initialise(np.random.default_rng(4))
    assert np.array_equal(pop.roots(), roots)
    genomes = [pop.programs.genome(p) for p in range(pop.programs.n_programs)]
    vertices = {v: ("team" if pop.graph.kind[v] == TEAM_VERTEX else "action",
                    list(zip(*(e.tolist() for e in pop.graph.edges(v)), strict=True)))
                for v in range(pop.graph.n_vertices)}
    jobs = Jobs(roots[[0, 7, 19]], np.array([5, 6, 7]), np.zeros(3, np.int32),
                np.full(3, -1, np.int32))
    rec = loops.record_episodes(be, policy, jobs, every=1)
    # HalfCheetah never terminates: 30 steps of 3 episodes, observations step by step
    assert [len(a) for a in rec.actions] == [30, 30, 30]
    obs = rec.obs.reshape(30, 3, be.n_obs)
    saturated = 0
    for s, root in enumerate(jobs.roots):
        for t in range(30):
            want = naive.act_graph(int(root), obs[t, s], genomes, vertices)
            assert np.array_equal(rec.actions[s][t], want), (s, t)
            saturated += int(np.sum(np.abs(np.asarray(want)) > 0.5))
    assert saturated > 0  # outputs large enough that tanh and a clip at 1 differ


def test_no_compiler_leaves_the_c_numbers_out(monkeypatch):
    monkeypatch.setattr(cloop, "find_compiler", lambda: None)
    r = run_bench("HalfCheetah-v5", workers=1, seconds=0.02, n_roots=6, sims=2, repeats=1,
                  max_steps=10)
    assert all(r[key] is None for key in C_KEYS)
    assert "no C compiler" in r["c_note"]
    assert "C loop: not measured (no C compiler" in format_bench(r)
    assert r["ratio"] > 0


def _recorded(be, seed: int, n: int = 4):
    """The jobs and recorded episodes of n random MAPLE agents (of 20) on ``be``."""
    rng = np.random.default_rng(seed)
    policy, roots = loops.maple_population(be.n_obs, be.n_actions, 20, rng)
    jobs = Jobs(rng.choice(roots, n).astype(np.int32), rng.integers(0, 2**31 - 1, n),
                np.zeros(n, np.int32), np.full(n, -1, np.int32))
    return jobs, loops.record_episodes(be, policy, jobs)


@pytest.mark.skipif(not HAS_CC, reason="no C compiler")
@pytest.mark.parametrize("env_id", ["HalfCheetah-v5", "Obstacles/HalfCheetahObstacles-v0"])
def test_c_loop_ends_in_the_python_loops_states(env_id):
    """Same library, model, actions and starts: the same final states, bit for bit."""
    be = loops.bench_env(env_id, 150)
    _, rec = _recorded(be, 6)
    if be.group is not None:  # the obstacle env: episodes on several of its models
        assert len({be.group(s) for s in rec.starts}) > 1
    final = []
    steps, _, _ = loops.replay_floor(be, rec, final)
    c = loops.c_loop(be, rec)
    try:
        out = c.run(final_states=True)
    finally:
        c.close()
    assert out["steps"] == steps == sum(len(a) for a in rec.actions)
    qpos = np.stack([q for q, _ in final])
    qvel = np.stack([v for _, v in final])
    assert np.abs(qpos - qpos[:, :1]).max() > 0  # the episodes went somewhere
    assert np.array_equal(out["qpos"], qpos) and np.array_equal(out["qvel"], qvel)


def test_interleaved_floors_replay_each_episode_as_alone():
    """The obstacle env's loop and HalfCheetah-v5's, alternated episode by episode (how
    ``floor_ratio_hc`` is timed), end every episode where each loop alone ends it."""
    be = loops.bench_env("Obstacles/HalfCheetahObstacles-v0", 60, {"ground": "plane"})
    hc = loops.bench_env("HalfCheetah-v5", 60)
    _, rec = _recorded(be, 7, 3)
    hc_rec = loops.Recording(rec.actions, [None] * len(rec.actions), rec.obs, rec.obs_roots)
    alone, hc_alone, paired = [], [], ([], [])
    steps = loops.replay_floor(be, rec, alone)[0]
    hc_steps = loops.replay_floor(hc, hc_rec, hc_alone)[0]
    a, b = loops.replay_floor_pair(be, rec, hc, hc_rec, paired)
    assert a[0] == steps == b[0] == hc_steps == sum(len(x) for x in rec.actions)
    for got, want in ((paired[0], alone), (paired[1], hc_alone)):
        assert len(got) == len(want) == 3
        for (q1, v1), (q2, v2) in zip(got, want, strict=True):
            assert np.array_equal(q1, q2) and np.array_equal(v1, v2)
    assert not np.array_equal(alone[0][0][:9], hc_alone[0][0][:9])  # two models indeed


@pytest.mark.parametrize("ground", ["reference", "plane"])
def test_obstacle_floor_observation_is_the_env_observation(ground):
    """The plain loop's observation (written field by field, for speed; with the floor
    plane by the after-step hook, which observes too) is ``obstacles.task.observe``'s of
    the same state and section, on every model it steps."""
    be = loops.bench_env("Obstacles/HalfCheetahObstacles-v0", 120, {"ground": ground})
    _, rec = _recorded(be, 5, 4)
    pairs = be.models()
    after = be.after_step
    assert (after is None) == (ground == "reference")
    moves = 0
    out = np.empty(be.n_obs)  # one array for every episode, as the plain loop has it
    for actions, state in zip(rec.actions, rec.starts, strict=True):
        model, data = pairs[be.model_of(state)]
        be.begin(model, data, state)
        mujoco.mj_forward(model, data)
        out[:] = np.nan
        if after is not None:
            first = after(model, data, out)
            if first is not None:
                (model, data), moves = first, moves + 1
        for a in actions:
            data.ctrl[:] = a
            mujoco.mj_step(model, data, be.frame_skip)
            if after is None:
                be.observe(data, out)
            else:
                moved = after(model, data, out)
                if moved is not None:
                    model, data = moved
                    moves += 1
            want = task.observe(data.qpos, data.qvel, state[3], state[4])
            np.testing.assert_array_equal(out, want)
    assert (moves > 0) == (ground == "plane")  # onto the open ground's model and back


def test_c_loop_reports_a_failed_compilation(tmp_path, monkeypatch):
    bad = tmp_path / "cc"
    bad.write_text("#!/bin/sh\necho 'error: no' >&2\nexit 1\n")
    bad.chmod(0o755)
    monkeypatch.setenv("MATPG_CACHE_DIR", str(tmp_path / "cache"))
    with pytest.raises(cloop.CLoopUnavailable, match="failed: error: no"):
        cloop.build(str(bad))


def test_plane_floor_loop_moves_the_floor_like_the_env(monkeypatch):
    """With ground='plane' the floor loop does the env's per-step floor decision, and steps
    on the open ground's model where the engine does: replaying the recorded actions ends
    where the Gymnasium env ends, bit for bit; no C loop then."""
    import gymnasium as gym

    import obstacles  # noqa: F401

    env_id = "Obstacles/HalfCheetahObstacles-v0"
    be = loops.bench_env(env_id, 120, {"ground": "plane"})
    assert be.after_step is not None
    n = 4
    jobs, rec = _recorded(be, 5, n)
    final, carried = [], []
    carry = loops._carry
    monkeypatch.setattr(loops, "_carry", lambda a, b: carried.append(1) or carry(a, b))
    loops.replay_floor(be, rec, final)
    assert len(carried) >= 2  # onto the open ground and back
    flat_steps = 0
    for k in range(n):
        env = gym.make(env_id, ground="plane").unwrapped
        env.reset(seed=int(jobs.seeds[k]))
        for a in rec.actions[k]:
            env.step(a)
            flat_steps += bool(env._flat[0])
        assert env.sections_passed == 0
        assert np.array_equal(env.data.qpos, final[k][0])
        assert np.array_equal(env.data.qvel, final[k][1])
    assert flat_steps > 0
    with pytest.raises(cloop.CLoopUnavailable, match="floor"):
        loops.c_loop(be, rec)
    r = run_bench(env_id, workers=1, seconds=0.02, n_roots=6, sims=2, repeats=1, max_steps=10,
                  env_kwargs={"ground": "plane"})
    assert r["env_kwargs"] == {"ground": "plane"} and r["ratio"] > 0
    assert r["c_steps_per_s"] is None and "floor plane" in r["c_note"]
    # The obstacle env's loop is also timed against HalfCheetah-v5's on the same actions.
    assert r["hc_floor_steps_per_s"] > 0 and r["floor_ratio_hc"] > 0
    assert "same actions on HalfCheetah-v5" in format_bench(r)
    hc = run_bench("HalfCheetah-v5", workers=1, seconds=0.02, n_roots=6, sims=2, repeats=1,
                   max_steps=10)
    assert hc["hc_floor_steps_per_s"] is None and hc["floor_ratio_hc"] is None


def test_single_model_bench_steps_one_model_and_ends_in_the_same_states():
    """``single_model``: the obstacle env's floor and matpg on one model holding every
    obstacle (as before one model per obstacle); replaying the same recording on it ends
    every episode where the per-obstacle models end it."""
    env_id = "Obstacles/HalfCheetahObstacles-v0"
    split, single = loops.bench_env(env_id, 80), loops.bench_env(env_id, 80, single_model=True)
    assert len(split.floor_models()) == 5 and len(single.floor_models()) == 1
    assert single.floor_models()[0][0].ngeom > max(m.ngeom for m, _ in split.floor_models())
    _, rec = _recorded(split, 9, 5)
    model = single.floor_models()[0][0]
    layout = Layout.from_model(model)
    starts = []
    for q, v, _, index, centre, flat, _ in rec.starts:
        placed = {name: a.copy() for name, a in layout.model_arrays(model).items()}
        task.place_obstacles(placed, layout, index, centre)
        starts.append((q, v, placed, index, centre, flat, 0))
    a, b = [], []
    loops.replay_floor(split, rec, a)
    loops.replay_floor(single, loops.Recording(rec.actions, starts, rec.obs, rec.obs_roots), b)
    for (q1, v1), (q2, v2) in zip(a, b, strict=True):
        assert np.array_equal(q1, q2) and np.array_equal(v1, v2)
    r = run_bench(env_id, workers=1, seconds=0.02, n_roots=6, sims=2, repeats=1, max_steps=10,
                  single_model=True)
    assert r["single_model"] and r["ratio"] > 0 and "(single model)" in format_bench(r)
    with pytest.raises(ValueError, match="obstacle env"):
        loops.bench_env("HalfCheetah-v5", 10, single_model=True)

