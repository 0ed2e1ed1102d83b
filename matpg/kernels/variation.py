"""Program mutation with the caller's ``numpy.random.Generator``, in Numba.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from matpg.kernels.constants import (
    JIT_OPTIONS,
    LINE_WIDTH,
    N_REGISTERS,
    N_SLOTS,
    SOURCE_CONSTANTS,
    SOURCE_OBSERVATION,
    SOURCE_REGISTERS,
)
from matpg.kernels.interpreter import run_genome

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
    has ``not abs(result_i - archive_results[i]) <= tolerance`` (so nan and infinities never
    match); an empty archive makes every genome unique.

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


