"""Evaluation: jobs and results, lockstep rollouts, behaviour and prefix sharing,
worker processes, the pool of actors (Ray or threads), and champions' re-tests.
"""

from matpg.lazy import exports

_MODULES = {
    "ActorLost": "actors",
    "LocalActors": "actors",
    "PoolActor": "actors",
    "RayActors": "actors",
    "Jobs": "jobs",
    "NEVER": "jobs",
    "Results": "jobs",
    "actor": "jobs",
    "physics_seconds": "jobs",
    "row_actor": "jobs",
    "RayEvaluator": "pool",
    "Request": "pool",
    "SharedPool": "pool",
    "make_evaluator": "pool",
    "arrange": "prefix",
    "group_ends": "prefix",
    "shared_rollout": "prefix",
    "start_observations": "prefix",
    "HANG_ENV": "processes",
    "Evaluator": "processes",
    "Watchdog": "processes",
    "WorkerError": "processes",
    "default_workers": "processes",
    "COLUMNS": "retest",
    "MIXED": "retest",
    "PLAIN": "retest",
    "SectionCounter": "retest",
    "champion_identity": "retest",
    "find_champions": "retest",
    "parse_tests": "retest",
    "retest": "retest",
    "play": "rollout",
    "rollout": "rollout",
    "behaviour_ids": "sharing",
    "share": "sharing",
    "expand": "sharing",
}
__all__ = sorted(_MODULES)
__getattr__, __dir__ = exports(__name__, _MODULES)
