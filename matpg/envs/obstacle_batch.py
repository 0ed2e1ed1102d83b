"""The obstacle Half Cheetah on ``mujoco.batch.Batch``: the environment's episodes, batched.

Only one obstacle is in place at a time (the current section's), so each obstacle of the run
gets its own compiled model and batch (``obstacles.model.build_xml((k,))``: the cheetah, that
obstacle, and the floor plane of ``ground="plane"``): the parked obstacles of the
Gymnasium env's model, which cost kinematics and broad-phase work at every substep though
the cheetah never touches them, are not simulated at all. A simulation lives in the batch
of its current section's obstacle; when a section starts with another obstacle, its state
row (time, qpos, qvel, the solver's warm start; everything ``mujoco.batch`` carries from one
step to the next) moves to that obstacle's batch, so its trajectory is the one the single
five-obstacle model gives, bit for bit. Within a batch each simulation moves its obstacle
through per-simulation model arrays (``batch.expand``: its body's ``body_pos``, or, for world
geoms, ``geom_pos`` and the world tree's ``bvh_aabb``; ``obstacles.model.Layout``), so
episodes drawing from different obstacle lists (lexicase tasks, validation cases) share the
batches.
With ``ground="plane"``, one more model and batch holds the simulations on open ground
(``obstacles.floor``: flat, and no other part of the obstacle within reach), the cheetah and
the floor plane alone (``obstacles.model.open_ground_xml``): where the obstacle model would
make the plane's contacts only, it makes the same, without the static bodies' kinematics and
broad-phase work. A simulation moves there and back as it enters and leaves open ground, its
state row carried as between obstacles, so its trajectory is still the environment's, bit for
bit.
Observation, reward, termination and the section check are one kernel over all simulations
(``kernels.obstacle_after_step``: the operations of the ``obstacles.task`` functions the
Gymnasium env calls, in their order); the only per-simulation Python is the rare section draw.
Trajectories equal ``gymnasium.make("Obstacles/HalfCheetahObstacles-v0", ...)`` bit for bit.
"""

from __future__ import annotations

import time

import mujoco
import mujoco.batch
import numpy as np
from gymnasium.utils import seeding

from matpg import kernels
from obstacles import task
from obstacles.body import scale_xml
from obstacles.catalogue import CATALOGUE, GROUND_Z, NO_OBSTACLE, ground_catalogue, index_of
from obstacles.floor import MARGIN, OPEN, PIECES, FloorTable, arm, ground_check, set_floor
from obstacles.layout import Layout
from obstacles.model import build_xml, open_ground_xml
from obstacles.structure import feature_table

ENV_ID = "Obstacles/HalfCheetahObstacles-v0"
CARRIED = ("time", "qpos", "qvel", "qacc_warmstart", "act")
"""The state one step hands the next (ctrl aside: it is written before every step): what a
simulation's move between models copies (``act`` only where the model has actuator state)."""

_KWARGS = {"obstacles", "ordered", "catalogue", "ground", "frame_skip",
           "forward_reward_weight", "ctrl_cost_weight", "reset_noise_scale", "body",
           "observation", "capsule_inertia"}


def step_ids(batch: mujoco.batch.Batch, ids: np.ndarray, nstep: int) -> None:
    """``batch.step(ids, nstep=nstep)`` for ``ids`` that :func:`matpg.kernels.batch.partition`
    wrote: int32, contiguous, ascending, unique and in range, as ``Batch.step`` requires.

    ``Batch.step`` checks every call's ids in NumPy (``mujoco.batch._ids``) before it calls
    the C executor. The obstacle env makes one call per model and step (up to one batch per
    obstacle, and the open ground's), where that check is a measurable share of the
    engine's time (docs/performance.md). So this calls the executor directly
    (``Batch._b``, private in mujoco 4.1; a test checks it against ``Batch.step``), and
    reports a failed simulation as ``Batch.step`` does
    (``SimulationError``); where the batch has no executor attribute (another ``mujoco``
    version) it calls ``Batch.step``."""
    executor = getattr(batch, "_b", None)
    if executor is None:
        batch.step(ids, nstep=nstep)
        return
    nfail = executor.step(ids, nstep, 0)  # 0: mjSTAGE_NONE, Batch.step's default
    if nfail:
        batch._check(ids, nfail)


