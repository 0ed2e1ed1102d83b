"""Half Cheetah with obstacles (Gymnasium MuJoCo environment)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from gymnasium import utils
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.spaces import Box

from obstacles import task
from obstacles.body import scale_xml
from obstacles.catalogue import (
    CATALOGUE,
    Obstacle,
    ground_catalogue,
    index_of,
    obstacles_from_data,
    read_obstacle_file,
)
from obstacles.floor import FloorTable, arm, flat_check, set_floor
from obstacles.layout import Layout
from obstacles.model import asset_path, build_xml
from obstacles.mujoco210 import check_capsule_inertia
from obstacles.structure import FEATURES, feature_table

__all__ = ["DEFAULT_CAMERA_CONFIG", "HalfCheetahObstaclesEnv"]

DEFAULT_CAMERA_CONFIG = {"distance": 4.0}
"""Free-camera settings, used only with ``camera_id=-1`` (the default camera is ``"track"``)."""


class HalfCheetahObstaclesEnv(MujocoEnv, utils.EzPickle):
    r"""Gymnasium's Half Cheetah running through a sequence of obstacles.

    ## Description

    The HalfCheetah-v5 robot (6 actuated hinges, timestep 0.01 s, frame skip 5) on a ground
    made of boxes (surface at z = -0.3) instead of a plane, so that gaps and holes exist.
    The track is cut into 10 m sections, section k = [10k, 10k + 10). At reset, and whenever
    the torso x first passes 10(k + 1), the next section gets an obstacle drawn uniformly with
    replacement from `obstacles` (or the next one of the list with `ordered=True`), centred
    at c ~ U(10k + 4, 10k + 5). The obstacle brings its own ground pieces; the previous
    section's obstacle is parked away. Obstacles (indices into `catalogue`): 0 Wall (box 0.5
    m high), 1 Down (cylinder above a 0.4 m tunnel), 2 Jump (10 degree ramp before a gap),
    3 Stairs (two steps between holes), 4 Maze (pit behind a wall, exit up a 20 degree slope),
    then those of `obstacle_file` (5, 6, ...). With `obstacles=()` the ground is flat and the
    observed obstacle index is -1.

    ## Action Space

    `Box(-1, 1, (6,), float32)`: torques of the hinges, as in HalfCheetah-v5.

    | Num | Action                       | Min | Max | Name (XML) | Joint | Type (Unit)  |
    | --- | ---------------------------- | --- | --- | ---------- | ----- | ------------ |
    | 0   | Torque on the back thigh     | -1  | 1   | bthigh     | hinge | torque (N m) |
    | 1   | Torque on the back shin      | -1  | 1   | bshin      | hinge | torque (N m) |
    | 2   | Torque on the back foot      | -1  | 1   | bfoot      | hinge | torque (N m) |
    | 3   | Torque on the front thigh    | -1  | 1   | fthigh     | hinge | torque (N m) |
    | 4   | Torque on the front shin     | -1  | 1   | fshin      | hinge | torque (N m) |
    | 5   | Torque on the front foot     | -1  | 1   | ffoot      | hinge | torque (N m) |

    Gears 120, 90, 60, 120, 60, 30.

    ## Observation Space

    `Box(-inf, inf, (19,), float64)` with the default `observation="index"`:

    | Num   | Observation                                   | Source             | Unit          |
    | ----- | --------------------------------------------- | ------------------ | ------------- |
    | 0     | z of the torso (relative to its start, 0.7 m) | qpos[1] (rootz)    | m             |
    | 1     | pitch of the torso                            | qpos[2] (rooty)    | rad           |
    | 2-7   | angles of bthigh, bshin, bfoot, fthigh, fshin, ffoot | qpos[3:9]   | rad           |
    | 8     | x velocity of the torso                       | qvel[0] (rootx)    | m/s           |
    | 9     | z velocity of the torso                       | qvel[1] (rootz)    | m/s           |
    | 10    | angular velocity of the torso                 | qvel[2] (rooty)    | rad/s         |
    | 11-16 | angular velocities of the six hinges          | qvel[3:9]          | rad/s         |
    | 17    | obstacle index of the current section (-1: none) | catalogue index | -             |
    | 18    | obstacle centre c minus torso x (0 with none) | c - qpos[0]        | m             |

    The torso x (`qpos[0]`) is not observed; `info["x_position"]` reports it. The distance is
    signed: negative once the centre is passed.

    With `observation="structure"` (22 values) the index is left out and the obstacle's four
    structural features follow the distance; with `observation="both"` (23 values) they follow
    the default 19. The features, measured once per obstacle kind from its geoms
    (`obstacles.structure`; 0 with no obstacle), in metres relative to the ground surface:

    | Num (structure, both) | Observation                                           |
    | --------------------- | ----------------------------------------------------- |
    | 17, 18                | obstacle centre c minus torso x (0 with none)         |
    | 18, 19                | `obstacle_height`: top of the highest standing geom   |
    | 19, 20                | `obstacle_clearance`: free space under a floating geom |
    | 20, 21                | `obstacle_depth`: depth of the lowest standing top    |
    | 21, 22                | `floor_gap`: length of x with no standing geom        |

    (`both` has the index at 17 and the distance at 18, as the default.)

    ## Rewards

    - `reward_forward` = `forward_reward_weight * (x_after - x_before) / dt` (weight 1.0);
    - `reward_ctrl` = `-ctrl_cost_weight * sum(action ** 2)` (weight 0.0; 0.1 in
      HalfCheetah-v5).

    reward = reward_forward + reward_ctrl, dt = 0.05 s.

    ## Starting State

    qpos = qpos0 + U(-s, s) (9 values), then qvel = U(0, s) (9 values), s =
    `reset_noise_scale` = 0.1 (HalfCheetah-v5 uses a normal for qvel), then the draw of
    section 0 (see :mod:`obstacles.task` for the exact order of draws).

    ## Episode End

    - Termination: the torso pitch `qpos[2]` leaves (-2.5, 2.5) (flipped over), or the torso
      is more than 5 m below its start height (`qpos[1] < -5`: fell into a gap or a hole).
    - Truncation: 1000 steps (`max_episode_steps` of the registration).

    ## Info

    Same keys at reset and step: `x_position`, `x_velocity`, `reward_forward`, `reward_ctrl`
    (zeros at reset), `obstacle` (index, -1 for none), `obstacle_centre`, `obstacle_distance`
    (as observed) and `sections_passed`.

    ## Arguments

    - `obstacles` (sequence of int or str, default `(0, 1, 2, 3, 4)`): obstacles drawn for
      the sections (indices or names).
    - `ordered` (bool, `False`): section k gets `obstacles[k % len(obstacles)]` instead of a
      random draw (centres stay random).
    - `catalogue` (tuple of `Obstacle`, `CATALOGUE`): obstacle definitions, indexed by position.
    - `obstacle_file` (str or None, `None`): a YAML file of more obstacles (docs/obstacles.md),
      indexed after `catalogue`'s (5, 6, ... after the built-in ones).
    - `xml_file` (str or None, `None`): MuJoCo model; None builds one for `obstacles` with
      `obstacles.model.build_xml`.
    - `ground` (str, `"reference"`): `"merged"` joins overlapping ground pieces (same surface,
      fewer contacts; faster, see `obstacles.catalogue.merge_ground`); `"plane"` steps on a
      plane wherever the ground within the cheetah's reach is flat (same surface; faster, see
      `obstacles.floor`).
    - `frame_skip` (int, `5`): physics steps per environment step.
    - `default_camera_config` (dict, `{"distance": 4.0}`): free camera of `render()` with
      `camera_id=-1`; the default camera is the model's `"track"` side view.
    - `forward_reward_weight` (float, `1.0`): weight of the forward reward.
    - `ctrl_cost_weight` (float, `0.0`): weight of the control cost.
    - `reset_noise_scale` (float, `0.1`): scale s of the reset noise.
    - `body` (str, mapping or None, `None`): body-size variant: `"foot,big"`, `"thigh,small"`,
      `{"shin": 1.3}`, ... (`obstacles.body`; None is the classic body).
    - `observation` (str, `"index"`): what is observed of the obstacle: `"index"` (its index,
      the paper's), `"structure"` (its structural features instead) or `"both"` (see
      Observation Space).
    - `capsule_inertia` (str, `"exact"`): the cheetah's masses and inertias: the current
      MuJoCo's (`"exact"`), or MuJoCo 2.1.0's (`"mujoco210"`: a capsule weighs and turns as
      a cylinder of half-length h + r/2), which the EuroGP runs had (`obstacles.mujoco210`).

    Other keyword arguments (`render_mode`, `width`, `height`, ...) go to `MujocoEnv`.

    ## Version History

    * v0: first version (EuroGP 2026 MATPG benchmark, geometry of gegelati-apps obs-tests).
    """

    metadata = {"render_modes": ["human", "rgb_array", "depth_array", "rgbd_tuple"]}

    def __init__(
        self,
        obstacles: Sequence[int | str] = (0, 1, 2, 3, 4),
        ordered: bool = False,
        catalogue: Sequence[Obstacle] = CATALOGUE,
        obstacle_file: str | None = None,
        xml_file: str | None = None,
        ground: str = "reference",
        frame_skip: int = 5,
        default_camera_config: dict[str, float | int] = DEFAULT_CAMERA_CONFIG,
        forward_reward_weight: float = 1.0,
        ctrl_cost_weight: float = 0.0,
        reset_noise_scale: float = 0.1,
        body: str | dict[str, float] | None = None,
        observation: str = "index",
        capsule_inertia: str = "exact",
        **kwargs: Any,
    ):
        utils.EzPickle.__init__(
            self,
            obstacles=obstacles,
            ordered=ordered,
            catalogue=catalogue,
            obstacle_file=obstacle_file,
            xml_file=xml_file,
            ground=ground,
            frame_skip=frame_skip,
            default_camera_config=default_camera_config,
            forward_reward_weight=forward_reward_weight,
            ctrl_cost_weight=ctrl_cost_weight,
            reset_noise_scale=reset_noise_scale,
            body=body,
            observation=observation,
            capsule_inertia=capsule_inertia,
            **kwargs,
        )
        self._observation = task.check_observation(observation)
        if obstacle_file is not None:
            catalogue = tuple(catalogue) + obstacles_from_data(
                read_obstacle_file(obstacle_file), str(obstacle_file),
                taken=[o.name for o in catalogue])
        # The structural features, from the registry as given (the ground option joins
        # ground pieces, not changing the surfaces): a row per obstacle, zeros at -1.
        self._structure = feature_table(catalogue)
        self._catalogue = ground_catalogue(catalogue, ground)
        self._obstacles = tuple(index_of(o, self._catalogue) for o in obstacles)
        self._ordered = bool(ordered)
        self._forward_reward_weight = forward_reward_weight
        self._ctrl_cost_weight = ctrl_cost_weight
        self._reset_noise_scale = reset_noise_scale
        # Without a file, the model is generated for this obstacle list; MujocoEnv still wants
        # an existing path, so it gets the packaged asset's and _initialize_simulation compiles
        # the generated text instead.
        self._plane = ground == "plane"
        if self._plane and xml_file is not None:
            raise ValueError("ground='plane' builds its own model: it cannot be used with xml_file")
        check_capsule_inertia(capsule_inertia)
        if capsule_inertia != "exact" and xml_file is not None:
            raise ValueError(f"capsule_inertia={capsule_inertia!r} builds its own model: it "
                             "cannot be used with xml_file")
        self._xml_text = None if xml_file is not None else build_xml(
            self._obstacles, self._catalogue, floor=self._plane,
            capsule_inertia=capsule_inertia)
        if body is not None:  # a body-size variant of the model (obstacles.body)
            text = self._xml_text if xml_file is None else Path(xml_file).read_text()
            self._xml_text = scale_xml(text, body)
        if "camera_id" not in kwargs and "camera_name" not in kwargs:
            # The model's side camera follows the cheetah; Gymnasium's free camera would stay
            # at the start.
            kwargs["camera_name"] = "track"
        MujocoEnv.__init__(
            self,
            str(asset_path()) if xml_file is None else xml_file,
            frame_skip,
            observation_space=None,
            default_camera_config=default_camera_config,
            **kwargs,
        )
        self.metadata = {
            "render_modes": ["human", "rgb_array", "depth_array", "rgbd_tuple"],
            "render_fps": int(np.round(1.0 / self.dt)),
        }
        self.observation_space = Box(low=-np.inf, high=np.inf,
                                     shape=(task.observation_size(observation),),
                                     dtype=np.float64)
        self.observation_structure = {
            "skipped_qpos": 1,
            "qpos": self.data.qpos.size - 1,
            "qvel": self.data.qvel.size,
            **({} if observation == "structure" else {"obstacle_index": 1}),
            "obstacle_distance": 1,
            **({} if observation == "index" else {name: 1 for name in FEATURES}),
        }
        self.layout = Layout.from_model(self.model, catalogue=self._catalogue)
        self.layout.check(self._obstacles)
        # Episode state, as 1-element arrays so that task.advance_sections mutates them.
        self._section = np.zeros(1, dtype=np.int64)
        first = self._obstacles[0] if self._obstacles else -1
        self._obstacle_index = np.full(1, first, dtype=np.int64)
        self._centre = np.zeros(1, dtype=np.float64)
        # ground="plane": the floor plane's table and whether it is up (obstacles.floor).
        self._floor = None
        if self._plane:
            arm(self.model, self.layout)
            self._floor = FloorTable.build(self.model, self._catalogue, self.dt)
        self._flat = np.zeros(1, dtype=bool)
        self._flat_check = None  # the current section's on_flat check (flat_check)
        # Obstacles of the current episode: the constructor's list, or reset's options.
        self._episode_obstacles = self._obstacles

    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        if self._xml_text is None:
            return super()._initialize_simulation()
        model = mujoco.MjModel.from_xml_string(self._xml_text)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    @property
    def obstacles(self) -> tuple[int, ...]:
        """Catalogue indices the sections are drawn from."""
        return self._obstacles

    @property
    def obstacle_index(self) -> int:
        """Obstacle of the current section (-1: none)."""
        return int(self._obstacle_index[0])

    @property
    def obstacle_centre(self) -> float:
        """Centre x of the current obstacle."""
        return float(self._centre[0])

    @property
    def sections_passed(self) -> int:
        """Number of section ends the torso has passed."""
        return int(self._section[0])

    def control_cost(self, action: np.ndarray) -> float:
        """``ctrl_cost_weight * sum(action ** 2)``."""
        action = np.asarray(action, dtype=np.float64)
        return float(self._ctrl_cost_weight * np.sum(np.square(action)))

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Advance 5 physics steps, then the sections; see the class docstring."""
        x_before = self.data.qpos[0]
        self.do_simulation(action, self.frame_skip)
        x_after = self.data.qpos[0]
        # Fast path: the section logic only runs when a section end was passed.
        changed = [False]
        if x_after >= task.SECTION_LENGTH * (self._section[0] + 1):
            changed = task.advance_sections(
                np.array([x_after]),
                [self.np_random],
                self._episode_obstacles,
                self._ordered,
                self._section,
                self._obstacle_index,
                self._centre,
            )
        if self._floor is not None:
            if changed[0]:  # a new section: its check
                self._flat_check = flat_check(self._floor, self.obstacle_index,
                                              self.obstacle_centre)
            qpos = self.data.qpos
            flat = self._flat_check(qpos[0], qpos[1], self.data.qvel[0])
            if flat != self._flat[0]:
                self._flat[0] = flat
                changed = [True]
        if changed[0]:
            self._place()
            if self.render_mode is not None:
                # Show the moved bodies now; the next mj_step recomputes this anyway.
                mujoco.mj_kinematics(self.model, self.data)
        observation = self._get_obs()
        reward, reward_info = self._get_rew(x_before, x_after, action)
        terminated = bool(task.terminated(self.data.qpos))
        info = self._get_info(x_after, (x_after - x_before) / self.dt, reward_info)
        if self.render_mode == "human":
            self.render()
        # truncation=False: the time limit is the TimeLimit wrapper's (max_episode_steps=1000).
        return observation, reward, terminated, False, info

    def _place(self) -> None:
        task.place_obstacles(self.layout.model_arrays(self.model), self.layout, self.obstacle_index,
                             self.obstacle_centre)
        if self._floor is not None:
            set_floor(self.model.geom_conaffinity, self.layout, self._flat[0])

    def _get_rew(self, x_before: float, x_after: float,
                 action: np.ndarray) -> tuple[float, dict[str, float]]:
        reward, forward, ctrl_cost = task.reward_terms(
            x_before, x_after, action, self.dt, self._forward_reward_weight, self._ctrl_cost_weight
        )
        return float(reward), {"reward_forward": float(forward), "reward_ctrl": -float(ctrl_cost)}

    def _get_obs(self) -> np.ndarray:
        # task.observe for one simulation, written out (the env's hot path).
        qpos = self.data.qpos
        index = self.obstacle_index
        distance = 0.0 if index == -1 else self.obstacle_centre - qpos[0]
        if self._observation == "index":
            return np.concatenate((qpos[1:9], self.data.qvel[0:9], (float(index), distance)))
        head = (distance,) if self._observation == "structure" else (float(index), distance)
        return np.concatenate((qpos[1:9], self.data.qvel[0:9], head, self._structure[index]))

    def _get_info(self, x_position: float, x_velocity: float,
                  reward_info: dict[str, float]) -> dict[str, Any]:
        index = self.obstacle_index
        return {
            "x_position": float(x_position),
            "x_velocity": float(x_velocity),
            **reward_info,
            "obstacle": index,
            "obstacle_centre": self.obstacle_centre,
            "obstacle_distance": 0.0 if index == -1 else self.obstacle_centre - float(x_position),
            "sections_passed": self.sections_passed,
        }

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode; ``options={"obstacles": [...]}`` draws this episode's sections
        from another list (indices or names), which the model must contain.

        Raises:
            ValueError: an unknown option, or an obstacle the model lacks.
        """
        options = dict(options or {})
        episode = options.pop("obstacles", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; expected 'obstacles'")
        if episode is None:
            self._episode_obstacles = self._obstacles
        else:
            self._episode_obstacles = tuple(index_of(o, self._catalogue) for o in episode)
            self.layout.check(self._episode_obstacles)
        return super().reset(seed=seed)

    def reset_model(self) -> np.ndarray:
        """Draw the start state and the obstacle of section 0 (in that order)."""
        qpos, qvel, index, centre = task.reset_episode(
            self.np_random,
            self.init_qpos,
            self.init_qvel,
            self._reset_noise_scale,
            self._episode_obstacles,
            self._ordered,
        )
        self._section[0] = 0
        self._obstacle_index[0] = index
        self._centre[0] = centre
        if self._floor is not None:
            self._flat_check = flat_check(self._floor, index, centre)
            self._flat[0] = self._flat_check(qpos[0], qpos[1], qvel[0])
        self._place()
        self.set_state(qpos, qvel)
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, Any]:
        return self._get_info(self.data.qpos[0], 0.0, {"reward_forward": 0.0, "reward_ctrl": 0.0})
