"""Linear programs: the genome pool (struct of arrays) and its variation operators.

A program is a block of lines in an arena plus its constants:

- ``lines``: ``(line_capacity, 10)`` int32, a line being (instruction, destination,
  source0, location0, ..., source3, location3);
- ``start``: ``(capacity,)`` int64, ``length``: ``(capacity,)`` int32;
- ``constants``: ``(capacity, n_constants)`` float64.

Programs are immutable once written: mutation always writes a mutated *copy* as a new
program (edges may share a program). :meth:`ProgramPool.compact` drops dead programs once
per generation and returns the id remapping.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from matpg import kernels
from matpg.config import ProgramConfig
from matpg.kernels.constants import (
    LINE_WIDTH,
    N_REGISTERS,
    N_SLOTS,
    OPERAND_TYPES,
    SOURCE_CONSTANTS,
    SOURCE_OBSERVATION,
    SOURCE_REGISTERS,
)
from matpg.rng import cdf

# Field widths for line alteration, as the original (instruction and destination swapped).
FIELD_WEIGHTS = np.array([3, 5] + [2, 5] * N_SLOTS, dtype=np.float64)
FIELD_P = FIELD_WEIGHTS / FIELD_WEIGHTS.sum()
FIELD_CDF = np.array(cdf(FIELD_P))  # what rng.choice(10, p=FIELD_P) searches


@dataclass(frozen=True)
class ProgramParams(ProgramConfig):
    """The program configuration (SPEC sections 1 and 3) plus the observation size."""

    n_obs: int = 1

    @property
    def n_locations(self) -> int:
        """Locations are drawn in [0, largest source size - 1]."""
        return max(N_REGISTERS, self.n_constants, self.n_obs)


def random_lines(params: ProgramParams, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` random lines ``(n, 10)`` int32: destination U{0..7}, instruction uniform over
    ``params.instructions``, each slot a source able to give its type (uniform among the
    valid ones), location U{0..n_locations-1}."""
    lines = np.empty((n, LINE_WIDTH), dtype=np.int32)
    ops = np.asarray(params.instructions, dtype=np.int32)[
        rng.integers(len(params.instructions), size=n)]
    lines[:, 0] = ops
    lines[:, 1] = rng.integers(N_REGISTERS, size=n)
    u = rng.random((n, N_SLOTS))
    locations = rng.integers(params.n_locations, size=(n, N_SLOTS))
    for slot in range(N_SLOTS):
        kind = OPERAND_TYPES[ops, slot]
        value = np.where(u[:, slot] < 0.5, SOURCE_REGISTERS, SOURCE_OBSERVATION)
        any_source = np.minimum((u[:, slot] * 3).astype(np.int32), 2)
        lines[:, 2 + 2 * slot] = np.where(kind == 1, value,
                                          np.where(kind == 2, SOURCE_CONSTANTS, any_source))
        lines[:, 3 + 2 * slot] = locations[:, slot]
    return lines


def random_line(params: ProgramParams, rng: np.random.Generator) -> np.ndarray:
    """One random line ``(10,)`` int32 (see :func:`random_lines`)."""
    return random_lines(params, rng, 1)[0]


def random_program(params: ProgramParams, rng: np.random.Generator):
    """A random genome: ``(lines (L, 10) int32, constants (n_constants,) float64)``, with
    L ~ U{init_min_lines..init_max_lines} and constants ~ U(constant_low, constant_high)."""
    n = int(rng.integers(params.init_min_lines, params.init_max_lines + 1))
    lines = random_lines(params, rng, n)
    constants = rng.uniform(params.constant_low, params.constant_high, params.n_constants)
    return lines, constants


def mutate_genome(lines: np.ndarray, constants: np.ndarray, params: ProgramParams,
                  rng: np.random.Generator):
    """A mutated copy of a genome (SPEC section 3, program mutation).

    Applies, until something changed: delete a line (p_delete, if > 1 line), insert a
    random line (p_add, below max_lines; drawn as :func:`random_line`), alter one line
    (p_mutate: one field drawn as ``rng.choice(10, p=FIELD_P)``, a new value uniform over
    the allowed others), swap two lines (p_swap, if >= 2 lines; drawn as
    ``rng.choice(L, size=2, replace=False)``), mutate one constant (p_constant). The
    kernel (``kernels.mutate_genome``) makes exactly the draws these NumPy calls would;
    ``tests/naive.py`` holds them written with NumPy, the reference it is tested against.

    Returns:
        ``(lines (L', 10) int32, constants (n_constants,) float64)``, new arrays.
    """
    return kernels.mutate_genome(_array(lines, np.int32), _array(constants, np.float64), rng,
                                 *_mutation_args(params))


def _array(a, dtype) -> np.ndarray:
    """``a`` as a writable C-contiguous array of ``dtype``: the one array type the kernels
    are compiled for (another layout, dtype or a read-only array would compile anew)."""
    a = np.ascontiguousarray(a, dtype=dtype)
    return a if a.flags.writeable else a.copy()