class _Group:
    """One compiled model of the run (the cheetah and the obstacles ``obstacles``, or with
    ``open_ground`` the cheetah and the floor plane alone) and its batch of ``n_sims``
    slots; slot ``i`` is simulation ``i`` while it lives here."""

    def __init__(self, obstacles: tuple, catalogue, plane: bool, body, n_sims: int,
                 nthread: int, open_ground: bool = False, capsule_inertia: str = "exact"):
        self.obstacles = obstacles
        xml = (open_ground_xml(capsule_inertia) if open_ground else
               build_xml(obstacles, catalogue, floor=plane, capsule_inertia=capsule_inertia))
        self.model = mujoco.MjModel.from_xml_string(scale_xml(xml, body))
        self.layout = None if open_ground else Layout.from_model(self.model, catalogue=catalogue)
        if self.layout is not None:
            self.layout.check(obstacles)
            if plane:
                arm(self.model, self.layout)
        self.batch = mujoco.batch.Batch(self.model, n_sims, nthread=nthread)
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        # The state rows a move between batches copies (CARRIED).
        self.carried = [self.batch.bind(f) for f in CARRIED if f != "act" or self.model.na]
        # Per-simulation obstacle positions (obstacles.model.Layout.fields: body_pos, or
        # geom_pos and bvh_aabb when the obstacles are world geoms).
        fields = () if self.layout is None else self.layout.fields
        self.placed = {name: self.batch.expand(name) for name in fields}
        self.conaffinity = (self.batch.expand("geom_conaffinity")
                            if plane and self.layout is not None else None)


def _rng_state(rng: np.random.Generator) -> tuple:
    """A generator's bit generator kind and state (a copy, cheaper than a deepcopy of the
    generator)."""
    return type(rng.bit_generator), rng.bit_generator.state


def _rng_from(state: tuple) -> np.random.Generator:
    """A new generator in a :func:`_rng_state` state: it draws what the original would."""
    kind, values = state
    bits = kind(0)
    bits.state = values
    return np.random.Generator(bits)


