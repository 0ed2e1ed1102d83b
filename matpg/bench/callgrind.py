"""Instruction counts of the benchmark's loops, under valgrind's callgrind.

Wall and CPU time on a shared virtual machine spread by up to 1.6 x between repeats, so a
gap of a few percent between two loops cannot be resolved by timing them there. The
number of instructions a loop executes does not depend on the machine's load: this module
counts it, for the same episodes as :func:`matpg.bench.throughput.run_bench` plays (a random MAPLE
population's, recorded once):

- ``floor``: the plain ``mj_step`` loop on the environment's model (for the obstacle env
  with its floor switch, as in the benchmark);
- ``hc``: the same actions on Gymnasium's HalfCheetah-v5 model (obstacle env only);
- ``engine``: matpg's evaluation of the same jobs, 1 worker, in-process;
- ``setup``: everything the three share (imports, models, population, recording); each
  count is the run's total minus this one's;
- ``c``: the C loop of ``matpg bench`` (``matpg/bench/c_loop.c``) on the same episodes, where
  there is one (a C compiler and the wheel's headers; not with ``ground="plane"``): its
  files are written by a process that is not counted (``cprep``), then the program itself
  runs under callgrind, once with the episodes and once with none (its own set-up, which is
  subtracted).

A first ``setup`` run, not counted, comes before the others: under valgrind the CPU looks
different, so Numba compiles its kernels once for it and caches them; the counted runs all
load them from the cache (a compilation in one run and not in another would count as that
run's loop).

Each is one process, ``python -m matpg.bench.callgrind MODE ...``, run under ``valgrind
--tool=callgrind`` (about 50 times slower than native). Per loop, ``physics`` is the
instructions inside ``mj_step`` (callgrind's inclusive count of that function, which
``mujoco.batch`` calls too). Instructions are not time (cache
misses and branches weigh differently), but equal instruction counts on the same work mean
equal work.
"""

from __future__ import annotations

import functools
import os
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

MODES = ("setup", "floor", "hc", "engine")


class ValgrindUnavailable(RuntimeError):
    """No valgrind (or no callgrind_annotate) on this machine."""


def _play(mode: str, env_id: str | None, env_kwargs: dict, episodes: int, max_steps: int,
          seed: int, n_roots: int, sims: int) -> int:
    """Set up as the benchmark does, then play ``mode``'s loop; return its control steps."""
    import numpy as np

    from matpg.bench.loops import (
        DEFAULT_ENV,
        FALLBACK_ENV,
        Replayer,
        bench_env,
        bench_jobs,
        half_cheetah_bench_env,
        maple_population,
        record_episodes,
    )
    from matpg.envs.batch import EnvSpec
    from matpg.evaluate.processes import Evaluator

    be = bench_env(env_id, max_steps, env_kwargs)
    rng = np.random.default_rng(seed)
    policy, roots = maple_population(be.n_obs, be.n_actions, n_roots, rng)
    jobs = bench_jobs(be, roots, episodes, rng)
    rec = record_episodes(be, policy, jobs)
    hc = None
    if be.spec.env_id == DEFAULT_ENV:
        hc = Replayer(half_cheetah_bench_env(EnvSpec(FALLBACK_ENV, {}, be.spec.max_steps)))
    floor = Replayer(be)
    one = Evaluator(be.spec, be.task_options, workers=1, sims_per_worker=sims,
                    backend=be.backend)
    try:
        # What every mode pays once (first calls, kernels loaded), so that the setup run
        # holds it too.
        one.run(policy, jobs.take(slice(0, 1)))
        floor(rec.actions[0][:1], rec.starts[0])
        if hc is not None:
            hc(rec.actions[0][:1], None)
        steps = sum(len(a) for a in rec.actions)
        if mode == "floor":
            for actions, start in zip(rec.actions, rec.starts, strict=True):
                floor(actions, start)
        elif mode == "hc":
            if hc is None:
                raise ValueError(f"mode hc is for the obstacle env ({DEFAULT_ENV}) only")
            for actions in rec.actions:
                hc(actions, None)
        elif mode == "engine":
            steps = int(one.run(policy, jobs).lengths.sum())
    finally:
        one.close()
    return steps


