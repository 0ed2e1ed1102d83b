"""``matpg bench``: matpg's throughput against the floor's loops, one call
measuring them side by side (:func:`run_bench`), and its table (:func:`format_bench`).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from matpg.bench.c_loop import CLoopUnavailable
from matpg.bench.loops import (
    DEFAULT_ENV,
    FALLBACK_ENV,
    BenchEnv,
    Recording,
    bench_env,
    bench_jobs,
    c_loop,
    half_cheetah_bench_env,
    maple_population,
    record_episodes,
    replay_floor,
    replay_floor_pair,
    state_snapshot,
)
from matpg.core.policy import Policy
from matpg.envs.batch import EnvSpec
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.processes import Evaluator


def _timed_run(evaluator: Evaluator, policy: Policy, jobs: Jobs) -> tuple[int, float, float]:
    """(steps, seconds, CPU seconds of this process) of one run."""
    start, start_cpu = time.perf_counter(), time.process_time()
    res = evaluator.run(policy, jobs)
    return (int(res.lengths.sum()), time.perf_counter() - start,
            time.process_time() - start_cpu)


def _tile(jobs: Jobs, n: int) -> Jobs:
    return Jobs(np.tile(jobs.roots, n), np.tile(jobs.seeds, n), np.tile(jobs.tasks, n),
                np.tile(jobs.capture, n))


def _time_act(policy: Policy, roots: np.ndarray, obs: np.ndarray, seconds: float) -> float:
    """Seconds per ``policy.act(roots, obs)`` call (at least 3 calls, about ``seconds``)."""
    policy.act(roots[:1], obs[:1])
    calls, start = 0, time.perf_counter()
    while True:
        policy.act(roots, obs)
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds and calls >= 3:
            return elapsed / calls


def _instruction_cost(policy: Policy, rec: Recording, seconds: float) -> dict:
    """The interpreter's cost on the recorded observations.

    Returns:
        ``ns_per_instruction`` (``act`` time over instructions executed: everything
        included), ``ns_per_instruction_marginal`` (the time above that of the same call
        with every program emptied, over the instructions: the cost of one more
        instruction), ``instructions_per_act`` and ``act_us_per_obs``.
    """
    roots, obs = rec.obs_roots, rec.obs
    instructions = max(policy.instructions_executed(roots, obs), 1)
    per_call = _time_act(policy, roots, obs, seconds / 2)
    empty = dataclasses.replace(policy, code_length=np.zeros_like(policy.code_length))
    per_call_empty = _time_act(empty, roots, obs, seconds / 2)
    return {
        "ns_per_instruction": per_call / instructions * 1e9,
        "ns_per_instruction_marginal": max(per_call - per_call_empty, 0.0) / instructions
        * 1e9,
        "instructions_per_act": instructions / len(roots),
        "act_us_per_obs": per_call / len(roots) * 1e6,
    }


def run_bench(env_id: str | None = None, workers: int = 2, seconds: float = 5.0,
              n_roots: int = 1000, sims: int = 64, repeats: int = 3,
              max_steps: int | None = None, seed: int = 0,
              env_kwargs: dict | None = None, single_model: bool = False) -> dict:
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
        env_kwargs: the environment's keyword arguments (e.g. ``{"ground": "plane"}``).
        single_model: the obstacle env on one model for all its obstacles (see
            :func:`bench_env`), floor and matpg alike.

    Returns:
        A dict: ``env``, ``env_kwargs``, ``single_model``, ``workers``, ``sims``, ``n_roots``,
        ``episodes`` (of the 1-worker
        run), ``max_steps``, ``steps`` (control steps of the 1-worker run),
        ``floor_steps_per_s``, ``matpg_steps_per_s_1`` (1 worker), ``matpg_steps_per_s``
        (N workers, all together), ``ratio`` (= matpg_steps_per_s_1 / floor),
        ``scaling`` (= N workers / 1 worker), ``ratio_cpu`` (the ratio in CPU time:
        steadier than wall time on a busy machine), ``c_steps_per_s`` (the C loop),
        ``ratio_c`` (= matpg_steps_per_s_1 / c_steps_per_s) and ``ratio_c_cpu`` (in CPU
        time), all three None without a C loop, ``c_note`` (why there is none, else
        None), for the obstacle env ``hc_floor_steps_per_s`` (the same actions replayed,
        open loop from its start state, by the plain loop on Gymnasium's HalfCheetah-v5
        model, alternating with the floor episode by episode) and ``floor_ratio_hc`` (the
        median over the repeats of floor / that; None for other environments),
        ``utilization`` (the N workers' busy share of the N-worker runs, see
        ``Evaluator.last_run``), ``ns_per_instruction``,
        ``instructions_per_act`` (per observation), ``act_us_per_obs``, ``samples``
        (per-repeat rates) and ``seconds`` (the benchmark's wall time).
    """
    t_begin = time.perf_counter()
    rng = np.random.default_rng(seed)
    be = bench_env(env_id, max_steps, env_kwargs, single_model)
    policy, roots = maple_population(be.n_obs, be.n_actions, n_roots, rng)
    n_jobs = _episodes_for(be, seconds, sims, rng)
    jobs = bench_jobs(be, roots, n_jobs, rng)
    rec = record_episodes(be, policy, jobs)
    c, c_note = _warm_c_loop(be, rec)
    samples: dict[str, list[float]] = {"floor": [], "matpg_1": [], "matpg_n": [],
                                       "floor_cpu": [], "matpg_1_cpu": [], "utilization": [],
                                       "c": [], "c_cpu": [], "hc_floor": []}
    one = Evaluator(be.spec, be.task_options, workers=1, sims_per_worker=sims,
                    backend=be.backend)
    many = None
    try:
        warm = jobs.take(slice(0, min(len(jobs), 2)))
        one.run(policy, warm)
        if workers > 1:
            many = Evaluator(be.spec, be.task_options, workers=workers, sims_per_worker=sims,
                             backend=be.backend)
            many.run(policy, _tile(warm, workers))  # workers started, kernels loaded
        steps_1 = _alternate_one_worker(be, rec, c, one, policy, jobs, repeats, samples)
        _time_workers(many, policy, jobs, workers, repeats, samples)
    finally:
        one.close()
        if many is not None:
            many.close()
        if c is not None:
            c.close()
    interpreter = _instruction_cost(policy, rec, min(1.0, 0.1 * seconds))
    return {
        "env": be.spec.env_id,
        "env_kwargs": dict(be.spec.kwargs),
        "single_model": bool(single_model),
        "workers": int(workers),
        "sims": int(sims),
        "n_roots": int(n_roots),
        "episodes": int(n_jobs),
        "max_steps": int(be.spec.max_steps),
        "steps": int(steps_1),
        **_rates(samples),
        "c_note": c_note,
        **{key: float(value) for key, value in interpreter.items()},
        "samples": samples,
        "seconds": time.perf_counter() - t_begin,
    }


