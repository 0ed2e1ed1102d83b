"""The MuJoCo tasks of gegelati-apps (the GECCO 2025 MAPLE/MATPG artifact) as Gymnasium
environments, so that the published agents can be evaluated as the application evaluates them.

The application (gegelati/gegelati-apps ``mujoco/src/mujocoEnvironment/*.cpp`` at
``1a016d5``, the GECCO-2025 submodule pin) differs from Gymnasium's versions of the same
tasks in its reset noise, some reward weights, its frame skips and, above all, its random
numbers: every reset seeds a ``std::mt19937_64`` and draws the noise with Gegelati's
``Mutator::RNG::getDouble``. Here:

- ``reset(seed=s)`` seeds the application's ``std::mt19937_64`` with ``s`` itself: ``s`` is
  the *hash seed* of ``MujocoWrapper::reset``. Validation episode ``i`` (every root, every
  generation) is ``s = VALIDATION_SEED + i``, so ``matpg evaluate --seed 6416846135168433
  --episodes 20`` plays the application's 20 validation episodes. :func:`app_seed` gives the
  hash seeds of training and testing episodes.
- :class:`MT19937_64` and :class:`MT19937` are exact ports of ``std::mt19937_64`` and
  ``std::mt19937``; :func:`get_double` is ``getDouble`` (libstdc++'s
  ``generate_canonical``); :func:`get_int32` ``getInt32`` (Gegelati's own
  ``uniform_int_distribution``); :class:`NormalDistribution` libstdc++'s
  ``std::normal_distribution`` (the inverted double pendulum's velocity noise).
- The reward an episode sums is the application's *utility* (U, the value its logs'
  ``Valid ... U_Max`` report, with the healthy bonus of hopper, walker2d, ant and
  humanoid); ``info["score"]`` is its *score* R (without the bonus, as the runs' ``-h 0``).

What cannot be the same: the application ran MuJoCo 2.1.0 (C), matpg runs the ``mujoco``
Python package (4.x; ``capsule_inertia="mujoco210"`` gives the bodies 2.1.0's capsule
masses and inertias, the one difference between the two found to matter), and
hopper/walker2d use Gymnasium's local-coordinate rewrite of the application's
global-coordinate models (MuJoCo 4 rejects ``coordinate="global"``). See
docs/gegelati.md for each task's observation, reward, termination and noise.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

from obstacles.mujoco210 import check_capsule_inertia, use_mujoco210_capsules

MASK64 = (1 << 64) - 1
MASK32 = (1 << 32) - 1
VALIDATION_SEED = 6416846135168433
"""``MujocoWrapper::reset``: in VALIDATION mode the hash seed is this plus the episode index."""
FNV_OFFSET_BASIS = 14695981039346656037
FNV_PRIME = 1099511628211
MODES = {"training": 0, "validation": 1, "testing": 2}
"""``Learn::LearningMode`` (an ``enum class`` of 4-byte ints)."""


# ---------------------------------------------------------------- random numbers
class MT19937_64:
    """``std::mt19937_64``: the 64-bit Mersenne Twister of the C++ standard (default seed
    5489); :meth:`next` is ``operator()``."""

    N, M = 312, 156
    MATRIX_A = 0xB5026F5AA96619E9
    UPPER, LOWER = 0xFFFFFFFF80000000, 0x7FFFFFFF

    def __init__(self, seed: int = 5489):
        self.seed(seed)

    def seed(self, seed: int) -> None:
        """``engine.seed(seed)`` (seed reduced to 64 bits as ``uint64_t``)."""
        mt = [seed & MASK64]
        for i in range(1, self.N):
            prev = mt[-1]
            mt.append((6364136223846793005 * (prev ^ (prev >> 62)) + i) & MASK64)
        self.mt, self.index = mt, self.N

    def _twist(self) -> None:
        mt, n, m = self.mt, self.N, self.M
        for i in range(n):
            y = (mt[i] & self.UPPER) | (mt[(i + 1) % n] & self.LOWER)
            mt[i] = mt[(i + m) % n] ^ (y >> 1) ^ (self.MATRIX_A if y & 1 else 0)
        self.index = 0

    def next(self) -> int:
        """The next output, an int in [0, 2**64)."""
        if self.index >= self.N:
            self._twist()
        y = self.mt[self.index]
        self.index += 1
        y ^= (y >> 29) & 0x5555555555555555
        y ^= (y << 17) & 0x71D67FFFEDA60000
        y ^= (y << 37) & 0xFFF7EEE000000000
        y ^= y >> 43
        return y

    max = MASK64


class MT19937:
    """``std::mt19937``: the 32-bit Mersenne Twister (default seed 5489)."""

    N, M = 624, 397
    MATRIX_A = 0x9908B0DF
    UPPER, LOWER = 0x80000000, 0x7FFFFFFF

    def __init__(self, seed: int = 5489):
        mt = [seed & MASK32]
        for i in range(1, self.N):
            prev = mt[-1]
            mt.append((1812433253 * (prev ^ (prev >> 30)) + i) & MASK32)
        self.mt, self.index = mt, self.N

    def _twist(self) -> None:
        mt, n, m = self.mt, self.N, self.M
        for i in range(n):
            y = (mt[i] & self.UPPER) | (mt[(i + 1) % n] & self.LOWER)
            mt[i] = mt[(i + m) % n] ^ (y >> 1) ^ (self.MATRIX_A if y & 1 else 0)
        self.index = 0

    def next(self) -> int:
        """The next output, an int in [0, 2**32)."""
        if self.index >= self.N:
            self._twist()
        y = self.mt[self.index]
        self.index += 1
        y ^= y >> 11
        y ^= (y << 7) & 0x9D2C5680
        y ^= (y << 15) & 0xEFC60000
        y ^= y >> 18
        return y

    max = MASK32


def generate_canonical(engine) -> float:
    """libstdc++'s ``std::generate_canonical<double, 53>`` (also what Gegelati's
    ``generate_canonical<double, size_t(-1)>`` is): one draw of a 64-bit engine, two of a
    32-bit one (the first the low part), summed in double, divided by 2**64 (or 2**64 for
    two 32-bit draws), a result of 1.0 replaced by the largest double below 1."""
    if engine.max == MASK64:
        total, scale = float(engine.next()), 18446744073709551616.0
    else:
        total = float(engine.next())
        total += float(engine.next()) * 4294967296.0
        scale = 18446744073709551616.0
    value = total / scale
    return value if value < 1.0 else math.nextafter(1.0, 0.0)


def get_double(engine: MT19937_64, low: float, high: float) -> float:
    """``Mutator::RNG::getDouble(low, high)``: ``canonical * (high - low) + low``."""
    return generate_canonical(engine) * (high - low) + low


def get_int32(engine: MT19937_64, low: int, high: int) -> int:
    """``Mutator::RNG::getInt32(low, high)`` (Gegelati 1.4's ``uniform_int_distribution`` on
    the 64-bit engine): one draw ``x``, accepted unless ``x // n == MAX // n`` while
    ``MAX % n != n - 1`` (``n = high - low + 1``, ``MAX = 2**64 - 1``), then ``x % n + low``.
    (Its ``_Bits`` is 8, not 64: it counts bytes, so one draw fills the 64 bits.)"""
    n = high - low + 1
    while True:
        x = engine.next()
        if x // n < MASK64 // n or MASK64 % n == n - 1:
            return x % n + low


class NormalDistribution:
    """libstdc++'s ``std::normal_distribution<double>(mean, stddev)`` (Marsaglia's polar
    method: each accepted pair gives ``y * m`` first, then ``x * m`` on the next call)."""

    def __init__(self, mean: float, stddev: float):
        self.mean, self.stddev = mean, stddev
        self._saved: float | None = None

    def __call__(self, engine) -> float:
        """One value drawn with ``engine``."""
        if self._saved is not None:
            value, self._saved = self._saved, None
        else:
            while True:
                x = 2.0 * generate_canonical(engine) - 1.0
                y = 2.0 * generate_canonical(engine) - 1.0
                r2 = x * x + y * y
                if not (r2 > 1.0 or r2 == 0.0):
                    break
            mult = math.sqrt(-2.0 * math.log(r2) / r2)
            self._saved = x * mult
            value = y * mult
        return value * self.stddev + self.mean


def fnv1a(data: bytes) -> int:
    """64-bit FNV-1a of ``data`` (Gegelati's ``Data::Hash``, over the value's bytes)."""
    h = FNV_OFFSET_BASIS
    for byte in data:
        h = ((h ^ byte) * FNV_PRIME) & MASK64
    return h


def hash_uint64(value: int) -> int:
    """``Data::Hash<uint64_t>()(value)``: FNV-1a of its 8 little-endian bytes."""
    return fnv1a(struct.pack("<Q", value & MASK64))


def app_seed(mode: str, seed: int = 0, iteration: int = 0) -> int:
    """The hash seed ``MujocoWrapper::reset(seed, mode, iteration)`` seeds its
    ``std::mt19937_64`` with: ``VALIDATION_SEED + iteration`` in validation, else
    ``Hash<size_t>(seed) ^ Hash<LearningMode>(mode)``. Pass it to ``reset(seed=...)``.

    Raises:
        ValueError: an unknown mode (training, validation, testing).
    """
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {', '.join(MODES)}, found {mode!r}")
    if mode == "validation":
        return VALIDATION_SEED + iteration
    return hash_uint64(seed) ^ fnv1a(struct.pack("<i", MODES[mode]))


def training_seed(generation: int, iteration: int) -> int:
    """The hash seed of training episode ``iteration`` of ``generation``: the learning
    agent's seed ``Hash(generation) ^ Hash(iteration)`` through :func:`app_seed`."""
    return app_seed("training", hash_uint64(generation) ^ hash_uint64(iteration))


