"""The obstacle Half Cheetah on ``mujoco.batch.Batch``: the environment's episodes, batched.

One compiled model holds every obstacle of the run (``obstacles.model.build_xml``); each
simulation moves its own obstacle bodies through ``batch.expand("body_pos")``, so episodes
drawing from different obstacle lists (lexicase tasks, validation cases) share one batch.
Observation, reward, termination and the section check are one kernel over all simulations
(``kernels.obstacle_after_step``: the operations of the ``obstacles.task`` functions the
Gymnasium env calls, in their order); the only per-simulation Python is the rare section draw.
Trajectories equal ``gymnasium.make("Obstacles/HalfCheetahObstacles-v0", ...)`` bit for bit.
"""

from __future__ import annotations

import mujoco
import mujoco.batch
import numpy as np
from gymnasium.utils import seeding

from obstacles import task
from obstacles.body import scale_xml
from obstacles.catalogue import CATALOGUE, GROUND_Z, NO_OBSTACLE, ground_catalogue, index_of
from obstacles.floor import MARGIN, FloorTable, arm, on_flat_one, set_floor
from obstacles.model import Layout, build_xml

from . import kernels

ENV_ID = "Obstacles/HalfCheetahObstacles-v0"
_KWARGS = {"obstacles", "ordered", "ground", "frame_skip", "forward_reward_weight",
           "ctrl_cost_weight", "reset_noise_scale", "body"}


