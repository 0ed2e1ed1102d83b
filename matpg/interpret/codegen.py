"""An agent as standalone code: a pure-Python module or one C file (``matpg export``).

The code computes exactly what the interpreter computes (``kernels.act``), nan and inf
included: each program runs its effective lines in the kernel's order with the kernel's
operations on IEEE float64 (``a*c - b*d`` for ``subC``, ``(a*b)*c`` for ``mulC``), a nan
bid or action value counts as -inf, a team follows its highest bid with ties to the later
edge, an action vertex writes tanh of each program's result and classes without an edge
act 0. Lines whose operands are all known constants (registers start at 0) are computed
here, by the kernel's own instruction, and written as their exact value, so no compiler
evaluates a math function at compile time. Constants are written exactly (``repr`` in
Python, hexadecimal floats in C).

The C file needs only libm; compile it without ``-ffast-math`` (it stops with an error if
``__FAST_MATH__`` is set; floating-point contraction into FMA is switched off in the file).
"""

from __future__ import annotations

import math

from matpg import kernels
from matpg.interpret.export import (
    RULES,
    agent_programs,
    agent_statistics,
    statistics_line,
    vertex_labels,
)
from matpg.interpret.formulas import Names, effective_code, program_formula, program_lines
from matpg.kernels.constants import INSTRUCTIONS, N_REGISTERS, OPERAND_TYPES, TEAM_VERTEX

FORMATS = ("python", "c")
SUFFIXES = {".py": "python", ".c": "c"}

# Each instruction as an expression template over operands a, b and constants c, d.
_PYTHON = {"sub": "{a} - {b}", "add": "{a} + {b}", "mul": "{a} * {b}", "div": "_div({a}, {b})",
           "max": "({b} if {a} < {b} else {a})", "mod": "_fmod({a}, {b})",
           "subC": "{a} * {c} - {b} * {d}", "addC": "{a} * {c} + {b} * {d}",
           "mulC": "{a} * {b} * {c}", "divC": "_div({a}, {b}) * {c}"}
_C = {"sub": "{a} - {b}", "add": "{a} + {b}", "mul": "{a} * {b}", "div": "{a} / {b}",
      "max": "({a} < {b} ? {b} : {a})", "mod": "fmod({a}, {b})",
      "subC": "{a} * {c} - {b} * {d}", "addC": "{a} * {c} + {b} * {d}",
      "mulC": "{a} * {b} * {c}", "divC": "{a} / {b} * {c}"}
for _f in ("exp", "log", "cos", "sin", "tan"):
    _PYTHON[_f], _PYTHON[_f + "C"] = f"_{_f}({{a}})", f"_{_f}({{a}} * {{c}})"
    _C[_f], _C[_f + "C"] = f"{_f}({{a}})", f"{_f}({{a}} * {{c}})"


def _literal(value: float, c: bool) -> str:
    """An exact float64 literal; negative ones in parentheses."""
    if math.isnan(value):
        return "NAN" if c else "math.nan"
    if math.isinf(value):
        text = ("INFINITY" if c else "math.inf")
        return text if value > 0 else f"(-{text})"
    text = float(value).hex() if c else repr(float(value))
    return f"({text})" if text.startswith("-") else text


