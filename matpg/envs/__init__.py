"""Batched environments the evaluation steps: Gymnasium's MuJoCo tasks on
``mujoco.batch`` (or in lockstep), and the obstacle Half Cheetah.
"""

from matpg.lazy import exports

_MODULES = {
    "EnvSpec": "batch",
    "env_spec": "batch",
    "GymLockstepEnv": "batch",
    "MujocoBatchEnv": "batch",
    "disable_mujoco_timers": "batch",
    "env_sizes": "batch",
    "make_batch_env": "batch",
    "make_gym": "batch",
    "ENV_ID": "obstacle_batch",
    "CARRIED": "obstacle_batch",
    "step_ids": "obstacle_batch",
    "ObstacleBatchEnv": "obstacle_batch",
}
__all__ = sorted(_MODULES)
__getattr__, __dir__ = exports(__name__, _MODULES)
