"""Batched environments: many episodes of one task stepped together (lockstep).

A batched environment owns ``n_sims`` simulation slots. The engine (``matpg.evaluate.rollout``)
resets a slot with an episode seed, reads all observations at once, computes all actions
with one kernel call, and steps every active slot. Two implementations:

- :class:`MujocoBatchEnv` steps MuJoCo models through ``mujoco.batch.Batch`` (MuJoCo 4),
  reproducing Gymnasium's HalfCheetah-v5 bit for bit (reset noise, observation, reward),
  and the Half Cheetah of gegelati-apps (``matpg.envs.gegelati_app``), whose only
  difference is its reset noise;
- :class:`GymLockstepEnv` wraps ``n_sims`` copies of any Gymnasium environment with a
  continuous action space, for tasks without a batched implementation.

Episode randomness comes only from ``gymnasium.utils.seeding.np_random(seed)``, the
generator ``env.reset(seed=seed)`` makes, so both give the trajectories of
``gymnasium.make(env_id).reset(seed=seed)``.
"""

from __future__ import annotations

import ctypes
import functools
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.utils import seeding

from matpg import kernels
from matpg.envs.gegelati_app import MT19937_64, TASKS, HalfCheetahAppEnv, get_double

APP_HALF_CHEETAH = TASKS["half_cheetah"].env_id
"""The application's Half Cheetah (gegelati-apps), batched like HalfCheetah-v5."""


@dataclass(frozen=True)
class EnvSpec:
    """What to build: a Gymnasium id and its keyword arguments (picklable)."""

    env_id: str
    kwargs: dict[str, Any] = field(default_factory=dict)
    max_steps: int = 1000


def make_gym(spec: EnvSpec):
    """The Gymnasium environment of ``spec`` (``gymnasium.make``, ``body`` translated)."""
    import obstacles  # noqa: F401  (registers Obstacles/HalfCheetahObstacles-v0)
    from obstacles.body import gym_kwargs, quiet_settotalmass

    # gym_kwargs: HalfCheetah-v5 takes a body-size variant as a model file.
    kwargs = gym_kwargs(spec.env_id, spec.kwargs)
    quiet_settotalmass()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gym.make(spec.env_id, max_episode_steps=spec.max_steps, **kwargs)


def check_action_space(env_id: str, space) -> None:
    """Refuse an environment whose actions are not continuous (a Box): the agents' actions
    are real numbers in [-1, 1], rescaled to the box.

    Raises:
        matpg.config.ConfigError: a discrete (or other non-Box) action space, in one line.
    """
    from matpg.config import ConfigError

    if not isinstance(space, gym.spaces.Box):
        raise ConfigError(f"env.id: {env_id} has {type(space).__name__} actions ({space}); "
                          "matpg's agents need continuous (Box) actions: a MuJoCo task or a "
                          "classic-control one such as Pendulum-v1 (see docs/tasks.md)")


class GymLockstepEnv:
    """``n_sims`` Gymnasium environments stepped in lockstep (any Box action space)."""

    def __init__(self, spec: EnvSpec, n_sims: int):
        self.spec = spec
        self.envs = [make_gym(spec) for _ in range(n_sims)]
        space = self.envs[0].action_space
        check_action_space(spec.env_id, space)
        self.n_sims = n_sims
        self.n_obs = int(np.prod(self.envs[0].observation_space.shape))
        self.n_actions = int(np.prod(space.shape))
        self.max_steps = spec.max_steps
        self._low, self._high = space.low.astype(np.float64), space.high.astype(np.float64)
        # Actions are tanh outputs in [-1, 1]: passed unchanged when the space is [-1, 1].
        self._unit = bool(np.all(self._low == -1.0) and np.all(self._high == 1.0))
        self._obs = np.zeros((n_sims, self.n_obs))

    def reset(self, sim: int, seed: int, options: dict | None = None) -> None:
        """Start an episode in slot ``sim``."""
        obs, _ = self.envs[sim].reset(seed=int(seed), options=options)
        self._obs[sim] = np.asarray(obs, dtype=np.float64).ravel()

    def observations(self) -> np.ndarray:
        """``(n_sims, n_obs)`` float64 current observations (a view; do not keep)."""
        return self._obs

    def step(self, actions: np.ndarray, active: np.ndarray | None = None):
        """Step the active slots.

        Args:
            actions: ``(n_sims, n_actions)`` float64 in [-1, 1], rescaled to the action
                space's bounds.
            active: ``(n_sims,)`` bool slots to step, or None for all.

        Returns:
            ``(rewards, terminated)``: ``(n_sims,)`` float64 and bool, 0 and False for
            inactive slots.
        """
        rewards = np.zeros(self.n_sims)
        terminated = np.zeros(self.n_sims, dtype=bool)
        if self._unit:
            scaled = actions
        else:
            scaled = self._low + (actions + 1.0) * 0.5 * (self._high - self._low)
        slots = range(self.n_sims) if active is None else np.flatnonzero(active)
        for s in slots:
            obs, r, term, _, _ = self.envs[s].step(scaled[s])
            self._obs[s] = np.asarray(obs, dtype=np.float64).ravel()
            rewards[s] = r
            terminated[s] = term
        return rewards, terminated


