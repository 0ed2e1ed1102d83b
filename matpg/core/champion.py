"""Champion files: one agent (its root and every vertex and program it reaches) as ``.npz``.

Format (``numpy.load`` reads it; every array is plain, no pickle):

- ``program_lines (L, 10) int32``, ``program_start (P,) int64``, ``program_length (P,)
  int32``, ``program_constants (P, n_constants) float64``: the genomes (introns kept);
- ``vertex_kind (V,) int8`` (0 action vertex, 1 team), ``vertex_n_edges (V,) int32``,
  ``edge_program (V, 30) int32``, ``edge_target (V, 30) int32`` (action class or vertex);
- ``root () int``: the agent's root vertex; ``generation () int``;
- ``n_obs``, ``n_actions``: sizes; ``config_yaml``: the run's resolved config (str).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from matpg.config import ExperimentConfig, config_from_dict, dump_config
from matpg.core.population import Population, build_params
from matpg.kernels.constants import TEAM_VERTEX
from matpg.run_folder import atomic_write_npz


def reachable(pop: Population, root: int) -> np.ndarray:
    """Vertex ids reachable from ``root`` (root included), ascending."""
    g = pop.graph
    seen = {int(root)}
    stack = [int(root)]
    while stack:
        v = stack.pop()
        if g.kind[v] == TEAM_VERTEX:
            for t in g.edge_target[v, :g.n_edges[v]]:
                if int(t) not in seen:
                    seen.add(int(t))
                    stack.append(int(t))
    return np.array(sorted(seen), dtype=np.int64)


def champion_arrays(pop: Population, root: int) -> dict:
    """The sub-population of one agent as arrays, with its new ``root`` id."""
    copy = Population.from_arrays(pop.to_arrays(), pop.pp, pop.gp)
    keep = reachable(copy, root)
    remap = copy.graph.compact(keep)
    copy.score_sum[:len(keep)] = copy.score_sum[keep]
    copy.score_count[:len(keep)] = copy.score_count[keep]
    prog_remap = copy.programs.compact(copy.graph.live_programs())
    copy.graph.remap_programs(prog_remap)
    arrays = copy.to_arrays()
    for k in [k for k in arrays if k.startswith("archive_")]:
        del arrays[k]
    arrays["root"] = np.array(int(remap[root]))
    return arrays


def save_champion(path: Path, pop: Population, root: int, cfg, generation: int,
                  n_obs: int, n_actions: int) -> None:
    """Write the agent rooted at ``root`` to ``path`` (atomically)."""
    arrays = champion_arrays(pop, root)
    arrays.update(generation=np.array(generation), n_obs=np.array(n_obs),
                  n_actions=np.array(n_actions), config_yaml=np.array(dump_config(cfg)))
    atomic_write_npz(Path(path), arrays)


@dataclass(frozen=True)
class Champion:
    """A loaded agent: its population (one root), root id and the run's config."""

    population: Population
    root: int
    config_yaml: str
    generation: int
    config: ExperimentConfig

    @property
    def policy(self):
        """Compiled policy of the agent."""
        return self.population.policy()


def load_champion(path: str | Path) -> Champion:
    """Read a champion file.

    Raises:
        ValueError: if the file is not a matpg champion.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such champion file")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = dict(z)
    except Exception:  # noqa: BLE001 - any unreadable file is the same user mistake
        raise ValueError(f"{path}: not a champion file (not a readable .npz archive)") from None
    for key in ("root", "vertex_kind", "program_lines", "config_yaml", "n_obs"):
        if key not in arrays:
            raise ValueError(f"{path}: not a champion file (no {key!r} array)")
    cfg = config_from_dict(yaml.safe_load(str(arrays["config_yaml"])))
    pp, gp = build_params(cfg, int(arrays["n_obs"]), int(arrays["n_actions"]))
    pop = Population.from_arrays(arrays, pp, gp)
    return Champion(pop, int(arrays["root"]), str(arrays["config_yaml"]),
                    int(arrays["generation"]), cfg)


__all__ = ["Champion", "champion_arrays", "load_champion", "reachable", "save_champion"]
