"""Other systems' agents and settings: Gegelati's graph files (``.dot``) and parameter
files (``exported_params.json``), to and from matpg champions and configs.
"""

from matpg.lazy import exports

_MODULES = {
    "DIRECT": "gegelati_params",
    "FIXED": "gegelati_params",
    "LINE_SEPARATOR": "gegelati",
    "N_LINE_CONSTANTS": "gegelati",
    "N_OPERANDS": "gegelati",
    "NO_COUNTERPART": "gegelati_params",
    "DotGraph": "gegelati",
    "DotProgram": "gegelati",
    "GegelatiError": "gegelati",
    "check_task": "gegelati",
    "config_from_params": "gegelati_params",
    "dot_champion": "gegelati_champion",
    "export_dot": "gegelati_champion",
    "evaluate_agents": "gecco",
    "flatten": "gegelati_params",
    "gecco_table": "gecco",
    "logged_scores": "gecco",
    "read_log": "gecco",
    "write_report": "gecco",
    "gegelati_line": "gegelati",
    "graph_arrays": "gegelati",
    "import_dot": "gegelati_champion",
    "largest_observation": "gegelati",
    "matpg_line": "gegelati",
    "parse_dot": "gegelati",
    "read_dot": "gegelati",
    "read_params": "gegelati_params",
    "strip_json_comments": "gegelati_params",
    "task_of": "gegelati_champion",
    "to_dot": "gegelati",
}
__all__ = sorted(_MODULES)
__getattr__, __dir__ = exports(__name__, _MODULES)
