"""Gegelati's graph files (``.dot``) and parameter files (``exported_params.json``).

The published MAPLE/MATPG agents of the GECCO 2025 artifact (gegelati/GECCO-2025
``logs/{algo}/{task}/out_best.{seed}.p0.{task}.dot``) were written by an unpublished
Gegelati (branch GECCO_UPDATE, still calling itself 1.4.0): see docs/gegelati.md for the
format and the evidence. :func:`read_dot` parses such a file into a :class:`DotGraph`;
:func:`dot_champion` turns it into a matpg champion (:func:`import_dot` writes the
``.npz``); :func:`to_dot` writes a matpg agent in the same format, so that importing it
back acts bit for bit like the agent.

The mapping (each point is checked against the application's code, docs/gegelati.md):

- instruction ``i`` of the file is matpg's instruction ``i`` (the same 20, in the same order:
  ``matpg.kernels.constants.INSTRUCTIONS``);
- Gegelati source 0 (registers) is matpg's ``SOURCE_REGISTERS``, source 1 (the observation)
  ``SOURCE_OBSERVATION``; locations are kept (both reduce them modulo the source's size);
- a line's two constants ``c0, c1`` (the ``I`` line's trailing comment, two per line) become
  the program's constants ``2l, 2l + 1``: the constant operands of line ``l`` address them,
  and the line's unused operand and constants are kept in its unused slots, so that a file
  read and written again is the same file;
- an action vertex ``A`` with label ``"0-2"`` has one edge per ``A -> P`` line, of the class
  in that position; a team keeps its edges in file order (ties go to the later edge in both).
"""

from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from matpg.core.graph import MAX_EDGES
from matpg.kernels.constants import (
    ACTION_VERTEX,
    LINE_WIDTH,
    N_INSTRUCTIONS,
    N_REGISTERS,
    N_SLOTS,
    OPERAND_TYPES,
    SOURCE_CONSTANTS,
    SOURCE_OBSERVATION,
    SOURCE_REGISTERS,
    TEAM_VERTEX,
)

LINE_SEPARATOR = "&#92;n"
"""What separates program lines inside an ``I`` label (an escaped backslash-n)."""
N_OPERANDS = 2
"""Operands per line: the application's instruction set has at most 2 (``getMaxNbOperands``)."""
N_LINE_CONSTANTS = 2
"""Constants per line in the GECCO files (``c0``, ``c1``)."""
N_SOURCES = 2
"""The application's data sources: 0 registers, 1 the observation (``getDataSources``)."""
ROOT_COLOUR = "#1199bb"
TEAM_COLOUR = "#66ddff"


class GegelatiError(ValueError):
    """A graph or parameter file that is malformed or that matpg cannot represent; the
    message is one line naming the file (and line) and what is wrong."""


@dataclass
class DotProgram:
    """One program of a graph file: its lines as (instruction, destination, operands
    ``[(source, location), ...]``), its per-line constants ``[(c0, c1), ...]``, and whether
    the file marks it as an action program (``label="1"``; None when the file has no mark)."""

    lines: list = field(default_factory=list)
    constants: list = field(default_factory=list)
    action: bool | None = None


@dataclass
class DotGraph:
    """A parsed graph file: vertices by name (``T12``, ``A7``) in file order with their
    edges in order, ``(program name, target vertex name)`` for a team and ``(program name,
    action class)`` for an action vertex, and the programs by name (``P5``)."""

    teams: dict = field(default_factory=dict)
    actions: dict = field(default_factory=dict)
    programs: dict = field(default_factory=dict)
    order: list = field(default_factory=list)
    """Vertex names, teams and action vertices, in file order of declaration."""
    root: str = ""
    source: str = "graph"


# ---------------------------------------------------------------- reading
_TEAM = re.compile(r'T(\d+) \[fillcolor="(#[0-9A-Fa-f]{6})"\]')
_ACTION = re.compile(r'A(\d+) \[fillcolor="#ff3366" shape=box margin=0\.03 width=0 height=0 '
                     r'label="([0-9-]*)"\]')
_PROGRAM = re.compile(r'P(\d+) \[fillcolor="#cccccc" shape=point(?: label="([01])")?\] ?'
                      r'(?://(.*))?')
