"""Pinned results of the variation operators: the same draws, in the same order, forever.

A paper-scale run is resumed by newer code, so a speed-up of mutation, selection or
compaction must leave every population as it was. Each case runs a few synthetic
generations (random scores, archive entries recorded as training records them, selection,
refill, removal) and hashes the population's arrays, its mutation counters and the
Generator's state after every generation. The digests were computed with the code before
the speed-ups of issue 12 (commit 5afffff), whose operators called NumPy's Generator
methods directly. The instructions are the arithmetic ones only, so that the digests do
not depend on the platform's math library (exp, log, cos, ...).
"""

import hashlib

import numpy as np
import pytest

from matpg.config import config_from_dict
from matpg.core.population import Population, build_params
from matpg.evolve.train import select

ARITHMETIC = [0, 1, 2, 3, 4, 10, 11, 12, 13, 14]  # sub add mul div max mod subC addC mulC divC

PINNED = {
    ("maple", "tournament"): ("628c9755325f3a2aa0de79fc", (49, 175, 126)),
    ("maple", "lexicase"): ("0f25be79bfc95288bd0469d9", (48, 144, 96)),
    ("matpg", "tournament"): ("3878575ad906f5ae1a15c4b0", (58, 247, 189)),
    ("matpg", "lexicase"): ("d761b6012a56ef8d3f3a6f05", (60, 136, 76)),
}


def _digest(algo: str, method: str, generations: int = 5, n_roots: int = 40,
            n_obs: int = 17, n_actions: int = 6):
    n_tasks = 2 if method == "lexicase" else 1
    cfg = config_from_dict({"graph": {"algorithm": algo, "n_roots": n_roots},
                            "selection": {"method": method},
                            "program": {"instructions": ARITHMETIC, "init_max_lines": 30}})
    pop = Population(*build_params(cfg, n_obs, n_actions), n_tasks=n_tasks)
    rng = np.random.default_rng([7, n_tasks])
    pop.initialise(rng)
    h = hashlib.sha256()
    for gen in range(generations):
        pop.generation = gen
        roots = pop.roots()
        policy = pop.policy()
        pop.record(roots, rng.normal(size=(len(roots), n_tasks)),
                   np.ones(len(roots), np.int32))
        for _ in range(30):
            root = int(roots[rng.integers(len(roots))])
            obs = rng.normal(size=n_obs)
            executed = policy.executed_programs(root, obs)
            pid = int(executed[rng.integers(len(executed))])
            pop.archive.add(pid, obs, policy.run_programs(np.array([pid]), obs[None, :])[0, 0])
        out = select(cfg, pop, roots, pop.mean_scores(roots), rng)
        pop.reset_mutation_stats()
        pop.refill(out.parent_pool, out.targets, out.removed, rng, deleted=out.deleted)
        h.update(repr(sorted(pop.mutation_stats.items())).encode())
        pop.remove_roots(out.removed)
        for k, v in sorted(pop.to_arrays().items()):
            h.update(k.encode())
            h.update(np.ascontiguousarray(v).tobytes())
        h.update(repr(rng.bit_generator.state).encode())
    stats = pop.mutation_stats
    return h.hexdigest()[:24], (stats["programs"], stats["rounds"], stats["rejections"])


@pytest.mark.parametrize(("algo", "method"), list(PINNED))
def test_populations_are_those_of_the_original_operators(algo, method):
    digest, stats = _digest(algo, method)
    want_digest, want_stats = PINNED[(algo, method)]
    assert stats == want_stats  # (programs mutated, rounds, archive rejections) last gen
    assert digest == want_digest