class MujocoBatchEnv:
    """Gymnasium's HalfCheetah-v5 on ``mujoco.batch.Batch``: identical trajectories.

    Keyword arguments (from ``EnvSpec.kwargs``) as HalfCheetah-v5: forward_reward_weight,
    ctrl_cost_weight, reset_noise_scale, frame_skip, xml_file.

    The application's Half Cheetah (:data:`APP_HALF_CHEETAH`; its one keyword argument,
    ``capsule_inertia``, picks the bodies' masses: see :mod:`obstacles.mujoco210`) is the
    same model, observation and reward (weights 1 and 0.5, the squares summed left to
    right as here); its reset draws qpos + U(-0.1, 0.1) and qvel + U(0, 0.1) from a
    ``std::mt19937_64`` seeded with the episode seed, as
    :class:`matpg.envs.gegelati_app.HalfCheetahAppEnv` does.

    The batch runs on ``nthread`` threads (1 in a worker: one core per worker). Stepping
    every slot (``active=None``) takes an allocation-free path: the observation, reward
    and termination buffers are reused, so the arrays :meth:`step` and
    :meth:`observations` return are valid until the next call.

    Attributes:
        qpos, qvel, ctrl: live ``(n_sims, nq)``, ``(n_sims, nv)``, ``(n_sims, nu)``
            float64 views of the batch's state.
    """

    SUPPORTED = ("HalfCheetah-v5", APP_HALF_CHEETAH, APP_HALF_CHEETAH.split(":")[1])

    def __init__(self, spec: EnvSpec, n_sims: int, nthread: int = 1):
        import mujoco.batch

        if spec.env_id not in self.SUPPORTED:
            raise ValueError(f"no batched implementation of {spec.env_id}")
        env = make_gym(spec).unwrapped
        self.model = env.model
        self.frame_skip = env.frame_skip
        self.dt = env.dt
        if isinstance(env, HalfCheetahAppEnv):
            self.forward_weight, self.ctrl_weight = 1.0, env.CTRL_WEIGHT
            self.noise = env.NOISE
            self._app_engine: MT19937_64 | None = MT19937_64()
        else:
            self.forward_weight = env._forward_reward_weight
            self.ctrl_weight = env._ctrl_cost_weight
            self.noise = env._reset_noise_scale
            self._app_engine = None
        self.init_qpos = env.init_qpos.copy()
        self.init_qvel = env.init_qvel.copy()
        env.close()
        self.n_sims = n_sims
        self.n_actions = self.model.nu
        self.n_obs = self.model.nq - 1 + self.model.nv
        self.max_steps = spec.max_steps
        self.batch = mujoco.batch.Batch(self.model, n_sims, nthread=nthread)
        self.physics_seconds = 0.0  # seconds in Batch.step so far (wall time)
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        from matpg.envs.obstacle_batch import CARRIED

        self._carried = [self.batch.bind(f) for f in CARRIED if f != "act" or self.model.na]
        nq1 = self.model.nq - 1
        self._obs = np.zeros((n_sims, self.n_obs))
        # Views of the observation buffer and of the state, for the full-batch path.
        self._obs_qpos, self._obs_qvel = self._obs[:, :nq1], self._obs[:, nq1:]
        self._qpos_obs, self._x = self.qpos[:, 1:], self.qpos[:, 0]
        self._x_before = np.zeros(n_sims)
        self._square = np.zeros((n_sims, self.n_actions))
        self._cost = np.zeros(n_sims)
        self._rewards = np.zeros(n_sims)
        self._terminated = np.zeros(n_sims, dtype=bool)
        # kernels.half_cheetah_after sums the control cost left to right, as np.sum does
        # for fewer than 8 terms; with more, the NumPy path below is used.
        self._fused = self.n_actions < 8

    def reset(self, sim: int, seed: int, options: dict | None = None) -> None:
        """Start an episode in slot ``sim``: Gymnasium's reset noise from ``seed`` (the
        application's, for its Half Cheetah)."""
        nq, nv = self.model.nq, self.model.nv
        if self._app_engine is not None:
            engine = self._app_engine
            engine.seed(int(seed))
            qpos = np.array([float(q) + get_double(engine, -self.noise, self.noise)
                             for q in self.init_qpos])
            qvel = np.array([float(v) + get_double(engine, 0.0, self.noise)
                             for v in self.init_qvel])
        else:
            rng, _ = seeding.np_random(int(seed))
            qpos = self.init_qpos + rng.uniform(-self.noise, self.noise, size=nq)
            qvel = self.init_qvel + self.noise * rng.standard_normal(nv)
        ids = np.array([sim])
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self.qpos[sim] = qpos
        self.qvel[sim] = qvel
        self.batch.forward(ids)
        self._obs[sim, :nq - 1] = self.qpos[sim, 1:]
        self._obs[sim, nq - 1:] = self.qvel[sim]

    def warnings(self, sims) -> np.ndarray:
        """``(n, mjNWARNING)`` MuJoCo warning counts of simulations ``sims``."""
        return self.batch.warning[sims, :, 1]

    def snapshot(self, sim: int) -> tuple:
        """Slot ``sim``'s state between steps (what ``mujoco.batch`` carries from one step
        to the next, and the observation), for :meth:`restore` (``matpg.evaluate.prefix``)."""
        return [a[sim].copy() for a in self._carried], self._obs[sim].copy()

    def restore(self, sim: int, state: tuple) -> None:
        """Put a :meth:`snapshot` in slot ``sim``: it steps on as the snapshot's slot would
        have, bit for bit (MuJoCo's warning counters start again from 0)."""
        rows, obs = state
        self.batch.reset(np.array([sim]), stage=mujoco.mjtStage.mjSTAGE_NONE)
        for a, row in zip(self._carried, rows, strict=True):
            a[sim] = row
        self._obs[sim] = obs

    def observations(self) -> np.ndarray:
        """``(n_sims, n_obs)`` float64 current observations (a view; do not keep)."""
        return self._obs

    def _physics(self, ids: np.ndarray | None = None) -> None:
        """``frame_skip`` physics steps of simulations ``ids`` (None: all), their time added
        to ``physics_seconds``."""
        start = time.perf_counter()
        if ids is None:
            self.batch.step(nstep=self.frame_skip)
        else:
            self.batch.step(ids, nstep=self.frame_skip)
        self.physics_seconds += time.perf_counter() - start

    def step(self, actions: np.ndarray, active: np.ndarray | None = None):
        """Step slots by ``frame_skip`` physics steps.

        Args:
            actions: ``(n_sims, n_actions)`` float64 controls (rows of inactive slots are
                ignored).
            active: ``(n_sims,)`` bool slots to step, or None for all (the fast path).

        Returns:
            ``(rewards, terminated)``: ``(n_sims,)`` float64 and bool buffers, valid until
            the next call; 0 and False for inactive slots. HalfCheetah never terminates.
        """
        rewards = self._rewards
        if active is None and self._fused:
            # One pass over the simulations' state before and after the physics: the
            # NumPy path's calls cost 4-8 times more after a real step, whose physics
            # leaves the caches cold (README, "Later generations"). Same bits.
            kernels.half_cheetah_before(self._x, self.ctrl, actions, self._x_before)
            self._physics()
            kernels.half_cheetah_after(self.qpos, self.qvel, self._x_before, actions, self.dt,
                                       self.forward_weight, self.ctrl_weight, rewards,
                                       self._obs)
            return rewards, self._terminated
        if active is None:
            np.copyto(self._x_before, self._x)
            np.copyto(self.ctrl, actions)
            self._physics()
            # Gymnasium's order of operations: (x_after - x_before) / dt, then
            # forward_weight * velocity - ctrl_weight * sum(action ** 2).
            np.subtract(self._x, self._x_before, out=rewards)
            np.divide(rewards, self.dt, out=rewards)
            np.multiply(rewards, self.forward_weight, out=rewards)
            np.multiply(actions, actions, out=self._square)
            np.sum(self._square, axis=1, out=self._cost)
            np.multiply(self._cost, self.ctrl_weight, out=self._cost)
            np.subtract(rewards, self._cost, out=rewards)
            np.copyto(self._obs_qpos, self._qpos_obs)
            np.copyto(self._obs_qvel, self.qvel)
            return rewards, self._terminated
        ids = np.flatnonzero(active)
        x_before = self.qpos[ids, 0]
        a = actions[ids]
        self.ctrl[ids] = a
        self._physics(ids)
        velocity = (self.qpos[ids, 0] - x_before) / self.dt
        rewards.fill(0.0)
        rewards[ids] = self.forward_weight * velocity - self.ctrl_weight * np.sum(a * a, axis=1)
        self._obs[ids, :self.model.nq - 1] = self.qpos[ids, 1:]
        self._obs[ids, self.model.nq - 1:] = self.qvel[ids]
        return rewards, self._terminated


