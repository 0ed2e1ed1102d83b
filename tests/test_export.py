"""Exported formulas compute what the kernel computes."""

import math

import numpy as np

from matpg.export import program_formula, program_lines, to_dot, to_text
from matpg.population import GraphParams, Population
from matpg.program import ProgramParams


def _namespace(obs):
    def ieee(fn):
        def f(x):
            try:
                return fn(x)
            except (ValueError, OverflowError):
                return {math.exp: math.inf}.get(fn, math.nan)
        return f

    ns = {f"o{i}": float(v) for i, v in enumerate(obs)}
    ns.update(exp=ieee(math.exp), log=ieee(math.log), cos=ieee(math.cos), sin=ieee(math.sin),
              tan=ieee(math.tan), max=lambda a, b: b if a < b else a,
              fmod=lambda a, b: math.nan if b == 0 or math.isinf(a) else math.fmod(a, b))
    return ns


def test_formulas_evaluate_to_kernel_results():
    pop = Population(ProgramParams(n_obs=6, init_max_lines=12,
                                   instructions=(0, 1, 2, 4, 7, 8, 11, 12, 13, 17, 18)),
                     GraphParams(n_actions=6, n_roots=10))
    pop.initialise(np.random.default_rng(4))
    obs = np.random.default_rng(5).uniform(-1, 1, (3, 6))
    policy = pop.policy()
    n = pop.programs.n_programs
    kernel = policy.run_programs(np.arange(n), obs)
    for pid in range(n):
        formula = program_formula(pop, pid, digits=17)
        for i in range(len(obs)):
            with np.errstate(all="ignore"):
                value = eval(formula, {"__builtins__": {}}, _namespace(obs[i]))  # noqa: S307
            assert math.isclose(value, kernel[i, pid], rel_tol=1e-9, abs_tol=1e-12) or (
                math.isnan(value) and math.isnan(kernel[i, pid])), (pid, formula)
        assert len(program_lines(pop, pid)) == policy.code_length[pid]


def test_graph_text_and_dot():
    pop = Population(ProgramParams(n_obs=6, init_max_lines=5),
                     GraphParams(n_actions=6, n_roots=6, team_ratio=0.34))
    pop.initialise(np.random.default_rng(1))
    team = int([r for r in pop.roots() if pop.graph.kind[r] == 1][0])
    text = to_text(pop, team)
    assert f"team {team} (root):" in text and text.count("action vertex") == 2
    dot = to_dot(pop, team)
    assert dot.startswith("digraph") and dot.count("->") == 2


def test_vertex_usage_counts_every_step_on_reachable_action_vertices():
    from matpg.champion import reachable
    from matpg.export import vertex_usage
    from matpg.obstacle_batch import ENV_ID, ObstacleBatchEnv
    from matpg.tasks import EnvSpec

    pop = Population(ProgramParams(n_obs=19, init_max_lines=8),
                     GraphParams(n_actions=6, n_roots=6, team_ratio=0.34))
    pop.initialise(np.random.default_rng(2))
    team = int([r for r in pop.roots() if pop.graph.kind[r] == 1][0])
    env = ObstacleBatchEnv(EnvSpec(ENV_ID, {"obstacles": [0, 1]}, max_steps=30), 3)
    table = vertex_usage(pop.policy(), team, env, range(5))
    assert set(table["obstacle"]) <= {0, 1}
    assert set(table["vertex"]) <= set(reachable(pop, team).tolist()) - {team}
    assert table["steps"].sum() <= 5 * 30
    assert np.allclose(table.groupby("obstacle")["share"].sum(), 1.0)
