"""The layout of programs and graphs the kernels share, and the Numba options
of every kernel.

A genome line is ``int32[10]``: (instruction, destination, source0, location0, ...,
source3, location3). Sources index registers, constants or the observation; operand types
say which sources each instruction's operands may take.
"""

from __future__ import annotations

import numpy as np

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

