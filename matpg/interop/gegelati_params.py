"""Gegelati's parameter files (``exported_params.json``: JSON with jsoncpp comments) as matpg
configs: which settings map to which matpg key, which match matpg's fixed behaviour, and
which have no counterpart (docs/gegelati.md has the table).
"""

from __future__ import annotations

import json
from pathlib import Path

from matpg.interop.gegelati import GegelatiError
from matpg.kernels.constants import N_REGISTERS


# ---------------------------------------------------------------- parameter files
def strip_json_comments(text: str) -> str:
    """JSON text without jsoncpp's ``//`` and ``/* */`` comments (strings left alone)."""
    out, i, n = [], 0, len(text)
    while i < n:
        ch = text[i]
        if ch == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(text[i:j + 1])
            i = j + 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
        else:
            out.append(ch)
            i += 1
    return "".join(out)


def read_params(path: str | Path) -> dict:
    """The settings of an ``exported_params.json`` (Gegelati's JSON with comments), nested
    as in the file.

    Raises:
        GegelatiError: a missing file, or not a JSON object once comments are removed.
    """
    path = Path(path)
    try:
        data = json.loads(strip_json_comments(path.read_text()))
    except OSError as e:
        raise GegelatiError(f"{path}: cannot read the parameter file ({e.strerror})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise GegelatiError(f"{path}: not a Gegelati parameter file ({e})") from None
    if not isinstance(data, dict):
        raise GegelatiError(f"{path}: not a Gegelati parameter file (no JSON object)")
    return data


def flatten(params: dict, prefix: str = "") -> dict:
    """``{"mutation": {"prog": {"pAdd": 0.9}}}`` -> ``{"mutation.prog.pAdd": 0.9}``."""
    out = {}
    for k, v in params.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


# Gegelati key -> matpg dotted key (value as is).
DIRECT = {
    "archiveSize": "graph.archive_size",
    "maxNbActionsPerEval": "env.max_steps",
    "maxNbEvaluationPerPolicy": "evaluation.max_evaluations",
    "mutation.prog.initMaxProgramSize": "program.init_max_lines",
    "mutation.prog.initMinProgramSize": "program.init_min_lines",
    "mutation.prog.maxConstValue": "program.constant_high",
    "mutation.prog.minConstValue": "program.constant_low",
    "mutation.prog.maxProgramSize": "program.max_lines",
    "mutation.prog.pAdd": "program.p_add",
    "mutation.prog.pConstantMutation": "program.p_constant",
    "mutation.prog.pDelete": "program.p_delete",
    "mutation.prog.pMutate": "program.p_mutate",
    "mutation.prog.pSwap": "program.p_swap",
    "mutation.tpg.maxOutgoingEdges": "graph.max_team_edges",
    "mutation.tpg.nbActionEdgeInit": "graph.init_action_edges",
    "mutation.tpg.nbRoots": "graph.n_roots",
    "mutation.tpg.pActionEdgeAddition": "graph.p_action_edge_addition",
    "mutation.tpg.pActionEdgeDeletion": "graph.p_action_edge_deletion",
    "mutation.tpg.pChangeActionClass": "graph.p_change_action_class",
    "mutation.tpg.pEdgeAddition": "graph.p_edge_addition",
    "mutation.tpg.pEdgeDeletion": "graph.p_edge_deletion",
    "mutation.tpg.pEdgeDestinationChange": "graph.p_edge_destination_change",
    "mutation.tpg.pEdgeDestinationIsAction": "graph.p_destination_is_action",
    "mutation.tpg.pMutateActionProgram": "graph.p_action_edge_mutation",
    "mutation.tpg.pProgramMutation": "graph.p_program_mutation",
    "mutation.tpg.pSwapActionProgram": "graph.p_action_class_swap",
    "nbGenerations": "generations",
    "nbIterationsPerPolicyEvaluation": "evaluation.episodes",
    "nbIterationsPerPolicyValidation": "validation.episodes",
    "nbThreads": "evaluation.workers",
    "sizeTournament": "selection.tournament_size",
    "stepValidation": "validation.every",
}
# Gegelati key -> (the value matpg's fixed behaviour corresponds to, what matpg does).
FIXED = {
    "activationFunction": ("tanh", "matpg's action vertices always apply tanh"),
    "doValidation": (True, "matpg always validates (validation.every)"),
    "mutation.prog.pNewProgram": (0.0, "matpg never replaces a program by a new random one"),
    "mutation.tpg.forceProgramBehaviorChangeOnMutation":
        (False, "matpg only checks mutated programs against the behavioural archive"),
    "mutation.tpg.maxInitOutgoingEdges": (2, "matpg's initial teams have 2 edges"),
    "mutation.tpg.useActionProgram": (True, "matpg's action vertices have action programs"),
    "mutation.tpg.useMultiActionProgram":
        (True, "matpg's action vertices have one program per action class"),
    "nbIterationsPerJob": (1, "matpg plays each job once"),
    "nbRegisters": (N_REGISTERS, f"matpg programs have {N_REGISTERS} registers"),
}
NO_COUNTERPART = {
    "archivingProbability": "matpg records graph.archive_size executions per generation, "
                            "not each execution with a probability",
    "nbProgramConstant": "Gegelati's program constants (a data source); the GECCO runs use 2 "
                         "constants per line instead, matpg program.n_constants per program",
}


def config_from_params(params: dict, task: str | None = None) -> tuple[dict, list[str]]:
    """A matpg config mapping (``config_from_dict`` input) from a parameter file's
    settings, and one line for each setting that has no counterpart in matpg.

    ``ratioTeamsOverActions`` gives ``graph.algorithm`` (0: maple) and ``graph.team_ratio``;
    ``ratioDeletedRoots`` ``selection.survivor_fraction`` (1 - ratio);
    ``useTournamentSelection: true`` ``selection.method: tournament``;
    ``mutation.tpg.probaContextOverActionProgram`` ``graph.p_clone_action_vertex`` (1 - p:
    a touched team edge to an action vertex clones and mutates the vertex, its action
    programs, with p 1 - p, else mutates the bid program); ``teamAccessAllActions: false``
    is matpg's (a changed destination is a clone of a root action vertex). ``task``, one of
    ``matpg.envs.gegelati_app.TASKS``, sets the environment, with the capsule masses and
    inertias of MuJoCo 2.1.0 that the runs had (``capsule_inertia: mujoco210``).
    """
    from matpg.envs.gegelati_app import TASKS

    flat = flatten(params)
    data: dict = {}
    lines: list[str] = []

    def put(dotted: str, value) -> None:
        node = data
        parts = dotted.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value

    ratio = flat.get("mutation.tpg.ratioTeamsOverActions")
    for key, value in flat.items():
        if key in DIRECT:
            put(DIRECT[key], value)
        elif key in FIXED:
            wanted, what = FIXED[key]
            if value != wanted:
                lines.append(f"{key} = {json.dumps(value)}: no counterpart ({what})")
        elif key in NO_COUNTERPART:
            lines.append(f"{key} = {json.dumps(value)}: no counterpart "
                         f"({NO_COUNTERPART[key]})")
        elif key == "mutation.tpg.ratioTeamsOverActions":
            if not isinstance(value, int | float) or not 0 <= value < 1:
                lines.append(f"{key} = {json.dumps(value)}: no counterpart (matpg's team ratio "
                             "is in [0, 1))")
            else:
                put("graph.algorithm", "matpg" if value > 0 else "maple")
                if value > 0:
                    put("graph.team_ratio", float(value))
        elif key == "ratioDeletedRoots":
            put("selection.survivor_fraction", round(1.0 - float(value), 12))
        elif key == "useTournamentSelection":
            if value is True:
                put("selection.method", "tournament")
            else:
                lines.append(f"{key} = {json.dumps(value)}: no counterpart (Gegelati's simple "
                             "selection keeps the best roots; matpg selects by tournament or "
                             "lexicase)")
        elif key == "mutation.tpg.probaContextOverActionProgram":
            put("graph.p_clone_action_vertex", round(1.0 - float(value), 12))
        elif key == "mutation.tpg.teamAccessAllActions":
            if value is True and ratio not in (None, 0, 0.0):
                lines.append(f"{key} = true: no counterpart (a matpg team edge whose "
                             "destination changes goes to a clone of a root action vertex "
                             "only, Gegelati's false)")
        else:
            lines.append(f"{key} = {json.dumps(value)}: no counterpart (not a setting matpg "
                         "knows)")
    if task is not None:
        put("env.id", TASKS[task].env_id)
        put("env.kwargs.capsule_inertia", "mujoco210")
    return data, lines


__all__ = ["DIRECT", "FIXED", "NO_COUNTERPART", "config_from_params", "flatten", "read_params",
           "strip_json_comments"]