def disable_mujoco_timers() -> bool:
    """Stop MuJoCo's profiling timers in this process; return whether they could be stopped.

    The ``mujoco`` package installs a default ``mjcb_time`` callback when it is imported, so
    that ``MjData.timer`` holds durations; every substep then reads the clock at each start
    and end of its timed stages (32 clock reads a substep; its measured cost is in
    docs/performance.md). matpg never reads ``MjData.timer``. This sets the C API's ``mjcb_time`` to
    NULL, MuJoCo's own "no timer" state, through ctypes (the bindings offer no way to):
    the timers then stay at 0 and trajectories are the same bits.
    ``mujoco.set_mjcb_time(None)`` restores the default timer.
    """
    pointer = _mjcb_time()
    if pointer is not None:
        pointer.value = None
    return pointer is not None


@functools.cache
def _mjcb_time() -> ctypes.c_void_p | None:
    """The C API's ``mjcb_time`` in the ``mujoco`` package's library (None if not found)."""
    folder = Path(mujoco.__file__).parent
    for lib in sorted(folder.glob("libmujoco.so*")) + sorted(folder.glob("libmujoco*.dylib")) \
            + sorted(folder.glob("mujoco*.dll")):
        try:
            return ctypes.c_void_p.in_dll(ctypes.CDLL(str(lib)), "mjcb_time")
        except (OSError, ValueError):
            continue
    return None


