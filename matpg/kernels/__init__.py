"""Every jitted function of matpg: arrays in, arrays out, never a config object.

One module per concern: :mod:`.constants` (the layout of genomes and graphs, the Numba
options), :mod:`.interpreter` (compiling and running programs, bids, actions),
:mod:`.variation` (program mutation), :mod:`.env_step` (the environments' arithmetic after
the physics) and :mod:`.batch` (bookkeeping of batched simulations). Everything public is
re-exported here, so ``kernels.act`` names the same function as
``kernels.interpreter.act``.
"""

from matpg.kernels.batch import (
    copy_rows,
    fork_classes,
    partition,
)
from matpg.kernels.constants import (
    ACTION_VERTEX,
    INSTRUCTIONS,
    JIT_OPTIONS,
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
from matpg.kernels.env_step import (
    floor_switches,
    half_cheetah_after,
    half_cheetah_before,
    obstacle_after_step,
)
from matpg.kernels.interpreter import (
    act,
    act_rows,
    apply_instruction,
    compile_programs,
    count_instructions,
    reached_vertices,
    run_genome,
    run_program,
    run_programs,
)
from matpg.kernels.variation import (
    SOURCE_COUNTS,
    SOURCE_TABLE,
    mutate_genome,
    mutate_unique,
)

__all__ = [
    "ACTION_VERTEX",
    "INSTRUCTIONS",
    "JIT_OPTIONS",
    "LINE_WIDTH",
    "N_INSTRUCTIONS",
    "N_REGISTERS",
    "N_SLOTS",
    "OPERAND_TYPES",
    "SOURCE_CONSTANTS",
    "SOURCE_COUNTS",
    "SOURCE_OBSERVATION",
    "SOURCE_REGISTERS",
    "SOURCE_TABLE",
    "TEAM_VERTEX",
    "act",
    "act_rows",
    "apply_instruction",
    "compile_programs",
    "copy_rows",
    "count_instructions",
    "floor_switches",
    "fork_classes",
    "half_cheetah_after",
    "half_cheetah_before",
    "mutate_genome",
    "mutate_unique",
    "obstacle_after_step",
    "partition",
    "reached_vertices",
    "run_genome",
    "run_program",
    "run_programs",
]
