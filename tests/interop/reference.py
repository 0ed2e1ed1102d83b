"""A pure-Python evaluator of parsed Gegelati graphs, written from the application's
semantics (docs/gegelati.md), independent of matpg's interpreter: registers reset to 0 for
each program, operands ``location % size`` of their source, the line's constants c0, c1,
result r0, nan as -inf, teams to their highest bid (ties to the later edge), tanh of each
action program's result, classes without an edge 0."""

import math

N_REGISTERS = 8


def _exp(x):
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


def _log(x):
    if x != x:
        return x
    if x < 0:
        return math.nan
    if x == 0:
        return -math.inf
    return math.log(x)


def _trig(f):
    def g(x):
        if math.isinf(x):
            return math.nan
        return f(x)
    return g


def _div(a, b):
    if b == 0:
        if a != a or a == 0:
            return math.nan
        sign = math.copysign(1.0, a) * math.copysign(1.0, b)
        return math.copysign(math.inf, sign)
    return a / b


def _fmod(a, b):
    if a != a or b != b or b == 0 or math.isinf(a):
        return math.nan
    return math.fmod(a, b)


def _mul(a, b):
    return a * b


OPS = {
    0: lambda a, b, c0, c1: a - b,
    1: lambda a, b, c0, c1: a + b,
    2: lambda a, b, c0, c1: a * b,
    3: lambda a, b, c0, c1: _div(a, b),
    4: lambda a, b, c0, c1: b if a < b else a,
    5: lambda a, b, c0, c1: _exp(a),
    6: lambda a, b, c0, c1: _log(a),
    7: lambda a, b, c0, c1: _trig(math.cos)(a),
    8: lambda a, b, c0, c1: _trig(math.sin)(a),
    9: lambda a, b, c0, c1: _trig(math.tan)(a),
    10: lambda a, b, c0, c1: _fmod(a, b),
    11: lambda a, b, c0, c1: a * c0 - b * c1,
    12: lambda a, b, c0, c1: a * c0 + b * c1,
    13: lambda a, b, c0, c1: a * b * c0,
    14: lambda a, b, c0, c1: _div(a, b) * c0,
    15: lambda a, b, c0, c1: _exp(a * c0),
    16: lambda a, b, c0, c1: _log(a * c0),
    17: lambda a, b, c0, c1: _trig(math.cos)(a * c0),
    18: lambda a, b, c0, c1: _trig(math.sin)(a * c0),
    19: lambda a, b, c0, c1: _trig(math.tan)(a * c0),
}


def run_program(program, obs):
    """r0 after the program's lines on ``obs`` (a list of floats)."""
    r = [0.0] * N_REGISTERS
    for (ins, dst, operands), (c0, c1) in zip(program.lines, program.constants, strict=True):
        vals = [r[loc % N_REGISTERS] if src == 0 else obs[loc % len(obs)]
                for src, loc in operands]
        r[dst] = OPS[ins](vals[0], vals[1], c0, c1)
    return r[0]


def bid(value):
    return -math.inf if value != value else value


def act(graph, obs, n_actions):
    """The actions of the parsed graph's root on ``obs``."""
    v = graph.root
    while v in graph.teams:
        best, best_target = None, None
        for pname, target in graph.teams[v]:
            b = bid(run_program(graph.programs[pname], obs))
            if best is None or b >= best:
                best, best_target = b, target
        v = best_target
    actions = [0.0] * n_actions
    for pname, cls in graph.actions[v]:
        actions[cls] = bid(run_program(graph.programs[pname], obs))
    return [math.tanh(a) for a in actions]