def _episodes_for(be: BenchEnv, seconds: float, sims: int, rng) -> int:
    """Episodes of a timed run of about ``seconds``, in whole batches of ``sims``, from a
    short probe of the floor (one episode of random controls)."""
    steps_per_episode = be.spec.max_steps
    probe_env = be.make_batch(1)
    probe_env.reset(0, 0, be.task_options[0] if be.task_options else None)
    probe = Recording([rng.uniform(-1, 1, (min(steps_per_episode, 200), be.n_actions))],
                      [(be.snapshot or state_snapshot)(probe_env, 0)],
                      np.zeros((0, be.n_obs)), np.zeros(0, np.int32))
    probe_steps, probe_s, _ = replay_floor(be, probe)
    rate_guess = probe_steps / max(probe_s, 1e-9)
    return sims * max(1, int(round(seconds * rate_guess / (sims * steps_per_episode))))


def _warm_c_loop(be: BenchEnv, rec: Recording):
    """The C loop on the recorded episodes, run once (library loaded, files in the page
    cache), and None with the reason where there is none."""
    c = None
    try:
        c = c_loop(be, rec)
        c.run()
    except CLoopUnavailable as e:
        if c is not None:
            c.close()
        return None, str(e)
    return c, None


def _alternate_one_worker(be: BenchEnv, rec: Recording, c, one: Evaluator, policy: Policy,
                          jobs: Jobs, repeats: int, samples: dict) -> int:
    """``repeats`` rounds of the floor (paired episode by episode with Gymnasium's
    HalfCheetah-v5 model for the obstacle env), the C loop and matpg on 1 worker, in turn,
    so that a drifting machine speed falls on all alike; return the 1-worker run's steps."""
    hc, hc_rec = None, None
    if be.spec.env_id == DEFAULT_ENV:
        # The same actions replayed open loop on HalfCheetah-v5's model from its start state.
        hc = half_cheetah_bench_env(EnvSpec(FALLBACK_ENV, {}, be.spec.max_steps))
        hc_rec = Recording(rec.actions, [None] * len(rec.actions), rec.obs, rec.obs_roots)
    steps_1 = 0
    for _ in range(repeats):
        if hc is None:
            floor_steps, floor_s, floor_cpu = replay_floor(be, rec)
        else:
            (floor_steps, floor_s, floor_cpu), (hc_steps, hc_s, _) = replay_floor_pair(
                be, rec, hc, hc_rec)
            samples["hc_floor"].append(hc_steps / hc_s)
        samples["floor"].append(floor_steps / floor_s)
        samples["floor_cpu"].append(floor_steps / floor_cpu)
        if c is not None:
            out = c.run()
            samples["c"].append(out["steps"] / max(out["seconds"], 1e-12))
            samples["c_cpu"].append(out["steps"] / max(out["cpu_seconds"], 1e-12))
        steps_1, run_s, run_cpu = _timed_run(one, policy, jobs)
        samples["matpg_1"].append(steps_1 / run_s)
        samples["matpg_1_cpu"].append(steps_1 / run_cpu)
    return steps_1