def _read_only(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.flags.writeable = False
    return view


class ObstacleBatchEnv:
    """``n_sims`` obstacle Half Cheetahs stepped together (see module docstring).

    Args:
        spec: ``matpg.envs.batch.EnvSpec`` of ``Obstacles/HalfCheetahObstacles-v0``; its kwargs
            are the environment's (obstacles, ordered, catalogue, ground, frame_skip,
            forward_reward_weight, ctrl_cost_weight, reset_noise_scale, body, observation,
            capsule_inertia).
        n_sims: simulation slots.
        nthread: MuJoCo batch threads (1 per worker process).
        split: one model per obstacle (the default); False: one model with every obstacle
            of the list, as the Gymnasium env (same trajectories, slower; for comparisons).

    Attributes:
        catalogue: the obstacles by index (``kwargs['catalogue']``, default the built-in
            ones).
        qpos, qvel: ``(n_sims, nq)`` and ``(n_sims, nv)`` float64, read-only: each
            simulation's state after its last step or reset (:meth:`set_state` writes it).
        groups: the compiled models and their batches; ``home[i]`` is simulation ``i``'s.
        open_group: with ``ground="plane"`` and ``split``, the index in ``groups`` of the
            open ground's model (the last), where simulations with ``open[i]`` step; None
            otherwise.
    """

    def __init__(self, spec, n_sims: int, nthread: int = 1, split: bool = True):
        unknown = set(spec.kwargs) - _KWARGS
        if unknown:
            raise ValueError(f"{ENV_ID}: unsupported keyword arguments {sorted(unknown)}")
        kw = spec.kwargs
        registry = tuple(kw.get("catalogue", CATALOGUE))
        self.obstacles = tuple(index_of(o, registry)
                               for o in kw.get("obstacles", range(len(registry))))
        self.ordered = bool(kw.get("ordered", False))
        self.frame_skip = int(kw.get("frame_skip", 5))
        self.forward_weight = float(kw.get("forward_reward_weight", 1.0))
        self.ctrl_weight = float(kw.get("ctrl_cost_weight", 0.0))
        self.noise = float(kw.get("reset_noise_scale", 0.1))
        # What is observed of the obstacle (obstacles.task.OBSERVATIONS): its index in
        # column 17, its structural features after the distance (the registry's, as the env
        # makes them), or both. The kernel takes whether the index is observed and the
        # feature columns it writes (none for the default layout; a writable copy).
        self.observation = task.check_observation(kw.get("observation", "index"))
        self.structure = feature_table(registry)
        self._with_index = self.observation != "structure"
        columns = 0 if self.observation == "index" else self.structure.shape[1]
        self._features = np.array(self.structure[:, :columns])
        ground = kw.get("ground", "reference")
        catalogue = ground_catalogue(registry, ground)
        self.catalogue = registry
        plane = ground == "plane"
        distinct = tuple(sorted(set(self.obstacles)))
        lists = [(k,) for k in distinct] if split and len(distinct) > 1 else [distinct]
        capsules = kw.get("capsule_inertia", "exact")  # checked by build_xml
        self.groups = [_Group(o, catalogue, plane, kw.get("body"), n_sims, nthread,
                              capsule_inertia=capsules) for o in lists]
        # ground="plane", one model per obstacle: the open ground's model comes last.
        self.open_group = len(self.groups) if plane and split else None
        if self.open_group is not None:
            self.groups.append(_Group((), catalogue, plane, kw.get("body"), n_sims, nthread,
                                      open_ground=True, capsule_inertia=capsules))
        # group_of[k]: the group of catalogue obstacle k (-1 at [-1]: no obstacle, the flat
        # ground of an obstacle-free run, which has one group).
        self.group_of = np.full(len(registry) + 1, -1, dtype=np.int64)
        for g, group in enumerate(self.groups):
            self.group_of[list(group.obstacles)] = g
        self.home = np.zeros(n_sims, dtype=np.int64)
        # visited[g, i]: simulation i's episode has stepped in group g (a reset clears
        # every batch it used, warning counters included).
        self._visited = np.zeros((len(self.groups), n_sims), dtype=bool)
        self.model = self.groups[0].model  # the cheetah's sizes, timestep and qpos0
        self.dt = self.model.opt.timestep * self.frame_skip
        # ground="plane": whether each simulation steps on the floor plane (obstacles.floor).
        self.floor = FloorTable.build(self.model, catalogue, self.dt) if plane else None
        self.flat = np.zeros(n_sims, dtype=bool)
        self.open = np.zeros(n_sims, dtype=bool)  # on open ground (lives in open_group)
        self._switched = np.zeros(n_sims, dtype=bool)
        self.n_sims = n_sims
        self.n_obs = task.observation_size(self.observation)
        self.n_actions = self.model.nu
        self.max_steps = spec.max_steps
        self.physics_seconds = 0.0  # seconds in the batches' steps so far (wall time)
        self.init_qpos = self.model.qpos0.copy()
        self.init_qvel = np.zeros(self.model.nv)
        if len(self.groups) == 1:  # the batch's own live arrays
            self._qpos, self._qvel = self.groups[0].qpos, self.groups[0].qvel
        else:  # gathered from each simulation's batch after every call
            self._qpos = np.zeros((n_sims, self.model.nq))
            self._qvel = np.zeros((n_sims, self.model.nv))
        self.qpos, self.qvel = _read_only(self._qpos), _read_only(self._qvel)
        self.section = np.zeros(n_sims, dtype=np.int64)
        self.index = np.full(n_sims, -1, dtype=np.int64)
        self.centre = np.zeros(n_sims)
        self.rngs: list = [None] * n_sims
        self.lists: list = [self.obstacles] * n_sims
        self._obs = np.zeros((n_sims, self.n_obs))
        self._all = np.ones(n_sims, dtype=bool)
        # Per step, the simulations each group steps (kernels.partition).
        self._group_ids = np.zeros((len(self.groups), n_sims), dtype=np.int32)
        self._group_counts = np.zeros(len(self.groups), dtype=np.int64)

    def _check(self, episode: tuple) -> None:
        # An empty list needs the flat ground, which only an obstacle-free run's model has.
        if not set(episode) <= set(self.obstacles) or (not episode and self.obstacles):
            raise ValueError(f"obstacles {list(episode)} are not all in this environment's "
                             f"list {list(self.obstacles)}")

    def _gather(self, g: int, ids: np.ndarray) -> None:
        if len(self.groups) > 1:
            group = self.groups[g]
            kernels.copy_rows(ids, group.qpos, self._qpos)
            kernels.copy_rows(ids, group.qvel, self._qvel)

    def _move(self, sim: int, to: int) -> None:
        """Carry simulation ``sim``'s state row to group ``to``'s batch (its floor too)."""
        src, dst = self.groups[self.home[sim]], self.groups[to]
        for a, b in zip(src.carried, dst.carried, strict=True):
            b[sim] = a[sim]
        self.home[sim] = to
        self._visited[to, sim] = True
        if dst.conaffinity is not None:
            set_floor(dst.conaffinity, dst.layout, self.flat, ids=np.array([sim]))

    def section_groups(self) -> np.ndarray:
        """``(n_sims,)`` int64: the group of each simulation's current section (its
        obstacle's model, where its obstacle is placed and its floor switched)."""
        return np.maximum(self.group_of[self.index], 0)

    def _settle(self, sims: np.ndarray) -> None:
        """After a floor decision or a section change: write the floor of simulations
        ``sims`` (bool mask) into their section's group, and move each onto the open
        ground's model or back to its section's as ``open`` says."""
        sections = self.section_groups()
        for g, group in enumerate(self.groups):
            here = sims & (sections == g)
            if group.conaffinity is not None and here.any():
                set_floor(group.conaffinity, group.layout, self.flat, ids=here)
        if self.open_group is not None:
            wanted = np.where(self.open, self.open_group, sections)
            for sim in np.flatnonzero(sims & (wanted != self.home)):
                self._move(sim, int(wanted[sim]))

    def _forget(self, sim: int, keep: int) -> None:
        """Before slot ``sim`` starts anew: reset its rows in every batch it stepped in but
        ``keep`` (which the caller resets), warning counters included, and forget them."""
        ids = np.array([sim])
        for other in np.flatnonzero(self._visited[:, sim]):
            if other != keep:
                self.groups[other].batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self._visited[:, sim] = False

    def reset(self, sim: int, seed: int, options: dict | None = None) -> None:
        """Start an episode in slot ``sim`` (``options={"obstacles": [...]}`` as the env)."""
        episode = self.obstacles
        if options and "obstacles" in options:
            episode = tuple(index_of(o, self.catalogue) for o in options["obstacles"])
            self._check(episode)
        rng = seeding.np_random(int(seed))[0]
        qpos, qvel, index, centre = task.reset_episode(
            rng, self.init_qpos, self.init_qvel, self.noise, episode, self.ordered)
        self.rngs[sim], self.lists[sim] = rng, episode
        self.section[sim], self.index[sim], self.centre[sim] = 0, index, centre
        g = int(self.section_groups()[sim])
        ids = np.array([sim])
        self._forget(sim, keep=g)
        self._visited[g, sim] = True
        self.home[sim] = g
        group = self.groups[g]
        task.place_obstacles(group.placed, group.layout, self.index, self.centre, ids=ids)
        ground = PIECES
        if self.floor is not None:
            ground = ground_check(self.floor, index, centre)(qpos[0], qpos[1], qvel[0])
            self.flat[sim] = ground != PIECES
            self.open[sim] = ground == OPEN
            set_floor(group.conaffinity, group.layout, self.flat, ids=ids)
        group.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        group.qpos[sim] = qpos
        group.qvel[sim] = qvel
        group.batch.forward(ids)
        self._gather(g, ids)
        if self.open_group is not None and ground == OPEN:
            self.groups[self.open_group].batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
            self._move(sim, self.open_group)
        task.observe(self.qpos[ids], self.qvel[ids], self.index[ids], self.centre[ids],
                     out=self._obs[sim:sim + 1], observation=self.observation,
                     structure=self.structure)

    def set_state(self, sim: int, qpos: np.ndarray | None = None,
                  qvel: np.ndarray | None = None) -> None:
        """Overwrite simulation ``sim``'s qpos and/or qvel before its next step (tests).

        On open ground, the simulation first goes back to its section's model (the next
        step's floor is the one decided after the last step, as in the environment)."""
        if self.open_group is not None and self.home[sim] == self.open_group:
            self.open[sim] = False
            self._move(sim, int(self.section_groups()[sim]))
        group = self.groups[self.home[sim]]
        if qpos is not None:
            group.qpos[sim] = qpos
        if qvel is not None:
            group.qvel[sim] = qvel
        self._gather(self.home[sim], np.array([sim]))

    def snapshot(self, sim: int) -> tuple:
        """Simulation ``sim``'s whole state between steps, for :meth:`restore`
        (``matpg.evaluate.prefix``): its batch and state row (``CARRIED``), its section, obstacle
        and floor, its section generator's state and its observation."""
        g = int(self.home[sim])
        return (g, [a[sim].copy() for a in self.groups[g].carried], int(self.section[sim]),
                int(self.index[sim]), float(self.centre[sim]), _rng_state(self.rngs[sim]),
                self.lists[sim], bool(self.flat[sim]), bool(self.open[sim]),
                self._obs[sim].copy())

    def restore(self, sim: int, state: tuple) -> None:
        """Put a :meth:`snapshot` in slot ``sim``, as :meth:`reset` starts an episode: it
        steps on as the snapshot's simulation would have, bit for bit (MuJoCo's warning
        counters start again from 0)."""
        g, rows, section, index, centre, rng, episode, flat, on_open, obs = state
        ids = np.array([sim])
        self._forget(sim, keep=g)
        self.rngs[sim], self.lists[sim] = _rng_from(rng), episode
        self.section[sim], self.index[sim], self.centre[sim] = section, index, centre
        self.flat[sim], self.open[sim] = flat, on_open
        s = int(self.section_groups()[sim])
        placed = self.groups[s]
        task.place_obstacles(placed.placed, placed.layout, self.index, self.centre, ids=ids)
        if placed.conaffinity is not None:
            set_floor(placed.conaffinity, placed.layout, self.flat, ids=ids)
        self._visited[s, sim] = True
        group = self.groups[g]
        group.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)  # kept by _forget
        for a, row in zip(group.carried, rows, strict=True):
            a[sim] = row
        self.home[sim] = g
        self._visited[g, sim] = True
        self._gather(g, ids)
        self._obs[sim] = obs

    def warnings(self, sims) -> np.ndarray:
        """``(n, mjNWARNING)`` MuJoCo warning counts of simulations ``sims``, summed over the
        batches they stepped in."""
        return sum(g.batch.warning[sims, :, 1] for g in self.groups)

    def observations(self) -> np.ndarray:
        """``(n_sims, n_obs)`` float64 current observations (19 values with the default
        ``observation``)."""
        return self._obs

    def step(self, actions: np.ndarray, active: np.ndarray | None = None):
        """Step active slots (None: all); return ``(rewards, terminated)``, ``(n_sims,)``
        float64 and bool, 0 and False for inactive slots."""
        all_active = active is None or bool(active.all())
        if active is None:
            active = self._all
        actions = np.ascontiguousarray(actions, dtype=np.float64)
        x_before = self.qpos[:, 0].copy()
        if len(self.groups) == 1:
            group = self.groups[0]
            group.ctrl[:] = actions
            t = time.perf_counter()
            if all_active:
                group.batch.step(nstep=self.frame_skip)
            else:
                group.batch.step(np.flatnonzero(active), nstep=self.frame_skip)
            self.physics_seconds += time.perf_counter() - t
        else:
            ids, counts = self._group_ids, self._group_counts
            kernels.partition(np.flatnonzero(active), self.home, ids, counts)
            for g, group in enumerate(self.groups):
                n = counts.item(g)
                if n:
                    here = ids[g, :n]
                    kernels.copy_rows(here, actions, group.ctrl)
                    t = time.perf_counter()
                    step_ids(group.batch, here, self.frame_skip)
                    self.physics_seconds += time.perf_counter() - t
                    self._gather(g, here)
        rewards = np.empty(self.n_sims)
        done = np.empty(self.n_sims, dtype=bool)
        changed = np.empty(self.n_sims, dtype=bool)
        n_changed = kernels.obstacle_after_step(
            self._qpos, self._qvel, x_before, actions, active, self.section, self.index,
            self.centre, task.SECTION_LENGTH, self.dt, self.forward_weight, self.ctrl_weight,
            task.MAX_PITCH, task.MAX_DROP, NO_OBSTACLE, self._with_index, self._features,
            self._obs, rewards, done, changed)
        if n_changed:
            x = self.qpos[:, 0]
            ids = np.flatnonzero(changed)
            for i in ids:
                task.advance_sections(x[i:i + 1], [self.rngs[i]], self.lists[i], self.ordered,
                                      self.section[i:i + 1], self.index[i:i + 1],
                                      self.centre[i:i + 1])
                to = self.group_of[self.index[i]]
                # On open ground, _settle below decides where the simulation steps next.
                if to >= 0 and to != self.home[i] and self.home[i] != self.open_group:
                    self._move(i, int(to))
            sections = self.section_groups()
            for g, group in enumerate(self.groups):
                here = changed & (sections == g)
                if here.any():
                    task.place_obstacles(group.placed, group.layout, self.index,
                                         self.centre, ids=here)
            self._obs[ids] = task.observe(self.qpos[ids], self.qvel[ids], self.index[ids],
                                          self.centre[ids], observation=self.observation,
                                          structure=self.structure)
        if self.floor is not None:
            f = self.floor
            n_switched = kernels.floor_switches(
                self._qpos, self._qvel, self.index, self.centre, active, f.intervals,
                f.parts, f.reach + MARGIN, f.window, f.torso_z0, GROUND_Z, self.flat,
                self.open, self._switched)
            if n_switched or n_changed:
                self._settle(self._switched | (changed & active))
        return rewards, done

    def episode_info(self, sim: int) -> int:
        """Sections passed in slot ``sim``'s episode."""
        return int(self.section[sim])


__all__ = [
    "ENV_ID",
    "CARRIED",
    "step_ids",
    "ObstacleBatchEnv",
]
