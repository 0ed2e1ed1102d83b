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
