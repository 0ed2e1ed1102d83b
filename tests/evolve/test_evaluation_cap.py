"""``evaluation.max_evaluations``: a root plays its episodes each generation while it has
fewer than ``max_evaluations`` episodes per task recorded, and never once it has them
(its mean score is then final)."""

import numpy as np

from matpg.config import load_config
from matpg.core.population import Population
from matpg.evolve.train import Run


def test_roots_at_the_evaluation_cap_are_not_played_again(tiny, tmp_path, monkeypatch):
    cap = 2  # the tiny config plays 2 episodes: a surviving root is at the cap at once
    cfg = load_config(tiny, overrides={"evaluation.max_evaluations": cap, "generations": 2})
    assert cfg.evaluation.episodes == 2
    seen = []
    real_record = Population.record

    def record(self, roots, sums, counts):
        live = self.roots()
        before = self.score_count[live].copy()
        # played: exactly the roots below the cap
        assert sorted(roots.tolist()) == sorted(live[before < cap].tolist())
        seen.append((len(live), len(roots), int((before >= cap).sum())))
        return real_record(self, roots, sums, counts)

    monkeypatch.setattr(Population, "record", record)
    run = Run(cfg, tmp_path / "run", workers=1)
    run.run(progress=False)
    assert len(seen) == 2
    assert seen[0][2] == 0  # generation 0: every root new
    # generation 1: the survivors (elites) had their 2 episodes and were not played
    assert all(capped > 0 and played == live - capped for live, played, capped in seen[1:])
    counts = run.pop.score_count[run.pop.roots()]
    assert set(np.unique(counts).tolist()) <= {0, cap}
