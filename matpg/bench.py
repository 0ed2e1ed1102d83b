"""Throughput benchmark: matpg's evaluation against a plain MuJoCo loop (the floor).

One call of :func:`run_bench` measures, on the same episodes:

- the **floor**: a plain Python loop of ``mujoco.mj_step(model, data, frame_skip)`` on one
  ``MjData``, setting the controls and building the observation at every step. It replays
  the actions matpg's agents chose (recorded once, untimed), so that both sides simulate
  the same trajectories: the cost of a MuJoCo step depends on the state (contacts), and
  random agents tumble more than uniformly random controls do;
- **matpg**: the same episodes played through :class:`matpg.evaluate.Evaluator` with the
  agents in the loop, on 1 worker (in-process) and on N worker processes (the episodes
  repeated N times, so that every worker has the 1-worker load);
- the batched interpreter's cost per executed instruction (``Policy.act`` on recorded
  observations, divided by ``Policy.instructions_executed``).

The agents are a random MAPLE population with the paper's initialisation (action roots of
3 edges, programs of U{1..100} lines). Floor and 1-worker runs alternate ``repeats``
times and medians are reported, so that a busy machine depresses both alike.

The environment-specific parts (floor model, observation builder, batched environment)
are a :class:`BenchEnv`; :func:`register_bench_env` adds one for another environment id.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from .engine import Jobs
from .evaluate import Evaluator
from .policy import Policy
from .tasks import EnvSpec, _make_gym, make_batch_env

DEFAULT_ENV = "Obstacles/HalfCheetahObstacles-v0"
FALLBACK_ENV = "HalfCheetah-v5"


@dataclass(frozen=True)
class BenchEnv:
    """What the benchmark needs to know about one environment.

    Attributes:
        spec: the environment for :class:`matpg.evaluate.Evaluator` (and its episode
            length, ``spec.max_steps``).
        n_obs: observation size.
        n_actions: action size (controls, in [-1, 1]).
        frame_skip: physics steps per control step.
        floor_model: ``() -> (model, data)``, the ``MjModel`` and one ``MjData`` the floor
            steps.
        observe: ``(data, out) -> None`` writes the ``(n_obs,)`` float64 observation of
            ``data`` into ``out``.
        make_batch: ``n_sims -> env``, the batched environment (``matpg.tasks``
            interface) that records the agents' actions. When it has ``qpos`` and
            ``qvel`` arrays (``(n_sims, nq)``, ``(n_sims, nv)``), the floor starts each
            episode from the same state; otherwise from the model's defaults.
        task_options: per task index, the reset options (None: no tasks).
        backend: physics backend of the evaluator (see ``matpg.tasks.make_batch_env``).
    """

    spec: EnvSpec
    n_obs: int
    n_actions: int
    frame_skip: int
    floor_model: Callable[[], tuple[mujoco.MjModel, mujoco.MjData]]
    observe: Callable[[mujoco.MjData, np.ndarray], None]
    make_batch: Callable[[int], Any]
    task_options: list | None = None
    backend: str = "auto"


def _half_cheetah(spec: EnvSpec) -> BenchEnv:
    env = _make_gym(spec).unwrapped
    model, frame_skip = env.model, env.frame_skip
    env.close()
    nq1 = model.nq - 1

    def floor_model():
        data = mujoco.MjData(model)
        return model, data

    def observe(data: mujoco.MjData, out: np.ndarray) -> None:
        out[:nq1] = data.qpos[1:]
        out[nq1:] = data.qvel

    return BenchEnv(spec, nq1 + model.nv, model.nu, frame_skip, floor_model, observe,
                    lambda n: make_batch_env(spec, n, "batch"), None, "batch")


def _gymnasium_mujoco(spec: EnvSpec) -> BenchEnv:
    """Any Gymnasium MuJoCo environment: its model, its data and its ``_get_obs``."""
    probe = _make_gym(spec)
    env = probe.unwrapped
    if not hasattr(env, "model") or not hasattr(env, "_get_obs"):
        probe.close()
        raise ValueError(f"{spec.env_id} is not a MuJoCo environment; register a BenchEnv "
                         "for it with matpg.bench.register_bench_env")
    n_obs = int(np.prod(probe.observation_space.shape))
    n_actions = int(np.prod(probe.action_space.shape))

    def floor_model():
        return env.model, env.data

    def observe(data: mujoco.MjData, out: np.ndarray) -> None:
        out[:] = env._get_obs()

    return BenchEnv(spec, n_obs, n_actions, env.frame_skip, floor_model, observe,
                    lambda n: make_batch_env(spec, n), None, "auto")


_REGISTRY: dict[str, Callable[[EnvSpec], BenchEnv]] = {"HalfCheetah-v5": _half_cheetah}


def register_bench_env(env_id: str, factory: Callable[[EnvSpec], BenchEnv]) -> None:
    """Make ``run_bench(env_id, ...)`` use ``factory(spec) -> BenchEnv``."""
    _REGISTRY[env_id] = factory


def bench_env(env_id: str | None = None, max_steps: int | None = None) -> BenchEnv:
    """The :class:`BenchEnv` of ``env_id`` (None: the obstacle env if registered, else
    HalfCheetah-v5), with episodes of ``max_steps`` (None: 1000)."""
    if env_id is None:
        env_id = DEFAULT_ENV if DEFAULT_ENV in _REGISTRY else FALLBACK_ENV
    spec = EnvSpec(env_id, {}, 1000 if max_steps is None else int(max_steps))
    factory = _REGISTRY.get(env_id, _gymnasium_mujoco)
    return factory(spec)


def maple_population(n_obs: int, n_actions: int, n_roots: int,
                     rng: np.random.Generator) -> tuple[Policy, np.ndarray]:
    """A random MAPLE population (the paper's initialisation) and its roots (int32)."""
    from .population import GraphParams, Population
    from .program import ProgramParams

    pop = Population(ProgramParams(n_obs=n_obs), GraphParams(n_actions=n_actions,
                                                            n_roots=n_roots))
    pop.initialise(rng)
    return pop.policy(), pop.roots().astype(np.int32)


@dataclass
class _Recording:
    """The agents' episodes, for the floor to replay."""

    actions: list[np.ndarray]  # per job (length, n_actions) float64
    qpos: list[np.ndarray | None]
    qvel: list[np.ndarray | None]
    obs: np.ndarray  # (n_samples, n_obs) observations met on the way
    obs_roots: np.ndarray  # (n_samples,) int32 the agent that met each


def _record(be: BenchEnv, policy: Policy, jobs: Jobs, group: int = 256,
            every: int = 25) -> _Recording:
    """Play the jobs in lockstep groups, recording actions, start states and observations
    (every ``every`` steps)."""
    rec = _Recording([], [], [], np.zeros((0, be.n_obs)), np.zeros(0, np.int32))
    obs_rows, obs_roots = [], []
    for first in range(0, len(jobs), group):
        part = jobs.take(slice(first, first + group))
        n = len(part)
        env = be.make_batch(n)
        for s in range(n):
            opts = be.task_options[part.tasks[s]] if be.task_options else None
            env.reset(s, int(part.seeds[s]), opts)
        has_state = hasattr(env, "qpos") and hasattr(env, "qvel")
        rec.qpos += [np.array(env.qpos[s]) if has_state else None for s in range(n)]
        rec.qvel += [np.array(env.qvel[s]) if has_state else None for s in range(n)]
        acts = np.zeros((be.spec.max_steps, n, be.n_actions))
        length = np.full(n, be.spec.max_steps, dtype=np.int64)
        active = np.ones(n, dtype=bool)
        roots = np.ascontiguousarray(part.roots, dtype=np.int32)
        for t in range(be.spec.max_steps):
            obs = env.observations()
            if t % every == 0:
                obs_rows.append(obs[active].copy())
                obs_roots.append(roots[active])
            a = policy.act(roots, obs)
            acts[t] = a
            _, terminated = env.step(a, None if active.all() else active)
            ended = active & terminated
            length[ended] = t + 1
            active &= ~terminated
            if not active.any():
                break
        rec.actions += [acts[:length[s], s].copy() for s in range(n)]
    rec.obs = np.concatenate(obs_rows)
    rec.obs_roots = np.concatenate(obs_roots)
    return rec


def _floor(be: BenchEnv, rec: _Recording) -> tuple[int, float]:
    """Replay the recorded actions with ``mj_step``; return (steps, seconds)."""
    model, data = be.floor_model()
    obs = np.zeros(be.n_obs)
    observe, frame_skip, step = be.observe, be.frame_skip, mujoco.mj_step
    steps, seconds = 0, 0.0
    for actions, qpos, qvel in zip(rec.actions, rec.qpos, rec.qvel, strict=True):
        mujoco.mj_resetData(model, data)
        if qpos is not None:
            data.qpos[:] = qpos
            data.qvel[:] = qvel
        mujoco.mj_forward(model, data)
        ctrl = data.ctrl
        start = time.perf_counter()
        for a in actions:
            ctrl[:] = a
            step(model, data, frame_skip)
            observe(data, obs)
        seconds += time.perf_counter() - start
        steps += len(actions)
    return steps, seconds


def _timed_run(evaluator: Evaluator, policy: Policy, jobs: Jobs) -> tuple[int, float]:
    start = time.perf_counter()
    res = evaluator.run(policy, jobs)
    return int(res.lengths.sum()), time.perf_counter() - start


def _tile(jobs: Jobs, n: int) -> Jobs:
    return Jobs(np.tile(jobs.roots, n), np.tile(jobs.seeds, n), np.tile(jobs.tasks, n),
                np.tile(jobs.capture, n))


def _instruction_cost(policy: Policy, rec: _Recording, seconds: float) -> tuple[float, float,
                                                                                float]:
    """(ns per executed instruction, instructions per observation, us per observation)."""
    roots, obs = rec.obs_roots, rec.obs
    instructions = policy.instructions_executed(roots, obs)
    policy.act(roots[:1], obs[:1])
    calls, start = 0, time.perf_counter()
    while True:
        policy.act(roots, obs)
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds and calls >= 3:
            break
    per_call = elapsed / calls
    return (per_call / max(instructions, 1) * 1e9, instructions / len(roots),
            per_call / len(roots) * 1e6)


def run_bench(env_id: str | None = None, workers: int = 2, seconds: float = 5.0,
              n_roots: int = 1000, sims: int = 64, repeats: int = 3,
              max_steps: int | None = None, seed: int = 0) -> dict:
    """Measure the floor and matpg's evaluation throughput on the same episodes.

    Args:
        env_id: the environment (None: the obstacle env when registered, else
            HalfCheetah-v5).
        workers: N, the worker processes of the N-worker measurement (1: skip it).
        seconds: rough duration of each timed run (floor, matpg 1 worker, N workers); the
            number of episodes follows from it (at least one batch of ``sims``).
        n_roots: size of the random MAPLE population the episodes' agents come from.
        sims: simulations per worker (``Evaluator(sims_per_worker=...)``).
        repeats: timed rounds (floor and 1 worker alternate; then N workers); medians.
        max_steps: episode length (None: 1000, the benchmark's).
        seed: seeds the population, the agents drawn and the episode seeds.

    Returns:
        A dict: ``env``, ``workers``, ``sims``, ``n_roots``, ``episodes`` (of the 1-worker
        run), ``max_steps``, ``steps`` (control steps of the 1-worker run),
        ``floor_steps_per_s``, ``matpg_steps_per_s_1`` (1 worker), ``matpg_steps_per_s``
        (N workers, all together), ``ratio`` (= matpg_steps_per_s_1 / floor),
        ``scaling`` (= N workers / 1 worker), ``ns_per_instruction``,
        ``instructions_per_act`` (per observation), ``act_us_per_obs``, ``samples``
        (per-repeat rates) and ``seconds`` (the benchmark's wall time).
    """
    t_begin = time.perf_counter()
    rng = np.random.default_rng(seed)
    be = bench_env(env_id, max_steps)
    steps_per_episode = be.spec.max_steps
    policy, roots = maple_population(be.n_obs, be.n_actions, n_roots, rng)
    # Size the runs from a short probe of the floor (one episode of random controls).
    probe = _Recording([rng.uniform(-1, 1, (min(steps_per_episode, 200), be.n_actions))],
                       [None], [None], np.zeros((0, be.n_obs)), np.zeros(0, np.int32))
    probe_steps, probe_s = _floor(be, probe)
    rate_guess = probe_steps / max(probe_s, 1e-9)
    rounds = max(1, int(round(seconds * rate_guess / (sims * steps_per_episode))))
    n_jobs = sims * rounds
    n_tasks = len(be.task_options) if be.task_options else 1
    jobs = Jobs(rng.choice(roots, n_jobs).astype(np.int32),
                rng.integers(0, 2**31 - 1, n_jobs, dtype=np.int64),
                (np.arange(n_jobs) % n_tasks).astype(np.int32),
                np.full(n_jobs, -1, dtype=np.int32))
    rec = _record(be, policy, jobs)

    samples: dict[str, list[float]] = {"floor": [], "matpg_1": [], "matpg_n": []}
    warm = jobs.take(slice(0, min(len(jobs), 2)))
    one = Evaluator(be.spec, be.task_options, workers=1, sims_per_worker=sims,
                    backend=be.backend)
    many = None
    try:
        one.run(policy, warm)
        if workers > 1:
            many = Evaluator(be.spec, be.task_options, workers=workers, sims_per_worker=sims,
                             backend=be.backend)
            many.run(policy, _tile(warm, workers))  # workers started, kernels loaded
        steps_1 = 0
        for _ in range(repeats):
            floor_steps, floor_s = _floor(be, rec)
            samples["floor"].append(floor_steps / floor_s)
            steps_1, run_s = _timed_run(one, policy, jobs)
            samples["matpg_1"].append(steps_1 / run_s)
        if many is not None:
            tiled = _tile(jobs, workers)
            for _ in range(repeats):
                steps_n, run_s = _timed_run(many, policy, tiled)
                samples["matpg_n"].append(steps_n / run_s)
        else:
            samples["matpg_n"] = list(samples["matpg_1"])
    finally:
        one.close()
        if many is not None:
            many.close()
    ns_instr, instr_per_act, us_per_obs = _instruction_cost(policy, rec,
                                                            min(1.0, 0.1 * seconds))
    floor = float(np.median(samples["floor"]))
    m1 = float(np.median(samples["matpg_1"]))
    mn = float(np.median(samples["matpg_n"]))
    return {
        "env": be.spec.env_id,
        "workers": int(workers),
        "sims": int(sims),
        "n_roots": int(n_roots),
        "episodes": int(n_jobs),
        "max_steps": int(steps_per_episode),
        "steps": int(steps_1),
        "floor_steps_per_s": floor,
        "matpg_steps_per_s_1": m1,
        "matpg_steps_per_s": mn,
        "ratio": m1 / floor,
        "scaling": mn / m1,
        "ns_per_instruction": float(ns_instr),
        "instructions_per_act": float(instr_per_act),
        "act_us_per_obs": float(us_per_obs),
        "samples": samples,
        "seconds": time.perf_counter() - t_begin,
    }


def format_bench(result: dict) -> str:
    """A few human-readable lines of a :func:`run_bench` result."""
    r = result
    return "\n".join([
        f"env {r['env']}: {r['episodes']} episodes x {r['max_steps']} steps, "
        f"{r['sims']} sims per worker, MAPLE population of {r['n_roots']}",
        f"floor (mj_step loop, 1 core)   {r['floor_steps_per_s']:10.0f} steps/s",
        f"matpg, 1 worker                {r['matpg_steps_per_s_1']:10.0f} steps/s  "
        f"(ratio {r['ratio']:.3f} x floor)",
        f"matpg, {r['workers']} workers{' ' * max(0, 16 - len(str(r['workers'])))}"
        f"{r['matpg_steps_per_s']:10.0f} steps/s  (scaling {r['scaling']:.2f} x)",
        f"interpreter: {r['ns_per_instruction']:.1f} ns per executed instruction, "
        f"{r['instructions_per_act']:.1f} instructions and {r['act_us_per_obs']:.2f} us "
        "per observation",
    ])


__all__ = ["BenchEnv", "bench_env", "format_bench", "maple_population", "register_bench_env",
           "run_bench"]