def _prepare_c(env_id: str | None, env_kwargs: dict, episodes: int, max_steps: int,
               seed: int, n_roots: int, folder: Path) -> int:
    """Write the C loop's files for the benchmark's episodes into ``folder``: per model
    ``i``, ``c<i>_model.mjb``, ``c<i>_episodes.bin`` and ``c<i>_empty.bin`` (no episodes),
    and the program's path in ``c_exe``; return how many models.

    Raises:
        matpg.bench.c_loop.CLoopUnavailable: no C loop for this environment or machine.
    """
    import numpy as np

    from matpg.bench.c_loop import write_episodes
    from matpg.bench.loops import bench_env, bench_jobs, c_loop, maple_population, record_episodes

    be = bench_env(env_id, max_steps, env_kwargs)
    rng = np.random.default_rng(seed)
    policy, roots = maple_population(be.n_obs, be.n_actions, n_roots, rng)
    jobs = bench_jobs(be, roots, episodes, rng)
    rec = record_episodes(be, policy, jobs)
    loops = c_loop(be, rec)
    try:
        for i, (loop, _) in enumerate(loops.loops):
            shutil.copyfile(loop.model_path, folder / f"c{i}_model.mjb")
            shutil.copyfile(loop.episodes_path, folder / f"c{i}_episodes.bin")
            write_episodes(folder / f"c{i}_empty.bin", loop.model, be.c_layout, be.frame_skip,
                           [], [])
        (folder / "c_exe").write_text(str(loops.loops[0][0].exe))
        return len(loops.loops)
    finally:
        loops.close()


def _count_c(folder: Path, n_models: int) -> dict:
    """The C loop's instructions (and inside ``mj_step``) on every model's episodes, its
    own set-up (a run with no episodes) subtracted; ``steps`` it played."""
    exe = (folder / "c_exe").read_text()
    out = {"total": 0, "physics": 0, "steps": 0}
    for i in range(n_models):
        for name, sign in (("episodes", 1), ("empty", -1)):
            out_file = folder / f"callgrind.c{i}_{name}"
            done = _callgrind("the C loop", out_file, [exe, str(folder / f"c{i}_model.mjb"),
                                                       str(folder / f"c{i}_{name}.bin")])
            out["total"] += sign * _parse_total(done.stderr)
            out["physics"] += sign * _inclusive(out_file, "mj_step")
            if sign > 0:
                out["steps"] += int(re.findall(r'"steps": (\d+)', done.stdout)[-1])
    return out


def _parse_total(text: str) -> int:
    """Callgrind's total instruction count from its stderr (``Collected : N``)."""
    found = re.findall(r"Collected\s*:\s*([\d,]+)", text)
    if not found:
        raise RuntimeError("callgrind printed no instruction total: " +
                           (text.strip().splitlines() or ["(nothing)"])[-1])
    return int(found[-1].replace(",", ""))


def _inclusive(out_file: Path, function: str) -> int:
    """Callgrind's inclusive instructions of ``function`` in ``out_file`` (0 if absent)."""
    done = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100",
                           str(out_file)], capture_output=True, text=True, check=True)
    for line in done.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and re.fullmatch(r"[\d,]+", parts[0]) and (
                parts[-1].endswith(f":{function}") or parts[-2].endswith(f":{function}")):
            return int(parts[0].replace(",", ""))
    return 0


def _callgrind(what: str, out_file: Path, argv: list[str],
               env: dict | None = None) -> subprocess.CompletedProcess:
    """Run ``argv`` under callgrind, its profile in ``out_file``; raise if it fails."""
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}", *argv]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise RuntimeError(f"{what} under callgrind failed: "
                           + (done.stderr.strip().splitlines() or ["(no output)"])[-1])
    return done