def _program_body(pop, pid: int, names: Names, c: bool) -> tuple[list[str], str, list[int]]:
    """``(lines, result, registers)``: the assignments of program ``pid`` with comments,
    the expression of its result and the registers it assigns.

    A register holds a known constant until a line with a non-constant operand writes it;
    lines with only known operands are computed now (``kernels.apply_instruction``).
    """
    code, constants = effective_code(pop, pid)
    comments = program_lines(pop, pid, names)
    templates = _C if c else _PYTHON
    known: list[float | None] = [0.0] * N_REGISTERS
    lines, assigned = [], []
    for (ins, dst, a, b, ci, di), comment in zip(code, comments, strict=True):
        n_values = int((OPERAND_TYPES[ins] == 1).sum())
        operands = [int(a), int(b)][:n_values]
        if all(x < N_REGISTERS and known[x] is not None for x in operands):
            values = [known[x] for x in operands] + [0.0] * (2 - n_values)
            known[dst] = float(kernels.apply_instruction(int(ins), values[0], values[1],
                                                         constants[ci], constants[di]))
            continue

        def operand(x: int) -> str:
            if x >= N_REGISTERS:
                return f"o[{x - N_REGISTERS}]"
            return f"r{x}" if known[x] is None else _literal(known[x], c)

        expression = templates[INSTRUCTIONS[ins]].format(
            a=operand(int(a)), b=operand(int(b)) if n_values > 1 else "",
            c=_literal(float(constants[ci]), c), d=_literal(float(constants[di]), c))
        mark = "//" if c else "#"
        lines.append(f"r{dst} = {expression}{';' if c else ''}  {mark} {comment}")
        known[dst] = None
        if dst not in assigned:
            assigned.append(int(dst))
    result = "r0" if known[0] is None else _literal(known[0], c)
    return lines, result, sorted(assigned)


def _graph(pop, root: int, names: Names):
    """``(labels in order, teams {label: [(pid, target label)]}, actions {label: [(pid,
    class)]})`` of the agent at ``root``."""
    g = pop.graph
    labels = vertex_labels(pop, root)
    order = sorted(labels, key=lambda v: (labels[v][0] == "A", int(labels[v][1:])))
    teams, actions = {}, {}
    for v in order:
        edges = [(int(g.edge_program[v, e]), int(g.edge_target[v, e]))
                 for e in range(g.n_edges[v])]
        if g.kind[v] == TEAM_VERTEX:
            teams[labels[v]] = [(pid, labels[t]) for pid, t in edges]
        else:
            actions[labels[v]] = edges
    return [labels[v] for v in order], teams, actions


def _header(pop, root: int, names: Names, source: str) -> list[str]:
    """The description at the top of both files (lines without comment marks)."""
    inputs = ", ".join(f"{i} {n}" for i, n in enumerate(names.inputs))
    outputs = ", ".join(f"{i} {n}" for i, n in enumerate(names.actions))
    return [f"A matpg agent ({source}), generated by `matpg export`.", "",
            f"Agent: {statistics_line(agent_statistics(pop, root))}.",
            f"Rules: {RULES}.",
            "It computes exactly what matpg's interpreter computes (IEEE float64, the same",
            "operations in the same order), nan and inf included.", "",
            f"Inputs ({len(names.inputs)}): {inputs}.", f"Actions ({len(names.actions)}): "
                                                        f"{outputs}."]


def _wrap(text: str, width: int = 92) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width) or [""]


def to_python(pop, root: int, names: Names, source: str) -> str:
    """A standalone Python module (``math`` only) with ``act(observation) -> list`` and
    ``path(observation) -> list`` of vertex labels."""
    order, teams, actions = _graph(pop, root, names)
    header = [w for line in _header(pop, root, names, source) for w in _wrap(line)]
    out = ['"""' + header[0], *header[1:], '"""', "", "import math", "",
           f"N_INPUTS = {len(names.inputs)}", f"N_ACTIONS = {len(names.actions)}",
           f"INPUTS = {tuple(names.inputs)!r}", f"ACTIONS = {tuple(names.actions)!r}",
           f"ROOT = {order[0]!r}", _PYTHON_HELPERS]
    for pid in agent_programs(pop, root):
        lines, result, _ = _program_body(pop, int(pid), names, c=False)
        formula = program_formula(pop, int(pid), names, max_length=200)
        out += ["", "", f"def program_{pid}(o):",
                f'    """P{pid}{": " + formula if formula else ""}."""',
                *(f"    {line}" for line in lines), f"    return {result}"]
    for label, edges in teams.items():
        targets = ", ".join(repr(t) for _, t in edges)
        out += ["", "", f"def team_{label}(o):",
                f'    """{label}: the label of the vertex with the highest bid."""',
                "    best, edge = -math.inf, 0",
                "    for e, program in "
                f"enumerate(({', '.join(f'program_{p}' for p, _ in edges)},)):",
                "        bid = _bid(program(o))", "        if bid >= best:",
                "            best, edge = bid, e", f"    return ({targets},)[edge]"]
    for label, edges in actions.items():
        out += ["", "", f"def action_{label}(o):", f'    """{label}: the actions."""',
                "    actions = [0.0] * N_ACTIONS"]
        out += [f"    actions[{k}] = math.tanh(_bid(program_{pid}(o)))  # {names.actions[k]}"
                for pid, k in edges]
        out.append("    return actions")
    out += ["", "", f"TEAMS = {{{', '.join(f'{t!r}: team_{t}' for t in teams)}}}",
            f"ACTION_VERTICES = {{{', '.join(f'{a!r}: action_{a}' for a in actions)}}}",
            _PYTHON_ENTRY]
    return "\n".join(out)


