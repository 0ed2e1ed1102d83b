"""Every jitted function of matpg: arrays in, arrays out, never a config object.

The genome of a program is a block of lines in an arena, ``lines: int32[n_lines, 10]``
with columns (instruction, destination, source0, location0, ..., source3, location3).
Before execution the genome is *compiled* (:func:`compile_programs`) into its effective
lines only (introns removed by backward dependency analysis), with each operand resolved
to an index: value operands index a work buffer ``[registers(8) | observation(n_obs)]``,
constant operands index the program's constants. ``code: int32[n_effective, 6]`` holds
(instruction, destination, a, b, c, d).

Plain IEEE float64 throughout (``error_model="numpy"``: x/0 gives inf or nan, no exception)
and ``fastmath`` off so that results are bit-reproducible and equal the pure-Python
reference interpreter in ``tests/naive.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from matpg.kernels.constants import (
    JIT_OPTIONS,
    N_REGISTERS,
    N_SLOTS,
    SOURCE_REGISTERS,
    TEAM_VERTEX,
)


@njit(**JIT_OPTIONS)
def apply_instruction(op, a, b, c, d):
    """Result of instruction ``op`` on value operands a, b and constants c, d (float64)."""
    if op < 5:
        if op == 0:
            return a - b
        if op == 1:
            return a + b
        if op == 2:
            return a * b
        if op == 3:
            return a / b
        return b if a < b else a
    if op < 11:
        if op == 5:
            return math.exp(a)
        if op == 6:
            return math.log(a)
        if op == 7:
            return math.cos(a)
        if op == 8:
            return math.sin(a)
        if op == 9:
            return math.tan(a)
        return np.fmod(a, b)
    if op < 15:
        if op == 11:
            return a * c - b * d
        if op == 12:
            return a * c + b * d
        if op == 13:
            return a * b * c
        return (a / b) * c
    x = a * c
    if op == 15:
        return math.exp(x)
    if op == 16:
        return math.log(x)
    if op == 17:
        return math.cos(x)
    if op == 18:
        return math.sin(x)
    return math.tan(x)


@njit(**JIT_OPTIONS)
def compile_programs(lines, starts, lengths, operand_types, n_obs, n_constants):
    """Compile genomes into effective code.

    Args:
        lines: ``(n_lines, 10)`` int32 arena of all genomes.
        starts: ``(n_programs,)`` int64 first line of each program in ``lines``.
        lengths: ``(n_programs,)`` int32 number of lines of each program.
        operand_types: ``(n_instructions, 4)`` int32, see ``OPERAND_TYPES``.
        n_obs: observation size (locations are reduced modulo it).
        n_constants: constants per program.

    Returns:
        ``(code, code_start, code_length)``: ``(n_effective, 6)`` int32 lines of
        (instruction, destination, a, b, c, d), where a, b index the work buffer
        ``[registers | observation]`` and c, d the program's constants;
        ``(n_programs,)`` int64 starts and ``(n_programs,)`` int32 lengths.
    """
    n_programs = starts.shape[0]
    effective = np.zeros(lines.shape[0], dtype=np.bool_)
    code_length = np.zeros(n_programs, dtype=np.int32)
    for p in range(n_programs):
        needed = np.zeros(N_REGISTERS, dtype=np.bool_)
        needed[0] = True
        s = starts[p]
        for k in range(lengths[p] - 1, -1, -1):
            row = s + k
            dst = lines[row, 1]
            if not needed[dst]:
                continue
            effective[row] = True
            code_length[p] += 1
            needed[dst] = False
            op = lines[row, 0]
            for slot in range(N_SLOTS):
                if operand_types[op, slot] == 1 and lines[row, 2 + 2 * slot] == SOURCE_REGISTERS:
                    needed[lines[row, 3 + 2 * slot] % N_REGISTERS] = True
    code_start = np.zeros(n_programs, dtype=np.int64)
    total = 0
    for p in range(n_programs):
        code_start[p] = total
        total += code_length[p]
    code = np.zeros((total, 6), dtype=np.int32)
    for p in range(n_programs):
        out = code_start[p]
        s = starts[p]
        for k in range(lengths[p]):
            row = s + k
            if not effective[row]:
                continue
            op = lines[row, 0]
            code[out, 0] = op
            code[out, 1] = lines[row, 1]
            # Value operands go to columns 2, 3 (a, b), constants to 4, 5 (c, d), in
            # slot order: expC's slots are (a, c), subC's (a, b, c, d).
            n_value = 0
            n_const = 0
            for slot in range(N_SLOTS):
                kind = operand_types[op, slot]
                src = lines[row, 2 + 2 * slot]
                loc = lines[row, 3 + 2 * slot]
                if kind == 1:
                    if src == SOURCE_REGISTERS:
                        index = loc % N_REGISTERS
                    else:
                        index = N_REGISTERS + loc % n_obs
                    code[out, 2 + n_value] = index
                    n_value += 1
                elif kind == 2:
                    code[out, 4 + n_const] = loc % n_constants
                    n_const += 1
            out += 1
    return code, code_start, code_length


@njit(**JIT_OPTIONS)
def run_program(code, code_start, code_length, constants, p, buffer):
    """Execute program ``p`` on ``buffer`` (registers then observation); return register 0.

    Registers (``buffer[:8]``) are reset to 0 first. ``constants`` is ``(n_programs, n_c)``.
    """
    for r in range(N_REGISTERS):
        buffer[r] = 0.0
    s = code_start[p]
    for j in range(s, s + code_length[p]):
        op = code[j, 0]
        buffer[code[j, 1]] = apply_instruction(
            op, buffer[code[j, 2]], buffer[code[j, 3]],
            constants[p, code[j, 4]], constants[p, code[j, 5]],
        )
    return buffer[0]


@njit(**JIT_OPTIONS)
def _bid(value):
    """nan becomes -inf for every bid and action value."""
    return -np.inf if value != value else value


@njit(**JIT_OPTIONS)
def _follow(v, buffer, code, code_start, code_length, constants, vertex_n_edges,
            edge_program, edge_target):
    """The vertex team v hands over to: its highest bid, ties to the later edge."""
    best = -np.inf
    best_edge = 0
    for e in range(vertex_n_edges[v]):
        bid = _bid(run_program(code, code_start, code_length, constants,
                               edge_program[v, e], buffer))
        if bid >= best:
            best = bid
            best_edge = e
    return edge_target[v, best_edge]


@njit(**JIT_OPTIONS)
def _reach(v, buffer, code, code_start, code_length, constants, vertex_kind, vertex_n_edges,
           edge_program, edge_target):
    """The action vertex reached from vertex v, following teams (``buffer`` holds the
    observation after the registers)."""
    while vertex_kind[v] == TEAM_VERTEX:
        v = _follow(v, buffer, code, code_start, code_length, constants, vertex_n_edges,
                    edge_program, edge_target)
    return v


@njit(**JIT_OPTIONS)
def reached_vertices(roots, observations, code, code_start, code_length, constants,
                     vertex_kind, vertex_n_edges, edge_program, edge_target):
    """``(n,)`` int32: the action vertex agent ``roots[i]`` reaches on ``observations[i]``."""
    n, n_obs = observations.shape
    out = np.empty(n, dtype=np.int32)
    buffer = np.zeros(N_REGISTERS + n_obs, dtype=np.float64)
    for i in range(n):
        for k in range(n_obs):
            buffer[N_REGISTERS + k] = observations[i, k]
        out[i] = _reach(roots[i], buffer, code, code_start, code_length, constants,
                        vertex_kind, vertex_n_edges, edge_program, edge_target)
    return out


@njit(inline="always", **JIT_OPTIONS)
def _agent_actions(root, buffer, out, code, code_start, code_length, constants, vertex_kind,
                   vertex_n_edges, edge_program, edge_target):
    """One agent's actions on the observation in ``buffer``: ``out`` ``(n_actions,)``
    float64 (zeros on entry) gets tanh of each edge's result at the action vertex reached
    from ``root``, in edge order (a later edge of the same class wins)."""
    v = _reach(root, buffer, code, code_start, code_length, constants, vertex_kind,
               vertex_n_edges, edge_program, edge_target)
    for e in range(vertex_n_edges[v]):
        value = _bid(run_program(code, code_start, code_length, constants, edge_program[v, e],
                                 buffer))
        out[edge_target[v, e]] = math.tanh(value)


@njit(**JIT_OPTIONS)
def act(roots, observations, code, code_start, code_length, constants,
        vertex_kind, vertex_n_edges, edge_program, edge_target, n_actions):
    """Actions of many agents on many observations, one agent per observation.

    Args:
        roots: ``(n,)`` int32 root vertex of the agent acting on observation i.
        observations: ``(n, n_obs)`` float64.
        code, code_start, code_length, constants: compiled programs, see
            :func:`compile_programs`; constants ``(n_programs, n_constants)`` float64.
        vertex_kind: ``(n_vertices,)`` int8, ``ACTION_VERTEX`` or ``TEAM_VERTEX``.
        vertex_n_edges: ``(n_vertices,)`` int32.
        edge_program: ``(n_vertices, max_edges)`` int32 program of each edge.
        edge_target: ``(n_vertices, max_edges)`` int32 action class (action vertex) or
            destination vertex (team).
        n_actions: number of action classes.

    Returns:
        ``(n, n_actions)`` float64 in [-1, 1]: tanh of each class's program result, 0
        for classes without an edge. A team follows its highest bid, ties to the later
        edge, until an action vertex is reached.
    """
    n, n_obs = observations.shape
    actions = np.zeros((n, n_actions), dtype=np.float64)
    buffer = np.zeros(N_REGISTERS + n_obs, dtype=np.float64)
    for i in range(n):
        for k in range(n_obs):
            buffer[N_REGISTERS + k] = observations[i, k]
        _agent_actions(roots[i], buffer, actions[i], code, code_start, code_length, constants,
                       vertex_kind, vertex_n_edges, edge_program, edge_target)
    return actions


@njit(**JIT_OPTIONS)
def act_rows(roots, rows, observations, code, code_start, code_length, constants,
             vertex_kind, vertex_n_edges, edge_program, edge_target, n_actions):
    """:func:`act` with agent i acting on ``observations[rows[i]]``: ``rows`` ``(n,)``
    int64 (several agents may share a row: prefix sharing's jobs of one simulation,
    ``matpg.evaluate.prefix``), so that the rows need not be copied out first. The same results
    as ``act(roots, observations[rows], ...)`` bit for bit; ``(n, n_actions)`` float64.
    """
    n = roots.shape[0]
    n_obs = observations.shape[1]
    actions = np.zeros((n, n_actions), dtype=np.float64)
    buffer = np.zeros(N_REGISTERS + n_obs, dtype=np.float64)
    loaded = -1
    for i in range(n):
        row = rows[i]
        if row != loaded:
            for k in range(n_obs):
                buffer[N_REGISTERS + k] = observations[row, k]
            loaded = row
        _agent_actions(roots[i], buffer, actions[i], code, code_start, code_length, constants,
                       vertex_kind, vertex_n_edges, edge_program, edge_target)
    return actions


@njit(**JIT_OPTIONS)
def run_programs(programs, observations, code, code_start, code_length, constants):
    """Results of ``programs[j]`` on ``observations[i]``: ``(n_obs_rows, n_programs)`` float64.

    Used by the behavioural archive and by tests; results are raw (nan kept).
    """
    n, n_obs = observations.shape
    out = np.empty((n, programs.shape[0]), dtype=np.float64)
    buffer = np.zeros(N_REGISTERS + n_obs, dtype=np.float64)
    for i in range(n):
        for k in range(n_obs):
            buffer[N_REGISTERS + k] = observations[i, k]
        for j in range(programs.shape[0]):
            out[i, j] = run_program(code, code_start, code_length, constants,
                                    programs[j], buffer)
    return out


@njit(**JIT_OPTIONS)
def run_genome(lines, constants, observations, operand_types, n_obs, n_constants):
    """Results of one genome on ``observations[i]``: ``(n_rows,)`` float64, raw (nan kept).

    :func:`compile_programs` then :func:`run_programs` on that single program, in one call
    (the behavioural archive checks every mutated program this way).

    Args:
        lines: ``(L, 10)`` int32 genome.
        constants: ``(n,)`` float64 its constants (n may be 0).
        observations: ``(n_rows, n_obs)`` float64.
        operand_types: ``OPERAND_TYPES``.
        n_obs: observation size (locations are reduced modulo it).
        n_constants: constants per program (constant locations are reduced modulo it).
    """
    starts = np.zeros(1, dtype=np.int64)
    lengths = np.full(1, lines.shape[0], dtype=np.int32)
    code, code_start, code_length = compile_programs(lines, starts, lengths, operand_types,
                                                     n_obs, n_constants)
    c = np.zeros((1, max(constants.shape[0], 1)), dtype=np.float64)
    c[0, :constants.shape[0]] = constants
    return run_programs(np.zeros(1, dtype=np.int32), observations, code, code_start,
                        code_length, c)[:, 0]


@njit(**JIT_OPTIONS)
def count_instructions(roots, observations, code_start, code_length, code, constants,
                       vertex_kind, vertex_n_edges, edge_program, edge_target):
    """Number of effective instructions :func:`act` executes for these inputs (int64)."""
    n, n_obs = observations.shape
    total = 0
    buffer = np.zeros(N_REGISTERS + n_obs, dtype=np.float64)
    for i in range(n):
        for k in range(n_obs):
            buffer[N_REGISTERS + k] = observations[i, k]
        v = roots[i]
        while vertex_kind[v] == TEAM_VERTEX:
            for e in range(vertex_n_edges[v]):
                total += code_length[edge_program[v, e]]
            v = _follow(v, buffer, code, code_start, code_length, constants, vertex_n_edges,
                        edge_program, edge_target)
        for e in range(vertex_n_edges[v]):
            total += code_length[edge_program[v, e]]
    return total