def _time_workers(many: Evaluator | None, policy: Policy, jobs: Jobs, workers: int,
                  repeats: int, samples: dict) -> None:
    """``repeats`` runs of N workers on the episodes repeated N times (each worker has the
    1-worker load); without them the N-worker rates are the 1-worker ones."""
    if many is None:
        samples["matpg_n"] = list(samples["matpg_1"])
        samples["utilization"] = [1.0]
        return
    tiled = _tile(jobs, workers)
    for _ in range(repeats):
        steps_n, run_s, _ = _timed_run(many, policy, tiled)
        samples["matpg_n"].append(steps_n / run_s)
        samples["utilization"].append(many.last_run["utilization"])


def _rates(samples: dict) -> dict:
    """The medians of the samples and their ratios (see :func:`run_bench`)."""
    median = {k: float(np.median(v)) if v else None for k, v in samples.items()}
    floor, m1, mn = median["floor"], median["matpg_1"], median["matpg_n"]
    c_rate, c_cpu = median["c"], median["c_cpu"]
    hc_ratios = [f / h for f, h in zip(samples["floor"], samples["hc_floor"], strict=False)]
    return {
        "floor_steps_per_s": floor,
        "matpg_steps_per_s_1": m1,
        "matpg_steps_per_s": mn,
        "ratio": m1 / floor,
        "scaling": mn / m1,
        "ratio_cpu": median["matpg_1_cpu"] / median["floor_cpu"],
        "c_steps_per_s": c_rate,
        "ratio_c": None if c_rate is None else m1 / c_rate,
        "ratio_c_cpu": None if c_cpu is None else median["matpg_1_cpu"] / c_cpu,
        "hc_floor_steps_per_s": median["hc_floor"],
        "floor_ratio_hc": float(np.median(hc_ratios)) if hc_ratios else None,
        "utilization": median["utilization"],
    }


def format_bench(result: dict) -> str:
    """A few human-readable lines of a :func:`run_bench` result."""
    r = result
    if r.get("c_steps_per_s") is not None:
        c_line = (f"C loop (mj_step in C, 1 core) {r['c_steps_per_s']:10.0f} steps/s  "
                  f"(matpg 1 worker {r['ratio_c']:.3f} x the C loop; in CPU time "
                  f"{r['ratio_c_cpu']:.3f})")
    else:
        c_line = f"C loop: not measured ({r.get('c_note') or 'no C loop'})"
    hc_line = []
    if r.get("hc_floor_steps_per_s") is not None:
        hc_line = [f"same actions on HalfCheetah-v5's model {r['hc_floor_steps_per_s']:8.0f} "
                   f"steps/s  (the floor is {r['floor_ratio_hc']:.3f} x it)"]
    kwargs = " " + str(r["env_kwargs"]) if r.get("env_kwargs") else ""
    single = " (single model)" if r.get("single_model") else ""
    return "\n".join([
        f"env {r['env']}{kwargs}{single}: "
        f"{r['episodes']} episodes x {r['max_steps']} steps, "
        f"{r['sims']} sims per worker, MAPLE population of {r['n_roots']}",
        f"floor (mj_step loop, 1 core)   {r['floor_steps_per_s']:10.0f} steps/s",
        *hc_line,
        c_line,
        f"matpg, 1 worker                {r['matpg_steps_per_s_1']:10.0f} steps/s  "
        f"(ratio {r['ratio']:.3f} x floor; in CPU time {r['ratio_cpu']:.3f})",
        f"matpg, {r['workers']} workers{' ' * max(0, 16 - len(str(r['workers'])))}"
        f"{r['matpg_steps_per_s']:10.0f} steps/s  (scaling {r['scaling']:.2f} x, "
        f"workers busy {100 * r['utilization']:.1f}%)",
        f"interpreter: {r['ns_per_instruction']:.1f} ns per executed instruction "
        f"({r['ns_per_instruction_marginal']:.1f} ns marginal), "
        f"{r['instructions_per_act']:.1f} instructions and {r['act_us_per_obs']:.2f} us "
        "per observation",
    ])


__all__ = [
    "format_bench",
    "run_bench",
]
