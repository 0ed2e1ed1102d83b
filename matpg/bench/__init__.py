"""Benchmarks: matpg's throughput against plain MuJoCo loops (Python and C), callgrind
counts, and the ground model's checks.
"""

from matpg.lazy import exports

_MODULES = {
    "CLayout": "c_loop",
    "CLoop": "c_loop",
    "CLoopUnavailable": "c_loop",
    "CStart": "c_loop",
    "build": "c_loop",
    "cache_dir": "c_loop",
    "find_compiler": "c_loop",
    "mujoco_paths": "c_loop",
    "write_episodes": "c_loop",
    "MODES": "callgrind",
    "ValgrindUnavailable": "callgrind",
    "count_instructions": "callgrind",
    "format_instructions": "callgrind",
    "main": "callgrind",
    "ALPHA": "ground_check",
    "compare_grounds": "ground_check",
    "comparison_markdown": "ground_check",
    "play_grounds": "ground_check",
    "BenchEnv": "loops",
    "bench_env": "loops",
    "bench_jobs": "loops",
    "maple_population": "loops",
    "register_bench_env": "loops",
    "format_bench": "throughput",
    "run_bench": "throughput",
}
__all__ = sorted(_MODULES)
__getattr__, __dir__ = exports(__name__, _MODULES)
