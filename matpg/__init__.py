"""matpg: Multi-Action Tangled Program Graphs and MAPLE agents for multi-task continuous
control.

The layers, each a sub-package: :mod:`matpg.kernels` (every jitted function),
:mod:`matpg.core` (programs, graph, population, policy, champions), :mod:`matpg.envs`
(batched environments), :mod:`matpg.evaluate` (rollouts, sharing, workers, the pool),
:mod:`matpg.evolve` (selection, the generation loop, studies), then the tooling:
:mod:`matpg.analysis`, :mod:`matpg.interpret` and :mod:`matpg.bench`. ``config``, ``rng``,
``run_folder`` and ``versions`` are the base every layer uses; ``cli`` is the command line.
The names below are imported on first use.
"""

from importlib import metadata

from matpg.lazy import exports

try:
    __version__ = metadata.version("matpg")
except metadata.PackageNotFoundError:  # run from a source tree that is not installed
    __version__ = "0+unknown"

_MODULES = {
    "ExperimentConfig": "config",
    "load_config": "config",
    "Population": "core.population",
    "Policy": "core.policy",
    "load_champion": "core.champion",
    "save_champion": "core.champion",
    "train": "evolve.train",
    "run_study": "evolve.study",
}
__all__ = ["__version__", *sorted(_MODULES)]
__getattr__, __dir__ = exports(__name__, _MODULES)