def _count(mode: str, args: list[str], folder: Path) -> dict:
    out_file = folder / f"callgrind.{mode}"
    done = _callgrind(mode, out_file, [sys.executable, "-m", "matpg.bench.callgrind", mode, *args],
                      env=dict(os.environ, PYTHONHASHSEED="0"))
    steps = int(re.findall(r"^steps (\d+)$", done.stdout, re.M)[-1])
    return {"total": _parse_total(done.stderr), "physics": _inclusive(out_file, "mj_step"),
            "steps": steps}


def count_instructions(env_id: str | None = None, env_kwargs: dict | None = None,
                       episodes: int | None = None, max_steps: int = 1000, seed: int = 0,
                       n_roots: int = 1000, sims: int = 64, parallel: int = 2) -> dict:
    """Instructions per control step of the benchmark's loops (see the module docstring).

    Args:
        env_id, env_kwargs: as :func:`matpg.bench.throughput.run_bench` (None: the obstacle env).
        episodes: episodes recorded and played by each loop (None: ``sims``, so that the
            engine's batch is as full as in training; with fewer, its per-step Python is
            shared by fewer simulations).
        max_steps: episode length.
        seed: seeds the population, the agents drawn and the episode seeds.
        n_roots: the random MAPLE population's size.
        sims: simulations of the engine's batch.
        parallel: callgrind processes at once.

    Returns:
        ``env``, ``env_kwargs``, ``episodes``, ``steps`` (control steps of the recorded
        episodes), per loop ``{floor, hc, engine}_per_step`` (instructions per control
        step, the setup's subtracted) and ``{floor, hc, engine}_physics_per_step`` (inside
        ``mj_step``), ``floor_ratio_hc`` (hc / floor per step: above 1 when the floor
        costs less than HalfCheetah-v5), ``physics_ratio_hc`` (the same inside
        ``mj_step``) and ``ratio`` (floor / engine: above 1 when matpg executes fewer
        instructions per step than the plain loop). ``hc`` keys are None for other
        environments than the obstacle env. ``c_per_step`` and ``c_physics_per_step``
        (the C loop's, its set-up subtracted) and ``ratio_c`` (C loop / engine per step:
        above 1 when matpg executes fewer instructions than the C loop), or None with
        ``c_note`` saying why there is no C loop.

    Raises:
        ValgrindUnavailable: no ``valgrind`` or ``callgrind_annotate`` on the PATH.
    """
    from matpg.bench.loops import DEFAULT_ENV, bench_env

    for tool in ("valgrind", "callgrind_annotate"):
        if shutil.which(tool) is None:
            raise ValgrindUnavailable(f"{tool} is not installed (it counts the instructions)")
    episodes = sims if episodes is None else episodes
    if episodes < 1 or max_steps < 1:
        raise ValueError("episodes and max_steps must be >= 1")
    kwargs = dict(env_kwargs or {})
    resolved = bench_env(env_id, max_steps, kwargs).spec.env_id
    modes = list(MODES) if resolved == DEFAULT_ENV else ["setup", "floor", "engine"]
    args = [resolved, repr(kwargs), str(episodes), str(max_steps), str(seed), str(n_roots),
            str(sims)]
    from matpg.bench.c_loop import CLoopUnavailable

    c_count, c_note = None, None
    with tempfile.TemporaryDirectory(prefix="matpg-callgrind-") as tmp:
        folder = Path(tmp)
        try:
            n_models = _prepare_c(resolved, kwargs, episodes, max_steps, seed, n_roots, folder)
        except CLoopUnavailable as e:
            n_models, c_note = 0, str(e)
        _count("setup", args, folder)  # Numba's cache filled for valgrind's CPU
        runs = {m: functools.partial(_count, m, args, folder) for m in modes}
        if n_models:
            runs["c"] = functools.partial(_count_c, folder, n_models)
        with ThreadPoolExecutor(max(1, parallel)) as pool:
            counts = dict(zip(runs, pool.map(lambda run: run(), runs.values()), strict=True))
        c_count = counts.pop("c", None)
    setup, steps = counts["setup"], counts["floor"]["steps"]
    if counts["engine"]["steps"] != steps:
        raise RuntimeError(f"the engine played {counts['engine']['steps']} steps, the floor "
                           f"{steps}: not the same episodes")

    def per_step(mode: str, key: str = "total") -> float | None:
        """``mode``'s instructions per step (``key`` "total" or "physics"), set-up subtracted."""
        return None if mode not in counts else (counts[mode][key] - setup[key]) / steps

    floor, hc, engine = per_step("floor"), per_step("hc"), per_step("engine")
    c_steps = None if c_count is None else c_count["total"] / steps
    if c_count is not None and c_count["steps"] != steps:
        raise RuntimeError(f"the C loop played {c_count['steps']} steps, the floor {steps}: "
                           "not the same episodes")
    floor_physics, hc_physics = per_step("floor", "physics"), per_step("hc", "physics")
    return {
        "env": resolved,
        "env_kwargs": kwargs,
        "episodes": int(episodes),
        "steps": int(steps),
        "floor_per_step": floor,
        "hc_per_step": hc,
        "engine_per_step": engine,
        "floor_physics_per_step": floor_physics,
        "hc_physics_per_step": hc_physics,
        "engine_physics_per_step": per_step("engine", "physics"),
        "floor_ratio_hc": None if hc is None else hc / floor,
        "physics_ratio_hc": None if hc is None else hc_physics / floor_physics,
        "ratio": floor / engine,
        "c_per_step": c_steps,
        "c_physics_per_step": None if c_count is None else c_count["physics"] / steps,
        "ratio_c": None if c_steps is None else c_steps / engine,
        "c_note": c_note,
    }