_LINES = re.compile(r'I(\d+) \[shape=box style=invis label="([^"]*)"\] ?(?://(.*))?')
_LINK = re.compile(r'P(\d+) -> I(\d+)\[style=invis\]')
_TEAM_EDGE = re.compile(r'T(\d+) -> P(\d+)(?: -> ([TA])(\d+))?')
_ACTION_EDGE = re.compile(r'A(\d+) -> P(\d+)')
_RANK = re.compile(r'\{ ?rank ?= ?same.*\}')
_LINE = re.compile(r'(\d+)\|(\d+)&(.*)')
_OPERAND = re.compile(r'(\d+)\|(\d+)')
_SKIP = re.compile(r'digraph ?\{|graph ?\[.*\]|node ?\[.*\]|\}|')


def _numbers(text: str, where: str) -> list[float]:
    """The ``|``-terminated numbers of a trailing comment (``1.5|-0.25|``)."""
    text = text.strip()
    if not text:
        return []
    parts = text.split("|")
    if parts[-1].strip():
        raise GegelatiError(f"{where}: constants {text!r} do not end with '|'")
    try:
        return [float(p) for p in parts[:-1]]
    except ValueError:
        raise GegelatiError(f"{where}: constants {text!r} are not numbers") from None


def _program_lines(text: str, where: str) -> list:
    """The lines of an ``I`` label: ``[(instruction, destination, [(source, location)])]``."""
    if not text:
        return []
    if not text.endswith(LINE_SEPARATOR):
        raise GegelatiError(f"{where}: the program lines do not end with {LINE_SEPARATOR}")
    lines = []
    for k, piece in enumerate(text[:-len(LINE_SEPARATOR)].split(LINE_SEPARATOR)):
        m = _LINE.fullmatch(piece)
        if m is None:
            raise GegelatiError(f"{where}: line {k} {piece!r} is not "
                                "instruction|destination&source|location#source|location")
        instruction, destination = int(m[1]), int(m[2])
        operands = []
        for text_op in m[3].split("#"):
            op = _OPERAND.fullmatch(text_op)
            if op is None:
                raise GegelatiError(f"{where}: line {k}: operand {text_op!r} is not "
                                    "source|location")
            operands.append((int(op[1]), int(op[2])))
        if instruction >= N_INSTRUCTIONS:
            raise GegelatiError(f"{where}: line {k}: unknown instruction index {instruction} "
                                f"(the application's instructions are 0..{N_INSTRUCTIONS - 1})")
        if destination >= N_REGISTERS:
            raise GegelatiError(f"{where}: line {k}: destination register {destination} "
                                f"(there are {N_REGISTERS} registers)")
        if len(operands) != N_OPERANDS:
            raise GegelatiError(f"{where}: line {k}: {len(operands)} operands (the "
                                f"application's lines have {N_OPERANDS})")
        for source, _ in operands:
            if source >= N_SOURCES:
                raise GegelatiError(f"{where}: line {k}: data source {source} (the application "
                                    "has 0 registers and 1 observation)")
        lines.append((instruction, destination, operands))
    return lines


