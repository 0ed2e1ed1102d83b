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

# Numba options of every kernel, in one place: ``fastmath`` off and ``error_model="numpy"``
# as above; ``cache=True`` keeps compiled kernels between runs (and CI jobs); ``nogil``
# lets threads run kernels side by side.
JIT_OPTIONS = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}

N_REGISTERS = 8
LINE_WIDTH = 10  # instruction, destination, 4 x (source, location)
N_SLOTS = 4
SOURCE_REGISTERS = 0
SOURCE_CONSTANTS = 1
SOURCE_OBSERVATION = 2

# Instruction table, in index order (exports depend on it).
INSTRUCTIONS = (
    "sub", "add", "mul", "div", "max", "exp", "log", "cos", "sin", "tan", "mod",
    "subC", "addC", "mulC", "divC", "expC", "logC", "cosC", "sinC", "tanC",
)
N_INSTRUCTIONS = len(INSTRUCTIONS)

# Operand types per instruction: 0 unused, 1 value (register or observation), 2 constant.
# Slot order follows the operands as written: a, b value; c, d constant.
OPERAND_TYPES = np.array(
    [
        [1, 1, 0, 0],  # sub a - b
        [1, 1, 0, 0],  # add a + b
        [1, 1, 0, 0],  # mul a * b
        [1, 1, 0, 0],  # div a / b
        [1, 1, 0, 0],  # max
        [1, 0, 0, 0],  # exp(a)
        [1, 0, 0, 0],  # log(a)
        [1, 0, 0, 0],  # cos(a)
        [1, 0, 0, 0],  # sin(a)
        [1, 0, 0, 0],  # tan(a)
        [1, 1, 0, 0],  # fmod(a, b)
        [1, 1, 2, 2],  # subC a*c - b*d
        [1, 1, 2, 2],  # addC a*c + b*d
        [1, 1, 2, 0],  # mulC a*b*c
        [1, 1, 2, 0],  # divC (a/b)*c
        [1, 2, 0, 0],  # expC exp(a*c)
        [1, 2, 0, 0],  # logC log(a*c)
        [1, 2, 0, 0],  # cosC cos(a*c)
        [1, 2, 0, 0],  # sinC sin(a*c)
        [1, 2, 0, 0],  # tanC tan(a*c)
    ],
    dtype=np.int32,
)

ACTION_VERTEX = 0
TEAM_VERTEX = 1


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
    ``matpg.prefix``), so that the rows need not be copied out first. The same results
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


# ------------------------------------------------------------------------------ variation
# Program mutation with the caller's ``numpy.random.Generator``: Numba draws through the
# Generator's own bit generator, with NumPy's algorithms (Lemire's bounded integers,
# ``random``, ``uniform``), so every draw below is the one the NumPy call named in its
# comment makes, in the same order, and the Generator ends in the same state
# (``tests/test_program.py`` checks this against the pure-Python reference of
# ``tests/naive.py``).

# Sources able to give each operand type, in the order a draw indexes them:
# 0 unused (registers, constants, observation), 1 value (registers, observation),
# 2 constant (constants). Row = type; ``SOURCE_COUNTS[type]`` entries are used.
SOURCE_TABLE = np.array([[SOURCE_REGISTERS, SOURCE_CONSTANTS, SOURCE_OBSERVATION],
                         [SOURCE_REGISTERS, SOURCE_OBSERVATION, -1],
                         [SOURCE_CONSTANTS, -1, -1]], dtype=np.int32)
SOURCE_COUNTS = np.array([3, 2, 1], dtype=np.int32)


@njit(**JIT_OPTIONS)
def _below(rng, n):
    """``rng.integers(n)`` (n >= 1; n == 1 draws nothing, as NumPy)."""
    return rng.integers(0, n)