class ObstacleBatchEnv:
    """``n_sims`` obstacle Half Cheetahs stepped together (see module docstring).

    Args:
        spec: ``matpg.tasks.EnvSpec`` of ``Obstacles/HalfCheetahObstacles-v0``; its kwargs
            are the environment's (obstacles, ordered, ground, frame_skip,
            forward_reward_weight, ctrl_cost_weight, reset_noise_scale, body).
        n_sims: simulation slots.
        nthread: MuJoCo batch threads (1 per worker process).
    """

    def __init__(self, spec, n_sims: int, nthread: int = 1):
        unknown = set(spec.kwargs) - _KWARGS
        if unknown:
            raise ValueError(f"{ENV_ID}: unsupported keyword arguments {sorted(unknown)}")
        kw = spec.kwargs
        self.obstacles = tuple(index_of(o) for o in kw.get("obstacles", range(len(CATALOGUE))))
        self.ordered = bool(kw.get("ordered", False))
        self.frame_skip = int(kw.get("frame_skip", 5))
        self.forward_weight = float(kw.get("forward_reward_weight", 1.0))
        self.ctrl_weight = float(kw.get("ctrl_cost_weight", 0.0))
        self.noise = float(kw.get("reset_noise_scale", 0.1))
        ground = kw.get("ground", "reference")
        catalogue = ground_catalogue(CATALOGUE, ground)
        plane = ground == "plane"
        self.model = mujoco.MjModel.from_xml_string(
            scale_xml(build_xml(self.obstacles, catalogue, floor=plane), kw.get("body")))
        self.layout = Layout.from_model(self.model, catalogue=catalogue)
        self.layout.check(self.obstacles)
        if plane:
            arm(self.model, self.layout)
        self.dt = self.model.opt.timestep * self.frame_skip
        # ground="plane": whether each simulation steps on the floor plane (obstacles.floor).
        self.floor = FloorTable.build(self.model, catalogue, self.dt) if plane else None
        self.flat = np.zeros(n_sims, dtype=bool)
        self._switched = np.zeros(n_sims, dtype=bool)
        self.n_sims = n_sims
        self.n_obs = task.OBS_SIZE
        self.n_actions = self.model.nu
        self.max_steps = spec.max_steps
        self.init_qpos = self.model.qpos0.copy()
        self.init_qvel = np.zeros(self.model.nv)
        self.batch = mujoco.batch.Batch(self.model, n_sims, nthread=nthread)
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        self.body_pos = self.batch.expand("body_pos")
        self.conaffinity = self.batch.expand("geom_conaffinity") if plane else None
        self.section = np.zeros(n_sims, dtype=np.int64)
        self.index = np.full(n_sims, -1, dtype=np.int64)
        self.centre = np.zeros(n_sims)
        self.rngs: list = [None] * n_sims
        self.lists: list = [self.obstacles] * n_sims
        self._obs = np.zeros((n_sims, self.n_obs))
        self._all = np.ones(n_sims, dtype=bool)

    def reset(self, sim: int, seed: int, options: dict | None = None) -> None:
        """Start an episode in slot ``sim`` (``options={"obstacles": [...]}`` as the env)."""
        episode = self.obstacles
        if options and "obstacles" in options:
            episode = tuple(index_of(o) for o in options["obstacles"])
            self.layout.check(episode)
        rng = seeding.np_random(int(seed))[0]
        qpos, qvel, index, centre = task.reset_episode(
            rng, self.init_qpos, self.init_qvel, self.noise, episode, self.ordered)
        self.rngs[sim], self.lists[sim] = rng, episode
        self.section[sim], self.index[sim], self.centre[sim] = 0, index, centre
        ids = np.array([sim])
        task.place_obstacles(self.body_pos, self.layout, self.index, self.centre, ids=ids)
        if self.floor is not None:
            self.flat[sim] = on_flat_one(qpos[0], qpos[1], qvel[0], index, centre, self.floor)
            set_floor(self.conaffinity, self.layout, self.flat, ids=ids)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self.qpos[sim] = qpos
        self.qvel[sim] = qvel
        self.batch.forward(ids)
        task.observe(self.qpos[ids], self.qvel[ids], self.index[ids], self.centre[ids],
                     out=self._obs[sim:sim + 1])

    def observations(self) -> np.ndarray:
        """``(n_sims, 19)`` float64 current observations."""
        return self._obs

    def step(self, actions: np.ndarray, active: np.ndarray | None = None):
        """Step active slots (None: all); return ``(rewards, terminated)``, ``(n_sims,)``
        float64 and bool, 0 and False for inactive slots."""
        all_active = active is None or bool(active.all())
        if active is None:
            active = self._all
        actions = np.ascontiguousarray(actions, dtype=np.float64)
        x_before = self.qpos[:, 0].copy()
        self.ctrl[:] = actions
        if all_active:
            self.batch.step(nstep=self.frame_skip)
        else:
            self.batch.step(np.flatnonzero(active), nstep=self.frame_skip)
        rewards = np.empty(self.n_sims)
        done = np.empty(self.n_sims, dtype=bool)
        changed = np.empty(self.n_sims, dtype=bool)
        n_changed = kernels.obstacle_after_step(
            self.qpos, self.qvel, x_before, actions, active, self.section, self.index,
            self.centre, task.SECTION_LENGTH, self.dt, self.forward_weight, self.ctrl_weight,
            task.MAX_PITCH, task.MAX_DROP, NO_OBSTACLE, self._obs, rewards, done, changed)
        if n_changed:
            x = self.qpos[:, 0]
            ids = np.flatnonzero(changed)
            for i in ids:
                task.advance_sections(x[i:i + 1], [self.rngs[i]], self.lists[i], self.ordered,
                                      self.section[i:i + 1], self.index[i:i + 1],
                                      self.centre[i:i + 1])
            task.place_obstacles(self.body_pos, self.layout, self.index, self.centre,
                                 ids=changed)
            self._obs[ids] = task.observe(self.qpos[ids], self.qvel[ids], self.index[ids],
                                          self.centre[ids])
        if self.floor is not None:
            f = self.floor
            n_switched = kernels.floor_switches(
                self.qpos, self.qvel, self.index, self.centre, active, f.intervals,
                f.reach + MARGIN, f.window, f.torso_z0, GROUND_Z, self.flat, self._switched)
            if n_switched:
                set_floor(self.conaffinity, self.layout, self.flat, ids=self._switched)
        return rewards, done

    def episode_info(self, sim: int) -> int:
        """Sections passed in slot ``sim``'s episode."""
        return int(self.section[sim])