def _mutation_args(params: ProgramParams) -> tuple:
    """The arguments of ``kernels.mutate_genome`` after ``(lines, constants, rng)``, with
    fixed types (an int where a float is expected would compile the kernel anew)."""
    return (float(params.p_delete), float(params.p_add), float(params.p_mutate),
            float(params.p_swap), float(params.p_constant), int(params.max_lines),
            _instructions(params.instructions), int(params.n_locations), OPERAND_TYPES,
            FIELD_CDF)


@functools.lru_cache(maxsize=64)
def _instructions(instructions: tuple) -> np.ndarray:
    return np.asarray(instructions, dtype=np.int32)


def mutate_unique(lines: np.ndarray, constants: np.ndarray, params: ProgramParams,
                  rng: np.random.Generator, archive, max_rounds: int):
    """:func:`mutate_genome` until the copy behaves unlike every program of ``archive``
    (a ``matpg.core.archive.BehaviourArchive``), each round on top of the previous ones.

    Returns:
        ``(lines, constants, rounds, rejections, cap_hit)``: the genome, the rounds of
        mutation, the rounds rejected by the archive, and 1 when ``max_rounds`` rounds
        ended the loop without a unique genome (0 otherwise).
    """
    obs, results, group, n_groups = archive.tables(params.n_obs)
    return kernels.mutate_unique(
        _array(lines, np.int32), _array(constants, np.float64), rng, *_mutation_args(params),
        int(params.n_obs), int(max(params.n_constants, 1)), _array(obs, np.float64),
        _array(results, np.float64), _array(group, np.intp), int(n_groups),
        float(archive.tolerance), int(max_rounds))


class ProgramPool:
    """All programs of a population as a struct of arrays (see module docstring)."""

    def __init__(self, n_constants: int, capacity: int = 1024, line_capacity: int = 65536):
        self.n_constants = n_constants
        self.lines = np.zeros((line_capacity, LINE_WIDTH), dtype=np.int32)
        self.start = np.zeros(capacity, dtype=np.int64)
        self.length = np.zeros(capacity, dtype=np.int32)
        self.constants = np.zeros((capacity, n_constants), dtype=np.float64)
        self.n_programs = 0
        self.n_lines = 0

    def add(self, lines: np.ndarray, constants: np.ndarray) -> int:
        """Append a genome; return its program id."""
        n = len(lines)
        if self.n_lines + n > len(self.lines):
            grow = max(len(self.lines), n)
            self.lines = np.concatenate([self.lines, np.zeros((grow, LINE_WIDTH), np.int32)])
        if self.n_programs == len(self.start):
            cap = len(self.start)
            self.start = np.concatenate([self.start, np.zeros(cap, np.int64)])
            self.length = np.concatenate([self.length, np.zeros(cap, np.int32)])
            self.constants = np.concatenate([self.constants, np.zeros_like(self.constants)])
        pid = self.n_programs
        self.lines[self.n_lines:self.n_lines + n] = lines
        self.start[pid] = self.n_lines
        self.length[pid] = n
        self.constants[pid] = constants
        self.n_lines += n
        self.n_programs += 1
        return pid

    def genome(self, pid: int):
        """``(lines (L, 10) int32, constants (n_constants,) float64)`` views of a program."""
        s = self.start[pid]
        return self.lines[s:s + self.length[pid]], self.constants[pid]

    def compact(self, live: np.ndarray) -> np.ndarray:
        """Keep only programs ``live`` (int array of ids, in that order).

        Returns:
            ``(old_capacity,)`` int32 map old id -> new id (-1 for dropped ids).
        """
        live = np.asarray(live, dtype=np.int64)
        remap = np.full(len(self.start), -1, dtype=np.int32)
        remap[live] = np.arange(len(live), dtype=np.int32)
        lengths = self.length[live].astype(np.int64)
        # Rows of the live programs, in order: start + 0..length-1 for each.
        before = np.cumsum(lengths) - lengths
        rows = np.arange(int(lengths.sum())) + np.repeat(self.start[live] - before, lengths)
        new_lines = np.zeros((max(len(rows) * 2, 1024), LINE_WIDTH), dtype=np.int32)
        new_lines[:len(rows)] = self.lines[rows]
        cap = max(2 * len(live), 1024)
        start = np.zeros(cap, np.int64)
        start[1:len(live)] = np.cumsum(lengths)[:-1] if len(live) else []
        length = np.zeros(cap, np.int32)
        length[:len(live)] = lengths
        constants = np.zeros((cap, self.n_constants), np.float64)
        constants[:len(live)] = self.constants[live]
        self.lines, self.start, self.length, self.constants = new_lines, start, length, constants
        self.n_lines, self.n_programs = len(rows), len(live)
        return remap

    def compile(self, n_obs: int):
        """Effective code of every program: ``(code, code_start, code_length)``."""
        n = self.n_programs
        return kernels.compile_programs(
            self.lines[:self.n_lines], self.start[:n], self.length[:n], OPERAND_TYPES,
            n_obs, max(self.n_constants, 1),
        )


__all__ = [
    "FIELD_WEIGHTS",
    "FIELD_P",
    "FIELD_CDF",
    "ProgramParams",
    "random_lines",
    "random_line",
    "random_program",
    "mutate_genome",
    "mutate_unique",
    "ProgramPool",
]
