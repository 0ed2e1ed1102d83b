"""Numerical robustness: random programs and graphs, with nan, inf, huge and tiny constants
and observations, drive the physics of both environments.

Checked at every step: nothing raises, every action that reaches MuJoCo is finite and in
[-1, 1], the state, observations and rewards stay finite. MuJoCo's own warnings (which
reset a simulation that went unstable) are counted and reported, and on a sample of the
observations met the kernels' actions equal the reference interpreter's (tests/naive.py).
CI runs a short version; ``-m slow`` runs at least 10^6 agent-steps (``-s`` prints the
summary).
"""

import mujoco
import numpy as np
import pytest

from matpg.core.policy import Policy
from matpg.core.program import ProgramParams
from matpg.envs.batch import EnvSpec, make_batch_env
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from tests import naive
from tests.kernels.test_kernels import SPECIAL, random_graph, random_observations, random_pool

OBSTACLES = "Obstacles/HalfCheetahObstacles-v0"
WARNINGS = [mujoco.mjtWarning(i).name for i in range(mujoco.mjtWarning.mjNWARNING)]


class CheckedEnv:
    """A batched environment that checks what reaches MuJoCo and what comes back, counts
    MuJoCo's warnings and keeps a sample of the observations."""

    def __init__(self, env, rng, keep: float):
        self.env = env
        self.n_sims, self.n_obs, self.max_steps = env.n_sims, env.n_obs, env.max_steps
        self.rng = rng
        self.keep = keep
        self.steps = 0
        self.warnings = np.zeros(len(WARNINGS), dtype=np.int64)
        self.sample: list[np.ndarray] = []
        if hasattr(env, "episode_info"):
            self.episode_info = env.episode_info

    def _count_warnings(self, sims) -> None:
        self.warnings += self.env.warnings(sims)[:, :len(WARNINGS)].sum(axis=0)

    def reset(self, sim, seed, options=None):
        self._count_warnings([sim])  # a reset clears the simulation's counters
        self.env.reset(sim, seed, options)

    def observations(self):
        obs = self.env.observations()
        assert np.isfinite(obs).all(), "an observation is not finite"
        if self.rng.random() < self.keep:
            self.sample.append(obs[self.rng.integers(self.n_sims)].copy())
        return obs

    def step(self, actions, active=None):
        assert np.isfinite(actions).all(), "an action that is not finite reaches MuJoCo"
        assert np.abs(actions).max() <= 1.0, "an action outside [-1, 1] reaches MuJoCo"
        rewards, terminated = self.env.step(actions, active)
        rows = slice(None) if active is None else active
        assert np.isfinite(self.env.qpos[rows]).all() and np.isfinite(self.env.qvel[rows]).all()
        assert np.isfinite(rewards).all()
        self.steps += self.n_sims if active is None else int(active.sum())
        return rewards, terminated

    def finish(self) -> None:
        self._count_warnings(slice(None))


def _agents(rng, n_obs):
    """A policy of random programs (every instruction, constants often special) on a
    random graph of action vertices and teams of teams; the reference's view of it."""
    params = ProgramParams(n_obs=n_obs, init_max_lines=40)
    n_programs = 120
    pool, genomes = random_pool(rng, params, n_programs, p_special=0.7, n_special=3)
    kind, n_edges, eprog, etarget, vertices = random_graph(
        rng, n_programs, n_action_vertices=24, n_teams=24, max_team_edges=5)
    code, start, length = pool.compile(n_obs)
    policy = Policy(code, start, length, np.ascontiguousarray(pool.constants[:n_programs]),
                    kind, n_edges, eprog, etarget, n_obs, 6)
    return policy, genomes, vertices


def _reference_matches(policy, genomes, vertices, observations, rng) -> int:
    """Kernels against the reference on ``observations``, each with a random root;
    return how many program results were nan, infinite, huge or tiny."""
    roots = rng.integers(len(vertices), size=len(observations)).astype(np.int32)
    got = policy.act(roots, observations)
    assert np.isfinite(got).all() and np.abs(got).max() <= 1.0
    for i, obs in enumerate(observations):
        assert np.array_equal(got[i], naive.act_graph(int(roots[i]), obs, genomes, vertices))
    raw = policy.run_programs(np.arange(len(genomes), dtype=np.int32), observations)
    with np.errstate(invalid="ignore"):
        odd = ~np.isfinite(raw) | (np.abs(raw) > 1e300) | ((raw != 0) & (np.abs(raw) < 1e-300))
    return int(odd.sum())


def fuzz(agent_steps: int, seed: int, n_reference: int, max_steps: int = 500) -> dict:
    """Play random agents (64 episodes of up to ``max_steps`` steps each) until
    ``agent_steps`` steps in each environment; compare ``n_reference`` observations met
    (and a quarter as many of special values) with the reference after each 64; return
    the counts."""
    rng = np.random.default_rng(seed)
    summary = {"agent_steps": 0, "episodes": 0, "reference_checks": 0, "odd_results": 0,
               "mujoco_warnings": {}}
    for env_id, kwargs, tasks in [
            ("HalfCheetah-v5", {}, [None]),
            (OBSTACLES, {"obstacles": [0, 1, 2, 3, 4]},
             [{"obstacles": [o]} for o in range(5)] + [{"obstacles": [0, 1, 2, 3, 4]}])]:
        n_obs = 17 if env_id == "HalfCheetah-v5" else 19
        n_sims, n = 32, 64
        env = CheckedEnv(make_batch_env(EnvSpec(env_id, kwargs, max_steps), n_sims), rng,
                         keep=min(1.0, 4 * n_reference * n_sims / (n * max_steps)))
        while env.steps < agent_steps:
            policy, genomes, vertices = _agents(rng, n_obs)
            jobs = Jobs(rng.integers(len(vertices), size=n).astype(np.int32),
                        rng.integers(2**31, size=n).astype(np.int64),
                        rng.integers(len(tasks), size=n).astype(np.int32),
                        np.full(n, -1, np.int32))
            res = rollout(env, policy, jobs, tasks)
            assert np.isfinite(res.returns).all()
            summary["episodes"] += n
            # The reference on observations of the physics and on special values.
            met = env.sample[-n_reference:] or [np.zeros(n_obs)]
            special = random_observations(rng, max(1, n_reference // 4), n_obs)
            special[rng.random(special.shape) < 0.3] = rng.choice(SPECIAL)
            observations = np.vstack([np.array(met), special])
            summary["odd_results"] += _reference_matches(policy, genomes, vertices,
                                                         observations, rng)
            summary["reference_checks"] += len(observations)
            env.sample.clear()
        env.finish()
        summary["agent_steps"] += env.steps
        for name, count in zip(WARNINGS, env.warnings, strict=True):
            if count:
                summary["mujoco_warnings"][f"{env_id}: {name}"] = int(count)
    print(f"\nfuzz (seed {seed}): {summary}")
    return summary


def test_fuzz_short():
    summary = fuzz(agent_steps=10_000, seed=0, n_reference=4, max_steps=150)
    assert summary["agent_steps"] >= 20_000
    assert summary["odd_results"] > 0, "no special value was met"


@pytest.mark.slow
def test_fuzz_a_million_agent_steps():
    summary = fuzz(agent_steps=500_000, seed=1, n_reference=20)
    assert summary["agent_steps"] >= 1_000_000
    assert summary["odd_results"] > 0