_PYTHON_HELPERS = '''

def _div(a, b):
    """IEEE division: x/0 is inf with the sign of x times that of 0, 0/0 and nan/0 nan."""
    try:
        return a / b
    except ZeroDivisionError:
        if a != a or a == 0.0:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def _ieee(function, otherwise):
    """``function``, giving ``otherwise(x)`` where ``math`` raises instead of returning
    IEEE's inf or nan (exp overflow, log of 0 or of a negative, cos/sin/tan of inf)."""
    def value(x):
        try:
            return function(x)
        except (ValueError, OverflowError):
            return otherwise(x)
    return value


_exp = _ieee(math.exp, lambda x: math.inf)
_log = _ieee(math.log, lambda x: -math.inf if x == 0.0 else math.nan)
_cos = _ieee(math.cos, lambda x: math.nan)
_sin = _ieee(math.sin, lambda x: math.nan)
_tan = _ieee(math.tan, lambda x: math.nan)


def _fmod(a, b):
    try:
        return math.fmod(a, b)
    except ValueError:
        return math.nan


def _bid(value):
    """nan counts as -inf (bids and action values)."""
    return -math.inf if value != value else value'''

_PYTHON_ENTRY = '''

def _inputs(observation):
    o = [float(x) for x in observation]
    if len(o) != N_INPUTS:
        raise ValueError(f"observation must have {N_INPUTS} values, found {len(o)}")
    return o


def path(observation):
    """Labels of the vertices from the root to the action vertex that acts."""
    o = _inputs(observation)
    out = [ROOT]
    while out[-1] in TEAMS:
        out.append(TEAMS[out[-1]](o))
    return out


def act(observation):
    """The actions (a list of N_ACTIONS floats in [-1, 1]) for one observation."""
    o = _inputs(observation)
    vertex = ROOT
    while vertex in TEAMS:
        vertex = TEAMS[vertex](o)
    return ACTION_VERTICES[vertex](o)
'''