def make_batch_env(spec: EnvSpec, n_sims: int, backend: str = "auto"):
    """The fastest batched implementation of ``spec`` (``backend``: auto, batch, gym, or
    single-model: the obstacle env on one model for all its obstacles, as the Gymnasium
    env, instead of one per obstacle; the same episodes, slower). MuJoCo's profiling
    timers are switched off for the process (:func:`disable_mujoco_timers`)."""
    disable_mujoco_timers()
    if backend == "gym":
        return GymLockstepEnv(spec, n_sims)
    from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv

    if spec.env_id == ENV_ID:
        return ObstacleBatchEnv(spec, n_sims, split=backend != "single-model")
    if spec.env_id in MujocoBatchEnv.SUPPORTED:
        return MujocoBatchEnv(spec, n_sims)
    if backend in ("batch", "single-model"):
        raise ValueError(f"no batched implementation of {spec.env_id}")
    return GymLockstepEnv(spec, n_sims)


def env_sizes(spec: EnvSpec) -> tuple[int, int]:
    """``(n_obs, n_actions)`` of an environment.

    Raises:
        matpg.config.ConfigError: actions that are not continuous
            (:func:`check_action_space`).
    """
    env = make_gym(spec)
    try:
        check_action_space(spec.env_id, env.action_space)
        return int(np.prod(env.observation_space.shape)), int(np.prod(env.action_space.shape))
    finally:
        env.close()


def env_spec(cfg) -> EnvSpec:
    """The environment of an ``ExperimentConfig`` (the obstacle env's model holds every
    trained obstacle; with user obstacles, its ``catalogue`` is the config's registry)."""
    kwargs = dict(cfg.env.kwargs)
    if cfg.is_obstacles:
        kwargs["obstacles"] = list(cfg.env.obstacles)
        if cfg.env.user_obstacles:
            kwargs["catalogue"] = cfg.env.catalogue
    return EnvSpec(cfg.env.id, kwargs, cfg.env.max_steps)


__all__ = ["APP_HALF_CHEETAH", "EnvSpec", "GymLockstepEnv", "MujocoBatchEnv", "check_action_space",
           "disable_mujoco_timers", "env_sizes", "env_spec", "make_batch_env", "make_gym"]