# ---------------------------------------------------------------- environments
class GegelatiAppEnv(MujocoEnv, utils.EzPickle):
    """Common part of the application's tasks (``MujocoWrapper``): controls are the actions
    as given (the agents' tanh outputs, so the action space is [-1, 1] whatever the
    actuators' range; MuJoCo clamps to ``ctrlrange``), ``frame_skip`` calls of
    ``mj_step`` then ``mj_rnePostConstraint``, noise drawn qpos first then qvel.

    ``capsule_inertia="mujoco210"`` gives the bodies the capsule masses and inertias of
    MuJoCo 2.1.0, which the application ran (:mod:`obstacles.mujoco210`); the default,
    ``"exact"``, keeps the current MuJoCo's.

    Subclasses define ``XML``, ``FRAME_SKIP``, ``NOISE`` and :meth:`_observation`,
    :meth:`_step_reward`, :meth:`_terminal`, and may change :meth:`_velocity_noise`.
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array", "rgbd_tuple"]}
    XML = ""
    FRAME_SKIP = 5
    NOISE = 0.1
    N_OBS = 0

    def __init__(self, xml_file: str | None = None, render_mode: str | None = None,
                 width: int = 480, height: int = 480, capsule_inertia: str = "exact",
                 **kwargs):
        utils.EzPickle.__init__(self, xml_file, render_mode, width, height,
                                capsule_inertia, **kwargs)
        self.capsule_inertia = check_capsule_inertia(capsule_inertia)
        self._options(**kwargs)
        obs_space = spaces.Box(-np.inf, np.inf, (self.n_observations(),), np.float64)
        MujocoEnv.__init__(self, xml_file or self.XML, self.FRAME_SKIP, obs_space,
                           render_mode=render_mode, width=width, height=height)
        if self.capsule_inertia == "mujoco210":
            use_mujoco210_capsules(self.model, self.fullpath)
        self._engine = MT19937_64()

    def _options(self, **kwargs) -> None:
        if kwargs:
            raise TypeError(f"{type(self).__name__}: unknown keyword arguments "
                            f"{', '.join(sorted(kwargs))}")

    def n_observations(self) -> int:
        """Size of the observation."""
        return self.N_OBS

    def _set_action_space(self):
        nu = self.model.nu
        self.action_space = spaces.Box(-1.0, 1.0, (nu,), np.float64)
        return self.action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``seed`` is the application's hash seed (see the module
        docstring); without one, a seed is drawn from ``np_random``."""
        gym.Env.reset(self, seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        self._engine.seed(int(seed))
        qpos = [float(q) + get_double(self._engine, -self.NOISE, self.NOISE)
                for q in self.init_qpos]
        qvel = self._velocity_noise()
        mujoco.mj_resetData(self.model, self.data)
        self.set_state(np.array(qpos), np.array(qvel))
        if self.render_mode == "human":
            self.render()
        return self._observation(), {}

    def _velocity_noise(self) -> list[float]:
        return [float(v) + get_double(self._engine, 0.0, self.NOISE) for v in self.init_qvel]

    def step(self, action):
        """One step: ``(observation, utility, terminated, False, {"score": R})``."""
        a = [float(x) for x in np.asarray(action, dtype=np.float64).ravel()]
        utility, score = self._step_reward(a)
        obs = self._observation()
        if self.render_mode == "human":
            self.render()
        return obs, utility, self._terminal(obs), False, {"score": score}

    def _step_time(self) -> float:
        return self.model.opt.timestep * self.frame_skip

    def _observation(self) -> np.ndarray:
        raise NotImplementedError

    def _step_reward(self, action: list[float]) -> tuple[float, float]:
        raise NotImplementedError

    def _terminal(self, obs: np.ndarray) -> bool:
        return False


def _control_cost(weight: float, action: list[float]) -> float:
    """``control_cost``: the squares summed left to right, times the weight."""
    cost = 0.0
    for a in action:
        cost += a * a
    return weight * cost


class _Forward(GegelatiAppEnv):
    """Tasks rewarded by the torso's x velocity: (x_after - x_before) / dt * weight minus
    the control cost."""

    CTRL_WEIGHT = 0.5

    def _forward_reward(self, action: list[float]) -> float:
        x_before = float(self.data.qpos[0])
        self.do_simulation(np.array(action), self.frame_skip)
        x_velocity = (float(self.data.qpos[0]) - x_before) / self._step_time()
        return 1.0 * x_velocity - _control_cost(self.CTRL_WEIGHT, action)


class HalfCheetahAppEnv(_Forward):
    """``MujocoHalfCheetahWrapper``: observation qpos[1:] (8) + qvel (9); reward
    Δx/0.05 - 0.5·Σa²; 5 frames of 0.01 s; never terminates; qpos += U(-0.1, 0.1),
    qvel += U(0, 0.1)."""

    metadata = {**GegelatiAppEnv.metadata, "render_fps": 20}
    XML = "half_cheetah.xml"
    N_OBS = 17

    def _observation(self) -> np.ndarray:
        return np.concatenate([self.data.qpos[1:], self.data.qvel]).astype(np.float64)

    def _step_reward(self, action):
        reward = self._forward_reward(action)
        return reward, reward


class _Legged(_Forward):
    """Hopper and Walker2d: qpos[1:] + qvel clamped to ±10 (as doubles), a +1 healthy bonus
    at every step (the terminal one included), termination when unhealthy."""

    metadata = {**GegelatiAppEnv.metadata, "render_fps": 125}
    FRAME_SKIP = 4
    NOISE = 5e-3
    CTRL_WEIGHT = 1e-3
    Z_RANGE = (0.7, math.inf)
    ANGLE_RANGE = (-0.2, 0.2)
    STATE_RANGE: tuple[float, float] | None = (-100.0, 100.0)

    def _observation(self) -> np.ndarray:
        qvel = [min(max(float(v), -10.0), 10.0) if v == v else float(v)
                for v in self.data.qvel]
        return np.concatenate([self.data.qpos[1:], qvel]).astype(np.float64)

    def _step_reward(self, action):
        reward = self._forward_reward(action)
        return reward + 1.0, reward

    def _terminal(self, obs: np.ndarray) -> bool:
        z, angle = float(self.data.qpos[1]), float(self.data.qpos[2])
        healthy = self.Z_RANGE[0] < z < self.Z_RANGE[1] and \
            self.ANGLE_RANGE[0] < angle < self.ANGLE_RANGE[1]
        if self.STATE_RANGE is not None:
            low, high = self.STATE_RANGE
            healthy = healthy and all(low < s < high for s in obs)
        return not healthy


class HopperAppEnv(_Legged):
    """``MujocoHopperWrapper``: observation qpos[1:] (5) + clamped qvel (6); reward
    Δx/0.008 - 1e-3·Σa² (+1 utility bonus); 4 frames of 0.002 s; terminates when z ≤ 0.7,
    |angle| ≥ 0.2 or an observation leaves (-100, 100); qpos += U(±5e-3), qvel += U(0, 5e-3)."""

    XML = "hopper.xml"
    N_OBS = 11


class Walker2dAppEnv(_Legged):
    """``MujocoWalker2DWrapper``: observation qpos[1:] (8) + clamped qvel (9); reward as
    Hopper; terminates when z ∉ (0.8, 2) or angle ∉ (-1, 1)."""

    XML = "walker2d.xml"
    N_OBS = 17
    Z_RANGE = (0.8, 2.0)
    ANGLE_RANGE = (-1.0, 1.0)
    STATE_RANGE = None


def _finite_state(data) -> bool:
    return all(math.isfinite(q) for q in data.qpos) and all(math.isfinite(v) for v in data.qvel)


class AntAppEnv(_Forward):
    """``MujocoAntWrapper``: observation qpos[2:] (13) + qvel (14) = 27, or qpos with x, y
    (29) when ``exclude_current_positions_from_observation=False`` (the MAPLE runs'); reward
    Δx/0.05 - 0.5·Σa² (+1 utility bonus while healthy); terminates when not finite or
    qpos[2] ∉ [0.2, 1]; qpos += U(±0.1), qvel += U(0, 0.1)."""

    metadata = {**GegelatiAppEnv.metadata, "render_fps": 20}
    XML = "ant.xml"

    def _options(self, exclude_current_positions_from_observation: bool = True, **kwargs):
        self.exclude_positions = bool(exclude_current_positions_from_observation)
        super()._options(**kwargs)

    def n_observations(self) -> int:
        """27, or 29 with the torso's x and y."""
        return 27 if self.exclude_positions else 29

    def _observation(self) -> np.ndarray:
        qpos = self.data.qpos[2:] if self.exclude_positions else self.data.qpos
        return np.concatenate([qpos, self.data.qvel]).astype(np.float64)

    def _healthy(self) -> bool:
        return _finite_state(self.data) and 0.2 <= float(self.data.qpos[2]) <= 1.0

    def _step_reward(self, action):
        reward = self._forward_reward(action)
        return reward + float(self._healthy()) * 1.0, reward

    def _terminal(self, obs: np.ndarray) -> bool:
        return not self._healthy()


class HumanoidAppEnv(GegelatiAppEnv):
    """``MujocoHumanoidWrapper``: observation qpos[2:], qvel, cinert, cvel, qfrc_actuator,
    cfrc_ext (376, the world body included); controls 0.4·a; reward 1.25·Δcom_x/0.015 -
    0.1·Σ(0.4a)² (+5 utility bonus), the centre of mass from ``xpos``; terminates when not
    finite or qpos[2] ∉ [1, 2]; qpos and qvel += U(±0.01)."""

    metadata = {**GegelatiAppEnv.metadata, "render_fps": 67}
    XML = "humanoid.xml"
    NOISE = 1e-2
    N_OBS = 376

    def _velocity_noise(self) -> list[float]:
        return [float(v) + get_double(self._engine, -self.NOISE, self.NOISE)
                for v in self.init_qvel]

    def _mass_centre_x(self) -> float:
        mass_sum = weighted = 0.0
        for i in range(self.model.nbody):
            mass = float(self.model.body_mass[i])
            mass_sum += mass
            weighted += mass * float(self.data.xpos[i, 0])
        return weighted / mass_sum

    def _observation(self) -> np.ndarray:
        d = self.data
        return np.concatenate([d.qpos[2:], d.qvel, d.cinert.ravel(), d.cvel.ravel(),
                               d.qfrc_actuator, d.cfrc_ext.ravel()]).astype(np.float64)

    def _step_reward(self, action):
        scaled = [a * 0.4 for a in action]
        before = self._mass_centre_x()
        self.do_simulation(np.array(scaled), self.frame_skip)
        velocity = (self._mass_centre_x() - before) / self._step_time()
        reward = 1.25 * velocity - _control_cost(0.1, scaled)
        return reward + 5.0, reward

    def _terminal(self, obs: np.ndarray) -> bool:
        return not (_finite_state(self.data) and 1.0 <= float(self.data.qpos[2]) <= 2.0)


class InvertedDoublePendulumAppEnv(GegelatiAppEnv):
    """``MujocoDoublePendulumWrapper``: observation qpos[0], sin q1, sin q2, cos q1, cos q2,
    qvel and qfrc_constraint clipped to ±10 (11); reward 10 - (0.01x² + (y-2)²) -
    (1e-3·v1² + 5e-3·v2²) from the tip after the step; terminates when y ≤ 1 or not
    finite; qpos += U(±5e-3), qvel += N(0, 5e-3) from a ``std::mt19937`` seeded with
    ``getInt32(0, 10000000)``."""

    metadata = {**GegelatiAppEnv.metadata, "render_fps": 20}
    XML = "inverted_double_pendulum.xml"
    NOISE = 5e-3
    N_OBS = 11

    def _velocity_noise(self) -> list[float]:
        generator = MT19937(get_int32(self._engine, 0, 10000000))
        normal = NormalDistribution(0.0, self.NOISE)
        return [float(v) + normal(generator) for v in self.init_qvel]

    def _observation(self) -> np.ndarray:
        q, v, f = self.data.qpos, self.data.qvel, self.data.qfrc_constraint

        def clip(x):
            return max(min(float(x), 10.0), -10.0) if x == x else float(x)

        return np.array([float(q[0]), math.sin(q[1]), math.sin(q[2]), math.cos(q[1]),
                         math.cos(q[2])] + [clip(x) for x in v[:3]] + [clip(x) for x in f[:3]],
                        dtype=np.float64)

    def _step_reward(self, action):
        self.do_simulation(np.array(action), self.frame_skip)
        x, y = float(self.data.site_xpos[0, 0]), float(self.data.site_xpos[0, 2])
        dist_penalty = 0.01 * x * x + (y - 2.0) * (y - 2.0)
        v1, v2 = float(self.data.qvel[1]), float(self.data.qvel[2])
        vel_penalty = 1e-3 * v1 * v1 + 5e-3 * v2 * v2
        reward = 10.0 - dist_penalty - vel_penalty
        return reward, reward

    def _terminal(self, obs: np.ndarray) -> bool:
        return not _finite_state(self.data) or float(self.data.site_xpos[0, 2]) <= 1.0


# ---------------------------------------------------------------- registry
@dataclass(frozen=True)
class AppTask:
    """One of the application's tasks: its name (``-u`` of the application), the
    Gymnasium id matpg configs use, sizes and the generation count of the GECCO runs."""

    name: str
    env_class: type
    short_id: str
    n_obs: int
    n_actions: int
    generations: int

    @property
    def env_id(self) -> str:
        """The id for configs: the module prefix makes ``gymnasium.make`` import this
        module (and so register the id) in any process."""
        return f"{__name__}:{self.short_id}"


TASKS = {t.name: t for t in (
    AppTask("half_cheetah", HalfCheetahAppEnv, "GegelatiApp/HalfCheetah-v0", 17, 6, 2000),
    AppTask("hopper", HopperAppEnv, "GegelatiApp/Hopper-v0", 11, 3, 2000),
    AppTask("walker2d", Walker2dAppEnv, "GegelatiApp/Walker2d-v0", 17, 6, 2000),
    AppTask("ant", AntAppEnv, "GegelatiApp/Ant-v0", 27, 8, 3000),
    AppTask("humanoid", HumanoidAppEnv, "GegelatiApp/Humanoid-v0", 376, 17, 5000),
    AppTask("inverted_double_pendulum", InvertedDoublePendulumAppEnv,
            "GegelatiApp/InvertedDoublePendulum-v0", 11, 1, 500),
)}
"""The application's tasks by name."""


def task_of_env(env_id: str) -> AppTask | None:
    """The task whose id (with or without the module prefix) is ``env_id``, else None."""
    for t in TASKS.values():
        if env_id in (t.env_id, t.short_id):
            return t
    return None


def register_tasks() -> None:
    """Register every task's short id with Gymnasium (once)."""
    for t in TASKS.values():
        if t.short_id not in gym.registry:
            gym.register(id=t.short_id, entry_point=t.env_class, max_episode_steps=1000)


register_tasks()

__all__ = ["MODES", "TASKS", "VALIDATION_SEED", "AntAppEnv", "AppTask", "GegelatiAppEnv",
           "HalfCheetahAppEnv", "HopperAppEnv", "HumanoidAppEnv",
           "InvertedDoublePendulumAppEnv", "MT19937", "MT19937_64", "NormalDistribution",
           "Walker2dAppEnv", "app_seed", "fnv1a", "generate_canonical", "get_double",
           "get_int32", "hash_uint64", "register_tasks", "task_of_env", "training_seed"]