def to_c(pop, root: int, names: Names, source: str) -> str:
    """One C file with ``void matpg_act(const double *observation, double *actions)``
    (libm only); with ``-DMATPG_MAIN`` a ``main`` that turns float64 observations on stdin
    into float64 actions on stdout."""
    order, teams, actions = _graph(pop, root, names)
    header = [w for line in _header(pop, root, names, source) for w in _wrap(line)]
    out = ["/* " + header[0], *(f" * {line}".rstrip() for line in header[1:]),
           " *", " * Compile without -ffast-math, e.g. cc -O2 -c agent.c (link with -lm). */",
           _C_PRELUDE.format(n_inputs=len(names.inputs), n_actions=len(names.actions))]
    out.append("enum { " + ", ".join(f"V_{label}" for label in order) + " };")
    for pid in agent_programs(pop, root):
        lines, result, assigned = _program_body(pop, int(pid), names, c=True)
        formula = program_formula(pop, int(pid), names, max_length=200)
        out += ["", f"// P{pid}{': ' + formula if formula else ''}",
                f"static double program_{pid}(const double *o) {{"]
        if assigned:
            out.append("    double " + ", ".join(f"r{r}" for r in assigned) + ";")
        out += [*(f"    {line}" for line in lines), f"    return {result};", "}"]
    for label, edges in teams.items():
        out += ["", f"// {label}: the vertex with the highest bid.",
                f"static int team_{label}(const double *o) {{",
                f"    double best = -INFINITY, bid;\n    int next = V_{edges[0][1]};"]
        for pid, target in edges:
            out.append(f"    bid = nan_to_minus_inf(program_{pid}(o));"
                       f" if (bid >= best) {{ best = bid; next = V_{target}; }}")
        out += ["    return next;", "}"]
    for label, edges in actions.items():
        out += ["", f"static void action_{label}(const double *o, double *actions) {{"]
        out += [f"    actions[{k}] = tanh(nan_to_minus_inf(program_{pid}(o)));"
                f"  // {names.actions[k]}" for pid, k in edges]
        out.append("}")
    cases = [f"        case V_{t}: vertex = team_{t}(observation); break;" for t in teams]
    cases += [f"        case V_{a}: action_{a}(observation, actions); return;" for a in actions]
    out += ["", "void matpg_act(const double *observation, double *actions) {",
            f"    int vertex = V_{order[0]};",
            "    for (int k = 0; k < MATPG_N_ACTIONS; k++) actions[k] = 0.0;",
            "    for (;;) {", "        switch (vertex) {", *cases,
            "        default: return;", "        }", "    }", "}", _C_MAIN]
    return "\n".join(out)


_C_PRELUDE = """
#include <float.h>
#include <math.h>

#if defined(__FAST_MATH__)
#error "compile without -ffast-math: the agent needs IEEE float64 semantics"
#endif
#if FLT_EVAL_METHOD != 0
#error "double arithmetic must be evaluated in double precision (SSE2, not x87)"
#endif
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#define MATPG_N_INPUTS {n_inputs}
#define MATPG_N_ACTIONS {n_actions}

void matpg_act(const double *observation, double *actions);

static double nan_to_minus_inf(double value) {{ return value != value ? -INFINITY : value; }}
"""

_C_MAIN = """
#ifdef MATPG_MAIN
#include <stdio.h>

int main(void) {
    double observation[MATPG_N_INPUTS], actions[MATPG_N_ACTIONS];
    while (fread(observation, sizeof(double), MATPG_N_INPUTS, stdin) == MATPG_N_INPUTS) {
        matpg_act(observation, actions);
        fwrite(actions, sizeof(double), MATPG_N_ACTIONS, stdout);
    }
    return 0;
}
#endif
"""


def export_agent(pop, root: int, names: Names, fmt: str, source: str) -> str:
    """The agent at ``root`` as ``fmt`` (``python`` or ``c``) source text."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; expected one of {', '.join(FORMATS)}")
    return (to_python if fmt == "python" else to_c)(pop, root, names, source)


def read_observations(path, n_obs: int):
    """The ``(n, n_obs)`` float64 observations of ``matpg act``: a ``.npy`` array, or an
    ``.npz`` holding exactly one such array.

    Raises:
        ValueError: an unreadable file, an ``.npz`` of other than one array, or an array
            that is not real with ``n_obs`` columns (one line, naming the file).
    """
    import numpy as np

    files: list[str] = []
    try:
        obs = np.load(path, allow_pickle=False)
        if isinstance(obs, np.lib.npyio.NpzFile):
            with obs:
                files = obs.files
                obs = obs[files[0]] if len(files) == 1 else None
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: not a .npy array ({str(e).splitlines()[0]})") from None
    if obs is None:
        raise ValueError(f"{path}: expected a .npy array or an .npz holding exactly one array, "
                         f"found {len(files)} arrays ({', '.join(files) or 'none'})")
    if obs.ndim != 2 or obs.shape[1] != n_obs or obs.dtype.kind not in "fiu":
        raise ValueError(f"{path}: expected a real (n, {n_obs}) array, found {obs.dtype} "
                         f"{obs.shape}")
    return obs.astype(np.float64)


__all__ = ["FORMATS", "SUFFIXES", "export_agent", "read_observations", "to_c", "to_python"]
