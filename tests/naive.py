"""Slow pure-Python reference interpreter: the oracle for the Numba kernels.

It runs every line of a genome (introns included) with NumPy float64 scalars, so it checks
both the instruction semantics and that intron removal never changes a result.
"""

import math

import numpy as np

N_REGISTERS = 8
# Operand types per instruction (0 unused, 1 value, 2 constant), written independently of
# matpg.kernels from the specification's table.
TYPES = {
    "sub": "vv", "add": "vv", "mul": "vv", "div": "vv", "max": "vv", "exp": "v", "log": "v",
    "cos": "v", "sin": "v", "tan": "v", "mod": "vv", "subC": "vvcc", "addC": "vvcc",
    "mulC": "vvc", "divC": "vvc", "expC": "vc", "logC": "vc", "cosC": "vc", "sinC": "vc",
    "tanC": "vc",
}
NAMES = list(TYPES)


def _ieee(fn, x, on_error):
    """``fn(x)`` from the C math library, with the IEEE result where Python would raise."""
    try:
        return fn(x)
    except (ValueError, OverflowError):
        return on_error(x)


def exp(x):
    """IEEE exp: inf on overflow, nan for nan."""
    return _ieee(math.exp, x, lambda v: math.inf)


def log(x):
    """IEEE log: -inf at 0, nan below 0."""
    return _ieee(math.log, x, lambda v: -math.inf if v == 0 else math.nan)


def trig(fn):
    """IEEE cos/sin/tan: nan for infinite arguments."""
    return lambda x: _ieee(fn, x, lambda v: math.nan)


def fmod(a, b):
    """IEEE fmod: nan for b == 0 or infinite a; a for infinite b."""
    if math.isnan(a) or math.isnan(b) or b == 0 or math.isinf(a):
        return math.nan
    return math.fmod(a, b)


def instruction(name, a, b, c, d):
    """Result of one instruction, IEEE float64 and the C math library (no protection)."""
    a, b, c, d = (float(x) for x in (a, b, c, d))
    with np.errstate(all="ignore"):  # the arithmetic is done with NumPy float64 scalars
        fa, fb, fc, fd = (np.float64(x) for x in (a, b, c, d))
        table = {
            "sub": lambda: fa - fb, "add": lambda: fa + fb, "mul": lambda: fa * fb,
            "div": lambda: fa / fb, "max": lambda: b if a < b else a, "exp": lambda: exp(a),
            "log": lambda: log(a), "cos": lambda: trig(math.cos)(a),
            "sin": lambda: trig(math.sin)(a), "tan": lambda: trig(math.tan)(a),
            "mod": lambda: fmod(a, b),
            "subC": lambda: fa * fc - fb * fd, "addC": lambda: fa * fc + fb * fd,
            "mulC": lambda: fa * fb * fc, "divC": lambda: (fa / fb) * fc,
            "expC": lambda: exp(float(fa * fc)), "logC": lambda: log(float(fa * fc)),
            "cosC": lambda: trig(math.cos)(float(fa * fc)),
            "sinC": lambda: trig(math.sin)(float(fa * fc)),
            "tanC": lambda: trig(math.tan)(float(fa * fc)),
        }
        return np.float64(table[name]())


def run_genome(lines, constants, observation):
    """Execute all lines of a genome ``(L, 10)`` on one observation; return register 0."""
    registers = [np.float64(0.0)] * N_REGISTERS
    for line in lines:
        name = NAMES[int(line[0])]
        values, consts = [], []
        for slot, kind in enumerate(TYPES[name]):
            source, location = int(line[2 + 2 * slot]), int(line[3 + 2 * slot])
            if kind == "v":
                if source == 0:
                    values.append(registers[location % N_REGISTERS])
                else:
                    values.append(np.float64(observation[location % len(observation)]))
            else:
                consts.append(constants[location % len(constants)])
        values += [0.0] * (2 - len(values))
        consts += [0.0] * (2 - len(consts))
        registers[int(line[1])] = instruction(name, values[0], values[1], consts[0], consts[1])
    return registers[0]


def bid(value):
    """nan becomes -inf."""
    return -math.inf if math.isnan(value) else float(value)


def act_graph(root, observation, genomes, vertices):
    """Action of the agent rooted at ``root``.

    Args:
        genomes: list of (lines, constants) per program id.
        vertices: dict vertex -> ("action" | "team", [(program, target), ...]).
    """
    v = root
    while vertices[v][0] == "team":
        best, target = -math.inf, None
        for program, destination in vertices[v][1]:
            b = bid(run_genome(*genomes[program], observation))
            if b >= best:
                best, target = b, destination
        v = target
    actions = [0.0] * 6
    for program, cls in vertices[v][1]:
        actions[cls] = math.tanh(bid(run_genome(*genomes[program], observation)))
    return actions