def format_instructions(r: dict) -> str:
    """A few human-readable lines of a :func:`count_instructions` result."""
    lines = [f"env {r['env']}{' ' + str(r['env_kwargs']) if r['env_kwargs'] else ''}: "
             f"{r['episodes']} episodes, {r['steps']} steps, instructions per step (callgrind)",
             f"floor (mj_step loop)   {r['floor_per_step']:10.0f}  "
             f"(inside mj_step {r['floor_physics_per_step']:.0f})"]
    if r["hc_per_step"] is not None:
        lines.append(f"HalfCheetah-v5's loop  {r['hc_per_step']:10.0f}  (inside mj_step "
                     f"{r['hc_physics_per_step']:.0f}); the floor is {r['floor_ratio_hc']:.3f} "
                     f"x it ({r['physics_ratio_hc']:.3f} inside mj_step)")
    lines.append(f"matpg, 1 worker        {r['engine_per_step']:10.0f}  "
                 f"(inside mj_step {r['engine_physics_per_step']:.0f}; ratio "
                 f"{r['ratio']:.3f}: the floor's over matpg's)")
    if r.get("c_per_step") is not None:
        lines.append(f"C loop                 {r['c_per_step']:10.0f}  (inside mj_step "
                     f"{r['c_physics_per_step']:.0f}; ratio_c {r['ratio_c']:.3f}: the C "
                     "loop's over matpg's)")
    else:
        lines.append(f"C loop: not counted ({r.get('c_note')})")
    return "\n".join(lines)


def main(argv: list[str]) -> None:
    """``python -m matpg.bench.callgrind MODE ENV KWARGS EPISODES MAX_STEPS SEED N_ROOTS SIMS``:
    play one mode's loop (under callgrind, from :func:`count_instructions`)."""
    import ast

    mode, env_id, kwargs, episodes, max_steps, seed, n_roots, sims = argv
    if mode not in MODES:
        raise SystemExit(f"mode must be one of {', '.join(MODES)}, found {mode!r}")
    steps = _play(mode, env_id, ast.literal_eval(kwargs), int(episodes), int(max_steps),
                  int(seed), int(n_roots), int(sims))
    print(f"steps {steps}")


if __name__ == "__main__":
    main(sys.argv[1:])


__all__ = [
    "MODES",
    "ValgrindUnavailable",
    "count_instructions",
    "format_instructions",
    "main",
]
