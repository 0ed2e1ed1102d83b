"""The SAC baseline of the paper's Fig. 7, in matpg's run-folder format.

stable-baselines3's Soft Actor-Critic (``pip install 'matpg[sac]'``).

``train_sac(cfg, out_dir)`` trains SAC on the task a tournament run of the same config
trains on (sections drawn among the trained obstacles; one obstacle: that obstacle) and
writes:

- ``config.yaml``: the resolved :class:`matpg.config.SacExperimentConfig` (its ``sac``
  section tells :func:`matpg.analysis.tables.load_runs` that the run is SAC);
- ``metrics.csv``: one row per block of ``steps_per_generation`` environment steps (a
  "generation"), with matpg's columns: ``train_min/mean/max`` (returns of the training
  episodes that ended in the block), ``env_steps`` and ``n_episodes`` (steps and episodes of
  the block, as matpg counts its roots' training episodes), ``eval_seconds`` (training time),
  ``steps_per_s``, and on validated generations ``valid_<case>``, ``valid_sections_<case>``,
  ``valid_seconds``;
- ``sac_model.zip``: the final model (``stable_baselines3.SAC.load``).

Validation follows :mod:`matpg.evolve.train`: after generation g, when ``g % validation.every ==
0`` and after the last, the deterministic policy (the actor's mean action) plays the
validation cases of a matpg run with the same seed and obstacles (each trained obstacle
alone, all of them mixed), on the same episode seeds, through matpg's batched engine. The
training episodes' seeds are matpg's too (stream ``evaluation``, one per episode), but SAC's
own randomness (network initialisation, replay sampling, exploration) is seeded by
stable-baselines3 from the run seed (``set_random_seed``, global generators). A run that is
interrupted starts over (the replay buffer is not saved); a finished one is left as it is.
"""

from __future__ import annotations

import io
import math
import time
from pathlib import Path

import numpy as np

from matpg import rng as streams
from matpg.config import (
    ConfigError,
    ExperimentConfig,
    SacExperimentConfig,
    SelectionConfig,
    config_differences,
    dump_sac_config,
    to_dict,
)
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from matpg.run_folder import (
    atomic_write_bytes,
    folder_lock,
    read_run_rows,
    remove_stale_temporaries,
    write_csv,
)

__all__ = ["SAC_COLUMNS", "SacPolicy", "require_sac", "train_sac"]

SAC_COLUMNS = ["generation", "train_min", "train_mean", "train_max", "n_roots", "env_steps",
               "n_episodes", "n_played", "sim_steps", "eval_seconds", "other_seconds",
               "steps_per_s"]
MODEL_FILE = "sac_model.zip"


def require_sac():
    """Import stable-baselines3 and torch, or say how to install them.

    Raises:
        ConfigError: The ``sac`` extra is not installed.
    """
    try:
        import stable_baselines3
        import torch
    except ImportError as e:
        raise ConfigError(f"matpg sac needs stable-baselines3 and PyTorch ({e.name} is "
                          "missing): pip install 'matpg[sac]'") from None
    return stable_baselines3, torch


class SacPolicy:
    """A trained SAC model as a batch policy for :func:`matpg.evaluate.rollout.rollout` (the actor's
    deterministic action for each observation; ``roots`` are ignored).
    """

    def __init__(self, model, n_obs: int, n_actions: int):
        self.model, self.n_obs, self.n_actions = model, n_obs, n_actions

    def act(self, roots: np.ndarray, observations: np.ndarray) -> np.ndarray:
        """``(n, n_actions)`` float64 actions in [-1, 1] for ``(n, n_obs)`` observations."""
        actions, _ = self.model.predict(np.asarray(observations, np.float32),
                                        deterministic=True)
        return np.asarray(actions, dtype=np.float64).reshape(len(observations), self.n_actions)


