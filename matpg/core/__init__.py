"""The representation: programs, the graph of teams and action vertices, the behavioural
archive, the population and its variation, the policy the kernels run, and champion files.
"""

from matpg.lazy import exports

_MODULES = {
    "BehaviourArchive": "archive",
    "Champion": "champion",
    "champion_arrays": "champion",
    "load_champion": "champion",
    "reachable": "champion",
    "save_champion": "champion",
    "MAX_EDGES": "graph",
    "Graph": "graph",
    "Policy": "policy",
    "GraphParams": "population",
    "build_params": "population",
    "Population": "population",
    "FIELD_WEIGHTS": "program",
    "FIELD_P": "program",
    "FIELD_CDF": "program",
    "ProgramParams": "program",
    "random_lines": "program",
    "random_line": "program",
    "random_program": "program",
    "mutate_genome": "program",
    "mutate_unique": "program",
    "ProgramPool": "program",
}
__all__ = sorted(_MODULES)
__getattr__, __dir__ = exports(__name__, _MODULES)