def parse_dot(text: str, source: str = "graph") -> DotGraph:
    """Parse the text of a Gegelati graph file (see the module docstring).

    Raises:
        GegelatiError: a line that is not part of the format, an unknown instruction, a
            bad register or data source, an edge to an undeclared vertex or program, a
            label whose classes do not match the vertex's edges, a cycle, no root or
            several.
    """
    g = DotGraph(source=source)
    declared_programs: dict[str, tuple[bool | None, str]] = {}
    program_text: dict[str, tuple[str, str | None, str]] = {}
    links: dict[str, str] = {}
    labels: dict[str, str] = {}
    action_edges: dict[str, list] = {}
    team_edges: dict[str, list] = {}
    incoming: set[str] = set()
    reused: dict[str, str] = {}
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        where = f"{source}:{number}"
        if line.startswith("//") or _SKIP.fullmatch(line) or _RANK.fullmatch(line):
            continue
        if m := _TEAM.fullmatch(line):
            name = f"T{m[1]}"
            if name not in g.teams:
                g.teams[name] = []
                g.order.append(name)
        elif m := _ACTION.fullmatch(line):
            name = f"A{m[1]}"
            if name in labels and labels[name] != m[2]:
                raise GegelatiError(f"{where}: {name} declared again with another label "
                                    f"({m[2]!r}, before {labels[name]!r})")
            if name not in labels:
                labels[name] = m[2]
                g.actions[name] = []
                g.order.append(name)
        elif m := _PROGRAM.fullmatch(line):
            name = f"P{m[1]}"
            if name in declared_programs:
                raise GegelatiError(f"{where}: program {name} declared twice")
            if (m[3] or "").strip():
                raise GegelatiError(f"{where}: program {name} has program constants "
                                    f"({m[3].strip()}): Gegelati 1.4 constants, a data source "
                                    "matpg does not have")
            declared_programs[name] = (None if m[2] is None else m[2] == "1", where)
        elif m := _LINES.fullmatch(line):
            name = f"P{m[1]}"
            if name in program_text:
                raise GegelatiError(f"{where}: program lines I{m[1]} given twice")
            program_text[name] = (m[2], m[3], where)
        elif m := _LINK.fullmatch(line):
            if m[1] != m[2]:
                raise GegelatiError(f"{where}: P{m[1]} -> I{m[2]}: a program and its lines "
                                    "share their id")
            links[f"P{m[1]}"] = where
        elif m := _TEAM_EDGE.fullmatch(line):
            team, program = f"T{m[1]}", f"P{m[2]}"
            if m[3] is None:  # Gegelati 1.4's form for a program printed before
                if program not in reused:
                    raise GegelatiError(f"{where}: {team} -> {program} names no destination "
                                        "and the program was not printed with one before")
                target = reused[program]
            else:
                target = f"{m[3]}{m[4]}"
                reused.setdefault(program, target)
            team_edges.setdefault(team, []).append((program, target, where))
            incoming.add(target)
        elif m := _ACTION_EDGE.fullmatch(line):
            action_edges.setdefault(f"A{m[1]}", []).append((f"P{m[2]}", where))
        else:
            raise GegelatiError(f"{where}: not a line of a Gegelati graph file: {line[:60]!r}")

    for name, (action, where) in declared_programs.items():
        if name not in program_text:
            raise GegelatiError(f"{where}: program {name} has no lines (no I{name[1:]} line)")
        if name not in links:
            raise GegelatiError(f"{where}: program {name} has no '{name} -> I{name[1:]}' line")
        body, comment, where_i = program_text[name]
        lines = _program_lines(body, f"{where_i}: I{name[1:]}")
        if comment is None:
            values = [0.0] * (N_LINE_CONSTANTS * len(lines))
            if any(OPERAND_TYPES[ins].max() == 2 for ins, _, _ in lines):
                raise GegelatiError(f"{where_i}: I{name[1:]} has no per-line constants (the "
                                    "trailing //c0|c1|... comment) but uses constant "
                                    "instructions")
        else:
            values = _numbers(comment, f"{where_i}: I{name[1:]}")
        if len(values) != N_LINE_CONSTANTS * len(lines):
            raise GegelatiError(f"{where_i}: I{name[1:]} has {len(values)} constants for "
                                f"{len(lines)} lines (expected {N_LINE_CONSTANTS} per line)")
        pairs = [tuple(values[k:k + N_LINE_CONSTANTS])
                 for k in range(0, len(values), N_LINE_CONSTANTS)]
        g.programs[name] = DotProgram(lines, pairs, action)
    for name in program_text:
        if name not in declared_programs:
            raise GegelatiError(f"{program_text[name][2]}: lines I{name[1:]} of an undeclared "
                                f"program {name}")

    for team, edges in team_edges.items():
        for program, target, where in edges:
            if team not in g.teams:
                raise GegelatiError(f"{where}: edge from an undeclared team {team}")
            if target not in g.teams and target not in g.actions:
                raise GegelatiError(f"{where}: edge to an undeclared vertex {target}")
            if program not in g.programs:
                raise GegelatiError(f"{where}: edge with an undeclared program {program}")
            g.teams[team].append((program, target))
    for action, edges in action_edges.items():
        if action not in g.actions:
            raise GegelatiError(f"{edges[0][1]}: edge from an undeclared action vertex {action}")
        for program, where in edges:
            if program not in g.programs:
                raise GegelatiError(f"{where}: edge with an undeclared program {program}")
    for action, label in labels.items():
        edges = action_edges.get(action, [])
        if not edges:  # a vertex without edges: its label is its action id
            continue
        classes = label.split("-")
        if len(classes) != len(edges) or not all(c.isdigit() for c in classes):
            raise GegelatiError(f"{source}: action vertex {action} has {len(edges)} action edges "
                                f"but its label {label!r} lists {len(classes)} classes")
        g.actions[action] = [(p, int(c)) for (p, _), c in zip(edges, classes, strict=True)]

    for team, edges in g.teams.items():
        if not edges:
            raise GegelatiError(f"{source}: team {team} has no outgoing edge")
    _check_acyclic(g)
    roots = [v for v in g.order if v not in incoming]
    if len(roots) != 1:
        raise GegelatiError(f"{source}: {len(roots)} roots ({', '.join(roots[:5]) or 'none'}); "
                            "a file of one agent has one vertex without incoming edges")
    g.root = roots[0]
    return g