# ------------------------------------------------------------------ program mutation
# The NumPy reference of ``matpg.kernels.variation.mutate_genome`` and ``mutate_unique``: the
# operators as first written, with NumPy's Generator methods (``rng.choice`` with ``p``,
# without replacement, ``np.delete``, ``np.insert``). The kernels must make exactly
# these draws, in this order, and return these genomes.

def _valid_sources(kind):
    if kind == 1:
        return (0, 2)  # registers, observation
    if kind == 2:
        return (1,)  # constants
    return (0, 1, 2)


def _reference_line(params, rng, operand_types):
    op = np.asarray(params.instructions, dtype=np.int32)[
        rng.integers(len(params.instructions), size=1)][0]
    line = np.empty(10, dtype=np.int32)
    line[0] = op
    line[1] = rng.integers(8, size=1)[0]
    u = rng.random((1, 4))[0]
    locations = rng.integers(params.n_locations, size=(1, 4))[0]
    for slot in range(4):
        kind = operand_types[op, slot]
        value = 0 if u[slot] < 0.5 else 2
        any_source = min(int(u[slot] * 3), 2)
        line[2 + 2 * slot] = value if kind == 1 else (1 if kind == 2 else any_source)
        line[3 + 2 * slot] = locations[slot]
    return line


def _reference_alter(line, params, rng, operand_types, field_p):
    while True:
        field = int(rng.choice(len(field_p), p=field_p))
        if field == 0:
            choices = [i for i in params.instructions if i != line[0]]
            if not choices:
                continue
            line[0] = choices[int(rng.integers(len(choices)))]
            for slot in range(4):
                sources = _valid_sources(int(operand_types[line[0], slot]))
                if line[2 + 2 * slot] not in sources:
                    line[2 + 2 * slot] = sources[int(rng.integers(len(sources)))]
            return
        if field == 1:
            choices = [r for r in range(8) if r != line[1]]
            line[1] = choices[int(rng.integers(len(choices)))]
            return
        slot, is_location = divmod(field - 2, 2)
        col = 2 + 2 * slot + is_location
        if is_location:
            choices = [x for x in range(params.n_locations) if x != line[col]]
        else:
            valid = _valid_sources(int(operand_types[line[0], slot]))
            choices = [s for s in valid if s != line[col]]
        if choices:
            line[col] = choices[int(rng.integers(len(choices)))]
            return


def mutate_genome(lines, constants, params, rng, operand_types, field_p):
    """Reference of ``matpg.core.program.mutate_genome``."""
    lines = lines.copy()
    constants = constants.copy()
    changed = False
    while not changed:
        if len(lines) > 1 and rng.random() < params.p_delete:
            lines = np.delete(lines, int(rng.integers(len(lines))), axis=0)
            changed = True
        if len(lines) < params.max_lines and rng.random() < params.p_add:
            at = int(rng.integers(len(lines) + 1))
            lines = np.insert(lines, at, _reference_line(params, rng, operand_types), axis=0)
            changed = True
        if rng.random() < params.p_mutate:
            _reference_alter(lines[int(rng.integers(len(lines)))], params, rng,
                             operand_types, field_p)
            changed = True
        if len(lines) >= 2 and rng.random() < params.p_swap:
            i, j = rng.choice(len(lines), size=2, replace=False)
            lines[[i, j]] = lines[[j, i]]
            changed = True
        if params.n_constants > 0 and rng.random() < params.p_constant:
            k = int(rng.integers(params.n_constants))
            if rng.random() < 0.5:
                delta = rng.uniform(0.5, 1.0)
            else:
                delta = rng.uniform(1.0, 2.0)
            constants[k] *= delta
            if rng.random() < 0.1:
                constants[k] = -constants[k]
            changed = True
    return lines, constants


def is_unique(results, keys, archived, tolerance):
    """Reference of the archive check of ``kernels.mutate_unique`` over entries (keys,
    archived results): unique unless every entry of some group is within ``tolerance``."""
    with np.errstate(invalid="ignore"):
        close = np.abs(np.asarray(results, dtype=np.float64) - archived) <= tolerance
    groups = {}
    for i, k in enumerate(keys):
        groups.setdefault(k, []).append(i)
    return not any(close[idx].all() for idx in groups.values())