def _episode_wrapper(env, seed: int):
    """The training env with matpg's episode seeds and a record of finished episodes."""
    import gymnasium as gym

    class EpisodeRecorder(gym.Wrapper):
        """Episode k is reset with seed ``episode_seeds(seed, "evaluation", k, 1, 1)``
        (whatever seed the learner asks for); finished episodes are kept as (return,
        length, sections passed).
        """

        def __init__(self, inner, run_seed: int):
            super().__init__(inner)
            self.run_seed = run_seed
            self.k, self.steps, self.finished = 0, 0, []
            self._return, self._length, self._max_x = 0.0, 0, 0.0

        def reset(self, *, seed=None, options=None):
            s = int(streams.episode_seeds(self.run_seed, "evaluation", self.k, 1, 1)[0, 0])
            self.k += 1
            self._return, self._length = 0.0, 0
            obs, info = self.env.reset(seed=s, options=options)
            self._max_x = float(self.env.unwrapped.data.qpos[0])
            return obs, info

        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(action)
            self._return += float(reward)
            self._length += 1
            self.steps += 1
            self._max_x = max(self._max_x, float(self.env.unwrapped.data.qpos[0]))
            if terminated or truncated:
                # The obstacle env counts sections; on the plain env, the 10 m passed.
                sections = info.get("sections_passed", max(int(self._max_x // 10.0), 0))
                self.finished.append((self._return, self._length, int(sections)))
            return obs, reward, terminated, truncated, info

    return EpisodeRecorder(env, seed)


def _cases(cfg: SacExperimentConfig):
    """matpg's training task and validation cases for this env and obstacles."""
    from matpg.evolve.train import make_tasks

    mirror = ExperimentConfig(name=cfg.name, seed=cfg.seed, env=cfg.env,
                              selection=SelectionConfig(method="tournament"),
                              validation=cfg.validation)
    return make_tasks(mirror)


def _validate(cfg: SacExperimentConfig, spec, cases, policy) -> dict:
    """The validation row: best (the only) agent's mean score and sections per case."""
    from matpg.envs.batch import make_batch_env

    n_ep = cfg.validation.episodes
    seeds = streams.episode_seeds(cfg.seed, "validation", 0, len(cases), n_ep)
    jobs = Jobs(np.zeros(len(cases) * n_ep, np.int32), seeds.ravel().astype(np.int64),
                np.repeat(np.arange(len(cases), dtype=np.int32), n_ep),
                np.full(len(cases) * n_ep, -1, np.int32))
    env = make_batch_env(spec, min(len(jobs), 64), cfg.env.backend)
    if not hasattr(env, "episode_info"):
        from matpg.evaluate.retest import SectionCounter

        env = SectionCounter(env)
    res = rollout(env, policy, jobs, [c.options for c in cases])
    row = {}
    for ci, case in enumerate(cases):
        sl = slice(ci * n_ep, (ci + 1) * n_ep)
        row[f"valid_{case.name}"] = float(res.returns[sl].mean())
        row[f"valid_sections_{case.name}"] = float(res.info[sl].mean())
    return row


def _finished(cfg: SacExperimentConfig, out: Path, text: str) -> bool:
    """Whether ``out`` holds this run finished; raise if it holds another run."""
    import yaml

    cfg_path = out / "config.yaml"
    if not cfg_path.is_file():
        return False
    try:
        old = yaml.safe_load(cfg_path.read_text())
    except yaml.YAMLError:
        old = None
    if isinstance(old, dict):
        diffs = config_differences(old, to_dict(cfg))
        if diffs:
            key, there, here = diffs[0]
            raise ConfigError(f"{out}: holds a run with another configuration ({key}: "
                              f"{there!r} there, {here!r} here); use another --out")
    rows = read_run_rows(out / "metrics.csv") if (out / "metrics.csv").is_file() else []
    return (out / MODEL_FILE).is_file() and len(rows) == cfg.generations


def train_sac(cfg: SacExperimentConfig, out_dir: str | Path, progress: bool = True) -> Path:
    """Train (or skip, when finished) one SAC run; return its folder (module docstring).

    Raises:
        ConfigError: The ``sac`` extra is missing, or the folder holds another run.
        RunFolderError: Another process uses the folder.
    """
    sb3, torch = require_sac()
    import gymnasium as gym

    from matpg.envs.batch import env_spec, make_gym

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with folder_lock(out):
        remove_stale_temporaries(out)
        text = dump_sac_config(cfg)
        if _finished(cfg, out, text):
            return out
        atomic_write_bytes(out / "config.yaml", text.encode())
        spec = env_spec(cfg)
        tasks, cases = _cases(cfg)
        torch.set_num_threads(cfg.sac.threads)
        env = _episode_wrapper(make_gym(spec), cfg.seed)
        if not isinstance(env.action_space, gym.spaces.Box):
            raise ConfigError(f"env: SAC needs a continuous action space, {cfg.env.id} has "
                              f"{env.action_space}")
        p = cfg.sac
        ent = p.ent_coef if p.ent_coef == "auto" else float(p.ent_coef)
        model = sb3.SAC("MlpPolicy", env, learning_rate=p.learning_rate,
                        buffer_size=min(p.buffer_size, cfg.total_steps),
                        learning_starts=p.learning_starts, batch_size=p.batch_size, tau=p.tau,
                        gamma=p.gamma, train_freq=p.train_freq,
                        gradient_steps=p.gradient_steps, ent_coef=ent,
                        policy_kwargs={"net_arch": list(p.net_arch)}, seed=cfg.seed,
                        device="cpu", verbose=0)
        n_obs = int(np.prod(env.observation_space.shape))
        policy = SacPolicy(model, n_obs, int(np.prod(env.action_space.shape)))
        columns = SAC_COLUMNS + [c for case in cases
                                 for c in (f"valid_{case.name}", f"valid_sections_{case.name}")]
        columns.append("valid_seconds")
        rows: list[dict] = []
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=cfg.generations, desc=cfg.name, unit="gen", dynamic_ncols=True,
                       disable=None)  # None: no bar when stderr is not a terminal
        try:
            for gen in range(cfg.generations):
                t0 = time.perf_counter()
                before, n_done = env.steps, len(env.finished)
                model.learn(total_timesteps=cfg.steps_per_generation, reset_num_timesteps=False,
                            progress_bar=False)
                seconds = time.perf_counter() - t0
                steps = env.steps - before
                finished = env.finished[n_done:]
                returns = [r for r, _, _ in finished]
                row = {"generation": gen, "n_roots": 1, "env_steps": steps,
                       "n_episodes": len(finished), "n_played": len(finished),
                       "sim_steps": steps, "eval_seconds": round(seconds, 4),
                       "other_seconds": 0.0,
                       "steps_per_s": round(steps / max(seconds, 1e-9), 1),
                       "train_min": min(returns) if returns else math.nan,
                       "train_mean": float(np.mean(returns)) if returns else math.nan,
                       "train_max": max(returns) if returns else math.nan}
                valid_seconds = 0.0
                if gen % cfg.validation.every == 0 or gen == cfg.generations - 1:
                    t_v = time.perf_counter()
                    row.update(_validate(cfg, spec, cases, policy))
                    valid_seconds = time.perf_counter() - t_v
                row["valid_seconds"] = round(valid_seconds, 4)
                rows.append(row)
                write_csv(out / "metrics.csv", rows, columns)
                if bar is not None:
                    bar.update(1)
                    if returns:
                        bar.set_postfix(mean_return=f"{row['train_mean']:.1f}")
        finally:
            if bar is not None:
                bar.close()
            env.close()
        buffer = io.BytesIO()
        model.save(buffer)
        atomic_write_bytes(out / MODEL_FILE, buffer.getvalue())
    return out