def _check_acyclic(g: DotGraph) -> None:
    """Raise :class:`GegelatiError` naming a team on a cycle of team edges."""
    state: dict[str, int] = {}
    for start in g.teams:
        if state.get(start):
            continue
        stack = [(start, 0)]
        state[start] = 1
        while stack:
            v, i = stack.pop()
            edges = g.teams.get(v, [])
            if i < len(edges):
                stack.append((v, i + 1))
                w = edges[i][1]
                if state.get(w) == 1:
                    raise GegelatiError(f"{g.source}: the graph has a cycle through {w} "
                                        f"(edge {v} -> {edges[i][0]} -> {w})")
                if not state.get(w) and w in g.teams:
                    state[w] = 1
                    stack.append((w, 0))
            else:
                state[v] = 2


def read_dot(path: str | Path) -> DotGraph:
    """Parse a graph file (:func:`parse_dot`).

    Raises:
        GegelatiError: a missing or unreadable file, or one :func:`parse_dot` refuses.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise GegelatiError(f"{path}: cannot read the graph file "
                            f"({getattr(e, 'strerror', None) or e})") from None
    return parse_dot(text, str(path))


# ---------------------------------------------------------------- to matpg
def matpg_line(instruction: int, destination: int, operands, constant_base: int) -> np.ndarray:
    """One file line as a matpg genome line ``(10,)`` int32: value operands take the line's
    operands in order (source 0 -> registers, 1 -> observation), constant operands the
    program constants ``constant_base`` and ``constant_base + 1``; what the instruction does
    not use (its second operand, its constants) fills the remaining slots in that order."""
    mapped = [(SOURCE_REGISTERS if s == 0 else SOURCE_OBSERVATION, loc) for s, loc in operands]
    constants = [(SOURCE_CONSTANTS, constant_base + j) for j in range(N_LINE_CONSTANTS)]
    kinds = OPERAND_TYPES[instruction]
    row = np.zeros(LINE_WIDTH, dtype=np.int32)
    row[0], row[1] = instruction, destination
    values, consts = list(mapped), list(constants)
    free = []
    for slot in range(N_SLOTS):
        if kinds[slot] == 1:
            row[2 + 2 * slot], row[3 + 2 * slot] = values.pop(0)
        elif kinds[slot] == 2:
            row[2 + 2 * slot], row[3 + 2 * slot] = consts.pop(0)
        else:
            free.append(slot)
    for slot, (src, loc) in zip(free, values + consts, strict=False):
        row[2 + 2 * slot], row[3 + 2 * slot] = src, loc
    return row


def check_task(g: DotGraph, n_obs: int, n_actions: int, task: str) -> None:
    """Refuse a graph that cannot be one of ``task``'s agents.

    Raises:
        GegelatiError: an action class ``>= n_actions``, more classes on a vertex than the
            task has actions, an observation location the application could not have drawn
            for this task (``>= max(8, n_obs)``: the agent of another task), or more edges on
            a vertex than matpg holds.
    """
    for a, edges in g.actions.items():
        classes = [c for _, c in edges]
        if len(classes) > n_actions or any(c >= n_actions for c in classes):
            raise GegelatiError(f"{g.source}: action vertex {a} has classes "
                                f"{'-'.join(map(str, classes))}, more than {task}'s "
                                f"{n_actions} actions (0..{n_actions - 1})")
    largest = max(N_REGISTERS, n_obs)
    for name, p in g.programs.items():
        for k, (_, _, operands) in enumerate(p.lines):
            for source, loc in operands:
                if source == 1 and loc >= largest:
                    raise GegelatiError(f"{g.source}: {name} line {k} reads observation {loc}, "
                                        f"but {task} has {n_obs} (an agent of another task?)")
    for v, edges in list(g.teams.items()) + list(g.actions.items()):
        if len(edges) > MAX_EDGES:
            raise GegelatiError(f"{g.source}: {v} has {len(edges)} edges; matpg's vertices hold "
                                f"at most {MAX_EDGES}")


def largest_observation(g: DotGraph) -> int:
    """The largest observation location any line reads (-1 if none)."""
    return max((loc for p in g.programs.values() for _, _, ops in p.lines
                for s, loc in ops if s == 1), default=-1)


def graph_arrays(g: DotGraph) -> tuple[dict, int, int]:
    """The population arrays of a parsed graph (``Population.to_arrays`` layout, one task),
    its root vertex id and the number of program constants (``2 x`` the longest program).

    Vertices keep the file's order of declaration, programs their order of appearance.
    """
    names = list(g.order)
    vertex_id = {v: i for i, v in enumerate(names)}
    program_names = list(g.programs)
    program_id = {p: i for i, p in enumerate(program_names)}
    longest = max((len(p.lines) for p in g.programs.values()), default=0)
    n_constants = max(N_LINE_CONSTANTS, N_LINE_CONSTANTS * longest)
    lines, starts, lengths = [], [], []
    constants = np.zeros((len(program_names), n_constants))
    total = 0
    for i, name in enumerate(program_names):
        p = g.programs[name]
        starts.append(total)
        lengths.append(len(p.lines))
        for k, (ins, dst, ops) in enumerate(p.lines):
            lines.append(matpg_line(ins, dst, ops, N_LINE_CONSTANTS * k))
            constants[i, N_LINE_CONSTANTS * k:N_LINE_CONSTANTS * (k + 1)] = p.constants[k]
        total += len(p.lines)
    nv = len(names)
    kind = np.zeros(nv, dtype=np.int8)
    n_edges = np.zeros(nv, dtype=np.int32)
    edge_program = np.zeros((nv, MAX_EDGES), dtype=np.int32)
    edge_target = np.zeros((nv, MAX_EDGES), dtype=np.int32)
    for v, name in enumerate(names):
        if name in g.teams:
            kind[v] = TEAM_VERTEX
            edges = [(program_id[p], vertex_id[t]) for p, t in g.teams[name]]
        else:
            kind[v] = ACTION_VERTEX
            edges = [(program_id[p], c) for p, c in g.actions[name]]
        n_edges[v] = len(edges)
        for e, (p, t) in enumerate(edges):
            edge_program[v, e], edge_target[v, e] = p, t
    arrays = {
        "program_lines": (np.array(lines, dtype=np.int32) if lines
                          else np.zeros((0, LINE_WIDTH), np.int32)),
        "program_start": np.array(starts, dtype=np.int64),
        "program_length": np.array(lengths, dtype=np.int32),
        "program_constants": constants,
        "vertex_kind": kind, "vertex_n_edges": n_edges,
        "edge_program": edge_program, "edge_target": edge_target,
        "score_sum": np.zeros((nv, 1)), "score_count": np.zeros(nv, dtype=np.int32),
        "generation": np.array(0),
    }
    return arrays, vertex_id[g.root], n_constants


# ---------------------------------------------------------------- from matpg
def _number(value: float) -> str:
    """A constant as the shortest decimal that reads back to the same double (Gegelati
    prints ``%f``, 6 decimals, which would round it)."""
    value = float(value)
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def gegelati_line(row: np.ndarray, constants: np.ndarray, n_obs: int
                  ) -> tuple[str, tuple[float, float]]:
    """A matpg genome line as a file line ``instr|dest&src|loc#src|loc`` and its two
    constants (what :func:`matpg_line` reads back to a line that computes the same).

    The operands are the line's value operands in slot order; a unary instruction's second
    operand is its first unused slot that holds no constant source (else ``0|0``). The
    constants are those its constant operands address (modulo the program's constants, as
    the interpreter), then for what is left, its unused slots with a constant source, else
    0.0. A location is written as it is when Gegelati could have drawn it (below
    ``max(8, n_obs)``: both reduce it modulo the source's size when they read it), else
    reduced (register ``loc % 8``, observation ``loc % n_obs``).
    """
    ins = int(row[0])
    kinds = OPERAND_TYPES[ins]
    n_c = max(len(constants), 1)
    values, consts, free_values, free_consts = [], [], [], []
    for slot in range(N_SLOTS):
        src, loc = int(row[2 + 2 * slot]), int(row[3 + 2 * slot])
        if kinds[slot] == 1:
            values.append((src, loc))
        elif kinds[slot] == 2:
            consts.append(loc)
        elif src == SOURCE_CONSTANTS:
            free_consts.append(loc)
        else:
            free_values.append((src, loc))
    operands = (values + free_values + [(SOURCE_REGISTERS, 0)] * N_OPERANDS)[:N_OPERANDS]
    largest = max(N_REGISTERS, n_obs)
    text = []
    for src, loc in operands:
        size = N_REGISTERS if src == SOURCE_REGISTERS else n_obs
        text.append(f"{0 if src == SOURCE_REGISTERS else 1}|{loc if loc < largest else loc % size}")
    addressed = (consts + free_consts)[:N_LINE_CONSTANTS]
    pair = [float(constants[loc % n_c]) if len(constants) else 0.0 for loc in addressed]
    pair += [0.0] * (N_LINE_CONSTANTS - len(pair))
    return f"{ins}|{int(row[1])}&{'#'.join(text)}", (pair[0], pair[1])


def to_dot(pop, root: int, header: str = "matpg") -> str:
    """The agent of ``pop`` rooted at ``root`` in Gegelati's graph format, as the GECCO files
    (``printSubGraph`` of the root): its vertices in breadth-first order, then each one's
    edges, each program's ``P``/``I`` block where it is first used. Constants are written
    exactly (shortest round-trip decimals), introns are kept.
    """
    g = pop.graph
    n_obs = pop.pp.n_obs
    order, seen = [], {int(root)}
    queue = deque([int(root)])
    while queue:
        v = queue.popleft()
        order.append(v)
        if g.kind[v] == TEAM_VERTEX:
            for t in g.edge_target[v, :g.n_edges[v]]:
                if int(t) not in seen:
                    seen.add(int(t))
                    queue.append(int(t))

    def action_label(v: int) -> str:
        classes = g.edge_target[v, :g.n_edges[v]]
        return "-".join(str(int(c)) for c in classes) if len(classes) else str(v)

    def action_line(v: int) -> str:
        return (f'\t\tA{v} [fillcolor="#ff3366" shape=box margin=0.03 width=0 height=0 '
                f'label="{action_label(v)}"]')

    out = [f"// File exported with {header}", "// In the .dot format of Gegelati's "
           "File::TPGGraphDotExporter (GECCO 2025 MAPLE/MATPG files)",
           "// With matpg.interop.gegelati.to_dot", "digraph{",
           '\tgraph[pad = "0.212, 0.055" bgcolor = lightgray]',
           '\tnode[shape=circle style = filled label = ""]']
    for v in order:
        if g.kind[v] == TEAM_VERTEX:
            colour = ROOT_COLOUR if v == root else TEAM_COLOUR
            out.append(f'\t\tT{v} [fillcolor="{colour}"]')
        else:
            out.append(action_line(v))
    printed: set[int] = set()

    def program_block(p: int, action: bool) -> None:
        if p in printed:
            return
        printed.add(p)
        lines, constants = pop.programs.genome(p)
        texts, values = [], []
        for row in lines:
            text, pair = gegelati_line(row, constants, n_obs)
            texts.append(text + LINE_SEPARATOR)
            values += pair
        out.append(f'\t\tP{p} [fillcolor="#cccccc" shape=point label="{int(action)}"] //')
        comment = "".join(f"{_number(c)}|" for c in values)
        out.append(f'\t\tI{p} [shape=box style=invis label="{"".join(texts)}"] //{comment}')
        out.append(f"\t\tP{p} -> I{p}[style=invis]")

    for v in order:
        for e in range(g.n_edges[v]):
            p, t = int(g.edge_program[v, e]), int(g.edge_target[v, e])
            if g.kind[v] == TEAM_VERTEX:
                program_block(p, False)
                if g.kind[t] == TEAM_VERTEX:
                    out.append(f"\t\tT{v} -> P{p} -> T{t}")
                else:
                    out.append(action_line(t))
                    out.append(f"\t\tT{v} -> P{p} -> A{t}")
            else:
                program_block(p, True)
                out.append(f"\t\tA{v} -> P{p}")
    out.append("}")
    return "\n".join(out) + "\n"


__all__ = ["LINE_SEPARATOR", "N_LINE_CONSTANTS", "N_OPERANDS", "DotGraph", "DotProgram",
           "GegelatiError", "check_task", "gegelati_line", "graph_arrays", "largest_observation",
           "matpg_line", "parse_dot", "read_dot", "to_dot"]
