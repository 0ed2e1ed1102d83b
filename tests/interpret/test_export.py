"""Readable agents: formulas over named inputs (text and LaTeX) compute what the kernel
computes, the graph's text, DOT and picture, statistics, usage and decision traces."""

import math
import re
import shutil

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from matpg.cli import app
from matpg.core.champion import load_champion, reachable
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.interpret.export import agent_statistics, to_dot, to_latex, to_text, vertex_labels
from matpg.interpret.formulas import (
    OBSTACLE_INPUTS,
    Const,
    Input,
    Names,
    Op,
    op,
    program_formula,
    program_lines,
)
from tests.conftest import hard_observations


def _ieee(fn, special):
    def f(x):
        try:
            return np.float64(fn(float(x)))
        except (ValueError, OverflowError):
            return np.float64(special(float(x)))
    return f


def _namespace(names, obs):
    """Formula variables as NumPy float64 (IEEE division) and the IEEE math functions."""
    def fmod(a, b):
        try:
            return np.float64(math.fmod(float(a), float(b)))
        except ValueError:
            return np.float64(math.nan)

    ns = {name: np.float64(v) for name, v in zip(names.inputs, obs, strict=True)}
    ns.update(exp=_ieee(math.exp, lambda x: math.inf),
              log=_ieee(math.log, lambda x: -math.inf if x == 0 else math.nan),
              cos=_ieee(math.cos, lambda x: math.nan), sin=_ieee(math.sin, lambda x: math.nan),
              tan=_ieee(math.tan, lambda x: math.nan), fmod=fmod, max=max, inf=math.inf,
              nan=math.nan, NaN=math.nan)
    return ns