@njit(**JIT_OPTIONS)
def _choice_cdf(rng, cdf):
    """``rng.choice(len(p), p=p)`` given NumPy's normalised ``cdf`` of ``p``: one uniform,
    then ``cdf.searchsorted(u, side="right")``."""
    u = rng.random()
    lo = 0
    hi = cdf.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if u < cdf[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(**JIT_OPTIONS)
def _other(rng, n, current):
    """A value of ``range(n)`` other than ``current``: ``choices[rng.integers(len(choices))]``
    with ``choices = [x for x in range(n) if x != current]``."""
    if 0 <= current < n:
        k = _below(rng, n - 1)
        return k + 1 if k >= current else k
    return _below(rng, n)


@njit(**JIT_OPTIONS)
def _random_line(rng, line, instructions, n_locations, operand_types):
    """Fill ``line`` as ``program.random_lines(params, rng, 1)[0]``: instruction, destination,
    4 uniforms, 4 locations, then each slot's source from its uniform."""
    op = instructions[_below(rng, instructions.shape[0])]
    line[0] = op
    line[1] = _below(rng, N_REGISTERS)
    u = np.empty(N_SLOTS)
    for slot in range(N_SLOTS):
        u[slot] = rng.random()
    for slot in range(N_SLOTS):
        line[3 + 2 * slot] = _below(rng, n_locations)
    for slot in range(N_SLOTS):
        kind = operand_types[op, slot]
        if kind == 1:
            line[2 + 2 * slot] = SOURCE_REGISTERS if u[slot] < 0.5 else SOURCE_OBSERVATION
        elif kind == 2:
            line[2 + 2 * slot] = SOURCE_CONSTANTS
        else:
            line[2 + 2 * slot] = min(int(u[slot] * 3.0), 2)


@njit(**JIT_OPTIONS)
def _pick_other(rng, values, n, current):
    """One of ``values[:n]`` other than ``current`` (-1, and no draw, when there is none).

    The draw is ``choices[rng.integers(len(choices))]`` with ``choices = [x for x in
    values[:n] if x != current]``.
    """
    n_choices = 0
    for i in range(n):
        if values[i] != current:
            n_choices += 1
    if n_choices == 0:
        return -1
    k = _below(rng, n_choices)
    for i in range(n):
        if values[i] != current:
            if k == 0:
                return values[i]
            k -= 1
    return -1


@njit(**JIT_OPTIONS)
def _alter_line(rng, line, instructions, n_locations, operand_types, field_cdf):
    """Change one field of ``line`` (see ``program.mutate_genome``); the new value differs."""
    while True:
        field = _choice_cdf(rng, field_cdf)
        if field == 0:
            op = _pick_other(rng, instructions, instructions.shape[0], line[0])
            if op < 0:  # a single instruction: draw another field
                continue
            line[0] = op
            # A slot whose source cannot give the new instruction's type gets a valid one.
            for slot in range(N_SLOTS):
                kind = operand_types[op, slot]
                n_valid = SOURCE_COUNTS[kind]
                ok = False
                for s in range(n_valid):
                    if SOURCE_TABLE[kind, s] == line[2 + 2 * slot]:
                        ok = True
                if not ok:
                    line[2 + 2 * slot] = SOURCE_TABLE[kind, _below(rng, n_valid)]
            return
        if field == 1:
            line[1] = _other(rng, N_REGISTERS, line[1])
            return
        slot = (field - 2) // 2
        col = 2 + 2 * slot + (field - 2) % 2
        if (field - 2) % 2 == 1:
            line[col] = _other(rng, n_locations, line[col])
            return
        kind = operand_types[line[0], slot]
        source = _pick_other(rng, SOURCE_TABLE[kind], SOURCE_COUNTS[kind], line[col])
        if source >= 0:  # a constant slot has one valid source: draw another field
            line[col] = source
            return


@njit(**JIT_OPTIONS)
def mutate_genome(lines, constants, rng, p_delete, p_add, p_mutate, p_swap, p_constant,
                  max_lines, instructions, n_locations, operand_types, field_cdf):
    """A mutated copy of a genome (``program.mutate_genome`` documents the operators).

    Args:
        lines: ``(L, 10)`` int32 genome (not modified).
        constants: ``(n_constants,)`` float64 (not modified).
        rng: ``numpy.random.Generator``, advanced.
        p_delete: probability of deleting a line (programs of more than one line).
        p_add: probability of inserting a random line (programs below ``max_lines``).
        p_mutate: probability of altering one line.
        p_swap: probability of swapping two lines (programs of two lines or more).
        p_constant: probability of mutating one constant.
        max_lines: largest length.
        instructions: ``(n,)`` int32 instructions a line may use.
        n_locations: locations are drawn in [0, n_locations - 1].
        operand_types: ``OPERAND_TYPES``.
        field_cdf: NumPy's normalised cdf of the field probabilities (``FIELD_P``).

    Returns:
        ``(lines (L', 10) int32, constants (n_constants,) float64)``, new arrays.
    """
    lines = lines.copy()
    constants = constants.copy()
    changed = False
    while not changed:
        n = lines.shape[0]
        if n > 1 and rng.random() < p_delete:  # np.delete(lines, integers(n), axis=0)
            k = _below(rng, n)
            out = np.empty((n - 1, LINE_WIDTH), dtype=np.int32)
            out[:k] = lines[:k]
            out[k:] = lines[k + 1:]
            lines = out
            changed = True
        n = lines.shape[0]
        if n < max_lines and rng.random() < p_add:  # np.insert at integers(n + 1)
            at = _below(rng, n + 1)
            line = np.empty(LINE_WIDTH, dtype=np.int32)
            _random_line(rng, line, instructions, n_locations, operand_types)
            out = np.empty((n + 1, LINE_WIDTH), dtype=np.int32)
            out[:at] = lines[:at]
            out[at] = line
            out[at + 1:] = lines[at:]
            lines = out
            changed = True
        n = lines.shape[0]
        if rng.random() < p_mutate:
            _alter_line(rng, lines[_below(rng, n)], instructions, n_locations,
                        operand_types, field_cdf)
            changed = True
        if n >= 2 and rng.random() < p_swap:
            # rng.choice(n, size=2, replace=False): Floyd's algorithm, then a shuffle.
            i = _below(rng, n - 1)
            j = _below(rng, n)
            if j == i:
                j = n - 1
            if _below(rng, 2) == 0:
                i, j = j, i
            for col in range(LINE_WIDTH):
                t = lines[i, col]
                lines[i, col] = lines[j, col]
                lines[j, col] = t
            changed = True
        if constants.shape[0] > 0 and rng.random() < p_constant:
            k = _below(rng, constants.shape[0])
            # AutoML-Zero: multiply by delta in [0.5, 1] or (1, 2], then flip sign w.p. 0.1.
            if rng.random() < 0.5:
                delta = rng.uniform(0.5, 1.0)
            else:
                delta = rng.uniform(1.0, 2.0)
            constants[k] *= delta
            if rng.random() < 0.1:
                constants[k] = -constants[k]
            changed = True
    return lines, constants


@njit(**JIT_OPTIONS)
def mutate_unique(lines, constants, rng, p_delete, p_add, p_mutate, p_swap, p_constant,
                  max_lines, instructions, n_locations, operand_types, field_cdf, n_obs,
                  n_constants, archive_obs, archive_results, archive_group, n_groups,
                  tolerance, max_rounds):
    """Mutate a genome until it differs from every archived group (at most ``max_rounds``
    rounds, each on top of the previous ones; ``Population.mutated_program``).

    A round's genome is unique when, for every group, one of the group's entries ``i``
    has ``not abs(result_i - archive_results[i]) <= tolerance`` (``BehaviourArchive.
    is_unique``); an empty archive makes every genome unique.

    Args:
        lines: ``(L, 10)`` int32 genome (not modified).
        constants: ``(n_constants,)`` float64 (not modified).
        rng: ``numpy.random.Generator``, advanced.
        p_delete: as :func:`mutate_genome`.
        p_add: as :func:`mutate_genome`.
        p_mutate: as :func:`mutate_genome`.
        p_swap: as :func:`mutate_genome`.
        p_constant: as :func:`mutate_genome`.
        max_lines: as :func:`mutate_genome`.
        instructions: as :func:`mutate_genome`.
        n_locations: as :func:`mutate_genome`.
        operand_types: ``OPERAND_TYPES``.
        field_cdf: as :func:`mutate_genome`.
        n_obs: observation size, as :func:`compile_programs`.
        n_constants: constants per program, as :func:`compile_programs`.
        archive_obs: ``(n_entries, n_obs)`` float64 archived observations.
        archive_results: ``(n_entries,)`` float64 archived results.
        archive_group: ``(n_entries,)`` intp group (program key) of each entry.
        n_groups: number of groups.
        tolerance: the archive's tolerance.
        max_rounds: rounds before giving up (``archive_max_retries``).

    Returns:
        ``(lines, constants, rounds, rejections, cap_hit)``.
    """
    n_entries = archive_obs.shape[0]
    rounds = 0
    rejections = 0
    unique = False
    for _ in range(max_rounds):
        lines, constants = mutate_genome(lines, constants, rng, p_delete, p_add, p_mutate,
                                         p_swap, p_constant, max_lines, instructions,
                                         n_locations, operand_types, field_cdf)
        rounds += 1
        if n_entries == 0:
            unique = True
            break
        results = run_genome(lines, constants, archive_obs, operand_types, n_obs,
                             n_constants)
        misses = np.zeros(n_groups, dtype=np.int64)
        for i in range(n_entries):
            if not abs(results[i] - archive_results[i]) <= tolerance:
                misses[archive_group[i]] += 1
        unique = True
        for g in range(n_groups):
            if misses[g] == 0:
                unique = False
                break
        if unique:
            break
        rejections += 1
    return lines, constants, rounds, rejections, 0 if unique else 1


@njit(inline="always", **JIT_OPTIONS)
def _half_cheetah_reward(x, x_before, actions, i, dt, forward_weight, ctrl_weight):
    """Gymnasium's Half Cheetah reward of simulation ``i`` (both envs' kernels use it), in
    its order of operations:
    ``forward_weight * ((x - x_before) / dt) - ctrl_weight * sum(actions[i] ** 2)``, the sum
    left to right from 0.0, as ``np.sum`` does for fewer than 8 terms (its pairwise
    summation starts at 8)."""
    cost = 0.0
    for k in range(actions.shape[1]):
        cost += actions[i, k] * actions[i, k]
    return forward_weight * ((x - x_before) / dt) - ctrl_weight * cost


@njit(**JIT_OPTIONS)
def obstacle_after_step(qpos, qvel, x_before, actions, active, section, index, centre,
                        section_length, dt, forward_weight, ctrl_weight, max_pitch, max_drop,
                        no_obstacle, obs, rewards, done, changed):
    """The obstacle env's per-step arithmetic over a batch, in one pass (see
    ``matpg.obstacle_batch``): the same operations, in the same order, as
    ``obstacles.task.observe``, ``reward_terms`` and ``terminated`` and the section check,
    so that results are bit for bit those of the NumPy functions the Gymnasium env uses.

    Args:
        qpos: ``(n, nq)`` float64 after the step.
        qvel: ``(n, nv)`` float64 after the step.
        x_before: ``(n,)`` float64 torso x before the step.
        actions: ``(n, n_actions)`` float64 the actions of the step.
        active: ``(n,)`` bool simulations that stepped.
        section: ``(n,)`` int64 sections passed so far.
        index: ``(n,)`` int64 obstacle of the current section (``no_obstacle``: none).
        centre: ``(n,)`` float64 that obstacle's centre x.
        section_length: metres per section.
        dt: seconds per step.
        forward_weight: weight of the forward velocity in the reward.
        ctrl_weight: weight of ``sum(action^2)`` in the reward.
        max_pitch: the torso may pitch within ``(-max_pitch, max_pitch)``.
        max_drop: the torso may fall ``max_drop`` below its start height.
        no_obstacle: the index that means "no obstacle" (its distance observation is 0).
        obs: ``(n, 19)`` float64, written: every simulation's observation with the current
            ``index`` and ``centre`` (rows of simulations that enter a new section must be
            observed again once it is drawn).
        rewards: ``(n,)`` float64, written: 0 where inactive.
        done: ``(n,)`` bool, written: terminated (flipped, fallen or not finite) and active.
        changed: ``(n,)`` bool, written: active and past the end of its section.

    Returns:
        The number of simulations in ``changed``.
    """
    n = qpos.shape[0]
    n_changed = 0
    for i in range(n):
        x = qpos[i, 0]
        for k in range(8):
            obs[i, k] = qpos[i, 1 + k]
        for k in range(9):
            obs[i, 8 + k] = qvel[i, k]
        obs[i, 17] = index[i]
        obs[i, 18] = 0.0 if index[i] == no_obstacle else centre[i] - x
        if not active[i]:
            rewards[i] = 0.0
            done[i] = False
            changed[i] = False
            continue
        rewards[i] = _half_cheetah_reward(x, x_before[i], actions, i, dt, forward_weight,
                                          ctrl_weight)
        pitch, height = qpos[i, 2], qpos[i, 1]
        done[i] = not ((pitch > -max_pitch) and (pitch < max_pitch) and (height >= -max_drop))
        changed[i] = x >= section_length * (section[i] + 1)
        if changed[i]:
            n_changed += 1
    return n_changed


@njit(**JIT_OPTIONS)
def floor_switches(qpos, qvel, index, centre, active, intervals, parts, base, window, torso_z0,
                   ground_z, flat, open_, switched):
    """Which simulations step on the floor plane next, and which on open ground
    (``ground="plane"``): the operations of ``obstacles.floor.on_flat``, in its order (so
    the same answer bit for bit), without its NumPy temporaries, and those of
    ``obstacles.floor.ground_check`` for open ground.

    Args:
        qpos: ``(n, nq)`` float64 after the step.
        qvel: ``(n, nv)`` float64 after the step.
        index: ``(n,)`` int64 obstacle of the current section (-1: none, the last row).
        centre: ``(n,)`` float64 its centre x.
        active: ``(n,)`` bool simulations that stepped (the others keep their floor).
        intervals: ``(K + 1, M, 2)`` float64 ``FloorTable.intervals``.
        parts: ``(K + 1, P, 2)`` float64 ``FloorTable.parts``.
        base: ``FloorTable.reach + obstacles.floor.MARGIN``.
        window: ``FloorTable.window``.
        torso_z0: ``FloorTable.torso_z0``.
        ground_z: the ground surface's height.
        flat: ``(n,)`` bool, updated: whether each simulation is on the plane.
        open_: ``(n,)`` bool, updated: whether each is on open ground (flat, and no other
            part's x extent within reach).
        switched: ``(n,)`` bool, written: active and its ``flat`` or ``open_`` changed.

    Returns:
        The number of simulations in ``switched``.
    """
    n = qpos.shape[0]
    n_switched = 0
    for i in range(n):
        switched[i] = False
        if not active[i]:
            continue
        x = qpos[i, 0]
        r = base + window * abs(qvel[i, 0])
        lo = x - r - centre[i]
        hi = x + r - centre[i]
        row = index[i] if index[i] >= 0 else intervals.shape[0] + index[i]
        inside = False
        for k in range(intervals.shape[1]):
            if intervals[row, k, 0] <= lo and hi <= intervals[row, k, 1]:
                inside = True
        now = inside and (qpos[i, 1] + torso_z0 >= ground_z)
        clear = now
        if now:
            for k in range(parts.shape[1]):
                if parts[row, k, 0] <= hi and lo <= parts[row, k, 1]:
                    clear = False
                    break
        if now != flat[i] or clear != open_[i]:
            flat[i] = now
            open_[i] = clear
            switched[i] = True
            n_switched += 1
    return n_switched


@njit(**JIT_OPTIONS)
def partition(stepping, home, ids, counts):
    """Split the simulations that step by the batch they step in (the obstacle env's one
    batch per model), in one pass instead of a comparison and a gather per batch.

    Args:
        stepping: ``(m,)`` int64 ascending simulation ids.
        home: ``(n,)`` int64 the group (batch) of every simulation.
        ids: ``(G, n)`` int32, written: row ``g`` starts with group ``g``'s simulations of
            ``stepping``, ascending (what ``mujoco.batch.Batch.step`` takes).
        counts: ``(G,)`` int64, written: how many simulations each row holds.
    """
    counts[:] = 0
    for s in stepping:
        g = home[s]
        ids[g, counts[g]] = s
        counts[g] += 1


@njit(**JIT_OPTIONS)
def copy_rows(ids, src, dst):
    """``dst[ids] = src[ids]`` for 2-D arrays (rows of simulations ``ids``), without
    NumPy's fancy-indexing temporaries (several per step and batch in the obstacle env)."""
    for i in ids:
        dst[i] = src[i]


@njit(**JIT_OPTIONS)
def half_cheetah_before(x, ctrl, actions, x_before):
    """Before a full-batch step of Half Cheetah (``matpg.tasks.MujocoBatchEnv``):
    ``x_before[:] = x`` and ``ctrl[:] = actions``, in one pass.

    ``x``: ``(n,)`` float64 view of the simulations' ``qpos[:, 0]``; ``ctrl``: ``(n, nu)``
    float64 view of their controls; ``actions``: ``(n, nu)`` float64; ``x_before``: ``(n,)``.
    """
    n, nu = actions.shape
    for i in range(n):
        x_before[i] = x[i]
        for k in range(nu):
            ctrl[i, k] = actions[i, k]


@njit(**JIT_OPTIONS)
def half_cheetah_after(qpos, qvel, x_before, actions, dt, forward_weight, ctrl_weight,
                       rewards, obs):
    """After a full-batch step of Half Cheetah: rewards (``_half_cheetah_reward``, so the
    caller keeps NumPy for 8 actions or more) and observations, in one pass.

    Args:
        qpos, qvel: ``(n, nq)``, ``(n, nv)`` float64 views of the simulations' state.
        x_before: ``(n,)`` float64, ``qpos[:, 0]`` before the step.
        actions: ``(n, nu)`` float64, the controls of the step (nu < 8).
        dt, forward_weight, ctrl_weight: float.
        rewards: ``(n,)`` float64, written.
        obs: ``(n, nq - 1 + nv)`` float64, written: ``qpos[:, 1:]`` then ``qvel``.
    """
    nq = qpos.shape[1]
    for i in range(qpos.shape[0]):
        rewards[i] = _half_cheetah_reward(qpos[i, 0], x_before[i], actions, i, dt,
                                          forward_weight, ctrl_weight)
        for k in range(1, nq):
            obs[i, k - 1] = qpos[i, k]
        for k in range(qvel.shape[1]):
            obs[i, nq - 1 + k] = qvel[i, k]


@njit(**JIT_OPTIONS)
def fork_classes(live_slot, bits, actions_out, rep):
    """Prefix sharing's step (``matpg.prefix``): which jobs of one simulation act alike.

    Args:
        live_slot: ``(m,)`` int64 slot of each playing job, jobs of a slot contiguous.
        bits: ``(m, n_actions)`` int64, the jobs' actions viewed as their bits (equal bits,
            equal controls: -0.0 and 0.0 differ, as a nan payload would).
        actions_out: ``(n_sims, n_actions)`` int64 view of the slots' float64 action
            buffer, written: each slot's action, its first job's.
        rep: ``(m,)`` int64, written: for each job, the first job of its slot (in this
            order) with the same bits.

    Returns:
        The number of jobs that act unlike their slot's first job (0: nothing forks).
    """
    m, k = bits.shape
    forked = 0
    start = 0
    while start < m:
        s = live_slot[start]
        stop = start + 1
        while stop < m and live_slot[stop] == s:
            stop += 1
        for c in range(k):
            actions_out[s, c] = bits[start, c]
        rep[start] = start
        for i in range(start + 1, stop):
            rep[i] = -1
            for r in range(start, i):
                if rep[r] == r:
                    same = True
                    for c in range(k):
                        if bits[i, c] != bits[r, c]:
                            same = False
                            break
                    if same:
                        rep[i] = r
                        break
            if rep[i] == -1:
                rep[i] = i
            if rep[i] != start:
                forked += 1
        start = stop
    return forked