def _braces(text, start):
    """Index of the brace closing the one at ``start``."""
    depth = 0
    for i in range(start, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return i
    raise ValueError(text)


def latex_to_python(tex):
    """The formulas' LaTeX back to a Python expression."""
    s = re.sub(r"\\mathrm\{((?:[^{}\\]|\\_)+)\}", lambda m: m[1].replace(r"\_", "_"), tex)
    s = re.sub(r"o_\{(\d+)\}", r"o\1", s)
    s = re.sub(r"([\d.]+) \\times 10\^\{(-?\d+)\}", r"\1e\2", s)
    for old, new in [(r"\left(", "("), (r"\right)", ")"), (r"\cdot", "*"), (r"\infty", "inf"),
                     (r"\operatorname{fmod}", "fmod"), (r"\max", "max"), (r"\exp", "exp"),
                     (r"\log", "log"), (r"\cos", "cos"), (r"\sin", "sin"), (r"\tan", "tan")]:
        s = s.replace(old, new)
    while (i := s.rfind(r"\frac{")) >= 0:
        a_end = _braces(s, i + 5)
        b_end = _braces(s, a_end + 1)
        s = f"{s[:i]}(({s[i + 6:a_end]})/({s[a_end + 2:b_end]})){s[b_end + 1:]}"
    return s


def _same(value, expected):
    return (np.isnan(value) and np.isnan(expected)) or \
        np.float64(value).tobytes() == np.float64(expected).tobytes()


def test_text_and_latex_formulas_evaluate_to_the_kernel_result(rng):
    pop = Population(ProgramParams(n_obs=19, init_max_lines=16),
                     GraphParams(n_actions=6, n_roots=60))
    pop.initialise(np.random.default_rng(4))
    names = Names.for_env("Obstacles/HalfCheetahObstacles-v0", 19, 6)
    obs = np.concatenate([rng.uniform(-3, 3, (6, 19)), hard_observations(rng, 6, 19)])
    n = pop.programs.n_programs
    kernel = pop.policy().run_programs(np.arange(n), obs)
    checked = 0
    for pid in range(n):
        text = program_formula(pop, pid, names, max_length=10**5, digits=None)
        latex = program_formula(pop, pid, names, max_length=10**5, digits=None, latex=True)
        assert text is not None and latex is not None
        python = latex_to_python(latex)
        for i in range(len(obs)):
            with np.errstate(all="ignore"):
                from_text = eval(text, {"__builtins__": {}}, _namespace(names, obs[i]))  # noqa: S307
                from_latex = eval(python, {"__builtins__": {}}, _namespace(names, obs[i]))  # noqa: S307
            assert _same(from_text, kernel[i, pid]), (pid, text)
            assert _same(from_latex, kernel[i, pid]), (pid, latex, python)
            checked += 1
        assert len(program_lines(pop, pid, names)) == pop.policy().code_length[pid]
    assert checked == n * len(obs)


def test_simplification_is_ieee_exact_only():
    x = Input(0)
    assert op("mul", x, Const(1.0)) == x and op("div", x, Const(1.0)) == x
    assert op("sub", x, Const(0.0)) == x and op("add", Const(-0.0), x) == x
    assert op("mul", Const(-1.0), x) == Op("neg", (x,)) and op("neg", op("neg", x)) == x
    assert op("cos", op("mul", Const(0.0), Const(0.3))) == Const(1.0)
    assert math.isnan(op("fmod", x, Const(0.0)).value)
    assert math.isnan(op("add", x, Const(math.nan)).value)
    assert op("max", x, Const(math.nan)) == Op("max", (x, Const(math.nan)))
    # Not exact for every x: 0*inf is nan, -0 + 0 is +0, inf - inf is nan.
    for kept in (op("mul", Const(0.0), x), op("add", x, Const(0.0)), op("sub", x, x),
                 op("sub", x, Const(-0.0)), op("mul", x, Const(2.0))):
        assert isinstance(kept, Op)
    names = Names.generic(1, 0)
    assert program_formula.__name__ and op("sub", Const(0.0), x) == Op("sub", (Const(0.0), x))
    from matpg.interpret.formulas import render

    assert render(op("sub", x, op("sub", x, x)), names) == "o0 - (o0 - o0)"
    assert render(op("mul", op("mul", x, x), Const(-2.0)), names) == "o0*o0*(-2)"
    assert render(op("neg", op("add", x, x)), names, latex=True) == \
        r"-\left(o_{0} + o_{0}\right)"


def test_names_by_meaning():
    names = Names.for_env("Obstacles/HalfCheetahObstacles-v0", 19, 6)
    assert names.inputs[:2] == ("torso_z", "torso_pitch") and names.inputs[11] == "bthigh_vel"
    assert names.inputs[17:] == ("obstacle_id", "obstacle_distance")
    assert names.inputs == OBSTACLE_INPUTS
    assert names.actions == ("bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot")
    assert Names.for_env("HalfCheetah-v5", 17, 6).inputs[-1] == "ffoot_vel"
    assert Names.for_env("HalfCheetah-v5", 18, 6).inputs[0] == "o0"
    assert Names.for_env("Pendulum-v1", 3, 1) == Names(("o0", "o1", "o2"), ("a0",))


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # pydot on new pyparsing
def test_graph_text_latex_dot_and_statistics(champions):
    pydot = pytest.importorskip("pydot")
    champ = load_champion(champions["matpg"])
    pop, root = champ.population, champ.root
    names = Names.for_env(champ.config.env.id, 19, 6)
    labels = vertex_labels(pop, root)
    assert labels[root] == "T0" and sorted(labels) == reachable(pop, root).tolist()
    stats = agent_statistics(pop, root)
    assert stats["teams"] >= 2 and stats["teams"] + stats["action_vertices"] == len(labels)
    text = to_text(pop, root, names)
    assert f"T0 (team, root; vertex {root}):" in text and "bthigh" in text
    assert text.count("action vertex;") == stats["action_vertices"]
    latex = to_latex(pop, root, names)
    assert latex.count(r"\begin{align*}") == len(labels) and r"\mathrm{bid}_{T0 \to" in latex
    dot = to_dot(pop, root, names)
    (graph,) = pydot.graph_from_dot_data(dot)
    nodes = {n.get_name() for n in graph.get_nodes()} - {"node", "edge"}
    assert nodes == set(labels.values())
    g = pop.graph
    team_edges = sum(int(g.n_edges[v]) for v in labels if g.kind[v] == 1)
    assert len(graph.get_edges()) == team_edges


def test_show_writes_graph_dot_and_picture(champions, tmp_path):
    picture = tmp_path / "graph.svg"
    result = CliRunner().invoke(app, ["show", str(champions["matpg"]), "--graph", str(picture),
                                      "--latex"])
    # Without Graphviz the picture is not drawn: said, and exit code 2 (the DOT file is
    # written all the same).
    assert result.exit_code == (0 if shutil.which("dot") else 2), result.output
    assert r"\begin{align*}" in result.output
    assert (tmp_path / "graph.dot").read_text().startswith("digraph")
    if shutil.which("dot"):
        assert picture.read_text().lstrip().startswith("<?xml") and "T0" in picture.read_text()
    else:
        assert "apt-get install graphviz" in result.output and not picture.exists()
    bad = CliRunner().invoke(app, ["show", str(champions["matpg"]), "--graph", "g.jpg"])
    assert bad.exit_code == 2 and "--graph" in bad.output


def test_vertex_usage_counts_every_step_on_reachable_action_vertices():
    from matpg.envs.batch import EnvSpec
    from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv
    from matpg.interpret.export import vertex_usage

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
    assert (table["instructions"] >= 0).all()


def test_decision_trace_follows_the_path_of_act(champions, tmp_path):
    from matpg.analysis.plots import plot_decision_trace
    from matpg.interpret.trace import COLUMNS, obstacle_centres, path_shares, play_episode

    champ = load_champion(champions["matpg"])
    rows = []
    trace = play_episode(champ, seed=2, max_steps=25, on_step=lambda sim, row: rows.append(
        champ.policy.path(champ.root, sim._get_obs())))
    assert list(trace.columns) == COLUMNS and len(trace) == len(rows) == 25
    labels = vertex_labels(champ.population, champ.root)
    assert trace["path"].tolist() == [">".join(labels[v] for v in p) for p in rows]
    assert trace["path"].str.startswith("T0>").all() and set(trace["obstacle"]) <= {0, 1}
    assert np.allclose(path_shares(trace).groupby("obstacle")["share"].sum(), 1.0)
    assert len(obstacle_centres(trace)) >= 1
    assert len(plot_decision_trace(trace, obstacle_centres(trace)).axes) == 1

    out = tmp_path / "trace.csv"
    result = CliRunner().invoke(app, ["show", str(champions["matpg"]), "--trace", str(out),
                                      "--seed", "2", "--obstacles", "1", "--usage", "2"])
    assert result.exit_code == 0, result.output
    written = pd.read_csv(out)
    assert set(written["obstacle"]) == {1} and (tmp_path / "trace.png").exists()
    assert "instructions executed per step" in result.output
    bad = CliRunner().invoke(app, ["show", str(champions["matpg"]), "--obstacles", "9"])
    assert bad.exit_code == 2 and "no obstacle 9" in bad.output
