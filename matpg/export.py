"""Readable agents: effective programs as formulas, and the graph as text or Graphviz DOT."""

from __future__ import annotations

import numpy as np

from . import kernels
from .champion import reachable
from .kernels import INSTRUCTIONS, N_REGISTERS, OPERAND_TYPES, TEAM_VERTEX
from .population import Population

ACTION_NAMES = ("bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot")
_INFIX = {"sub": "-", "add": "+", "mul": "*", "div": "/"}


def _effective_code(pop: Population, pid: int) -> tuple[np.ndarray, np.ndarray]:
    lines, constants = pop.programs.genome(pid)
    code, _, _ = kernels.compile_programs(
        np.ascontiguousarray(lines), np.zeros(1, np.int64), np.array([len(lines)], np.int32),
        OPERAND_TYPES, pop.pp.n_obs, max(pop.pp.n_constants, 1))
    return code, constants


def _name(index: int) -> str:
    return f"r{index}" if index < N_REGISTERS else f"o{index - N_REGISTERS}"


def _operand(index: int, env: dict) -> str:
    if index < N_REGISTERS:
        return env.get(index, "0")
    return f"o{index - N_REGISTERS}"


def _expression(op: int, a: str, b: str, c: float, d: float, p: int = 6) -> str:
    name = INSTRUCTIONS[op]
    if name in _INFIX:
        return f"({a} {_INFIX[name]} {b})"
    if name == "max":
        return f"max({a}, {b})"
    if name == "mod":
        return f"fmod({a}, {b})"
    if name == "subC":
        return f"({a}*{c:.{p}g} - {b}*{d:.{p}g})"
    if name == "addC":
        return f"({a}*{c:.{p}g} + {b}*{d:.{p}g})"
    if name == "mulC":
        return f"({a}*{b}*{c:.{p}g})"
    if name == "divC":
        return f"(({a}/{b})*{c:.{p}g})"
    if name.endswith("C"):
        return f"{name[:-1]}({a}*{c:.{p}g})"
    return f"{name}({a})"


def program_lines(pop: Population, pid: int) -> list[str]:
    """Effective lines of program ``pid`` as assignments (``r2 = (o3 * r1)``)."""
    code, constants = _effective_code(pop, pid)
    c = constants if len(constants) else np.zeros(1)
    out = []
    for op, dst, a, b, ci, di in code:
        expr = _expression(int(op), _name(int(a)), _name(int(b)), c[ci], c[di])
        out.append(f"r{dst} = {expr}")
    return out


def program_formula(pop: Population, pid: int, max_length: int = 2000,
                    digits: int = 6) -> str:
    """Register 0 of program ``pid`` as one formula over the observation ``o0..``.

    Registers start at 0; constants are written with ``digits`` significant digits (17
    reproduces the kernel's results); the formula is cut at ``max_length`` characters.
    """
    code, constants = _effective_code(pop, pid)
    c = constants if len(constants) else np.zeros(1)
    env: dict[int, str] = {}
    for op, dst, a, b, ci, di in code:
        env[int(dst)] = _expression(int(op), _operand(int(a), env), _operand(int(b), env),
                                    c[ci], c[di], digits)
        if len(env[int(dst)]) > max_length:
            env[int(dst)] = env[int(dst)][:max_length] + "..."
    return env.get(0, "0")


def to_text(pop: Population, root: int) -> str:
    """The agent at ``root``: every vertex, its edges and their programs as formulas."""
    g = pop.graph
    out = []
    for v in reachable(pop, root):
        kind = "team" if g.kind[v] == TEAM_VERTEX else "action vertex"
        out.append(f"{kind} {v}{' (root)' if v == root else ''}:")
        for e in range(g.n_edges[v]):
            pid, target = int(g.edge_program[v, e]), int(g.edge_target[v, e])
            if g.kind[v] == TEAM_VERTEX:
                label = f"-> vertex {target}, bid"
            else:
                name = ACTION_NAMES[target] if target < len(ACTION_NAMES) else str(target)
                label = f"action {target} ({name}) = tanh"
            out.append(f"  edge {e}: {label} = program {pid}")
            out.append(f"    {program_formula(pop, pid)}")
    return "\n".join(out)


def to_dot(pop: Population, root: int) -> str:
    """Graphviz DOT of the agent at ``root`` (teams as boxes, action vertices as ellipses)."""
    g = pop.graph
    lines = ["digraph agent {", "  rankdir=TB;"]
    for v in reachable(pop, root):
        if g.kind[v] == TEAM_VERTEX:
            lines.append(f'  v{v} [shape=box, label="team {v}"];')
            for e in range(g.n_edges[v]):
                lines.append(f'  v{v} -> v{g.edge_target[v, e]} [label="p{g.edge_program[v, e]}"];')
        else:
            classes = ",".join(str(int(t)) for t in g.edge_target[v, :g.n_edges[v]])
            lines.append(f'  v{v} [shape=ellipse, label="action {v}\\nclasses {classes}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def vertex_usage(policy, root: int, env, seeds, options=None) -> "pd.DataFrame":
    """Which action vertex acts, per obstacle index in the observation.

    Plays one episode per seed on the batched environment ``env`` (all in lockstep) and
    counts, at every step, the action vertex the agent reaches, keyed by the observation's
    obstacle index (column 17 of the obstacle env; ``-1`` for plain environments).

    Returns:
        DataFrame with columns ``obstacle, vertex, steps, share`` (share of that obstacle's
        steps).
    """
    import pandas as pd

    seeds = list(seeds)
    n = min(len(seeds), env.n_sims)
    counts: dict[tuple[int, int], int] = {}
    for start in range(0, len(seeds), n):
        chunk = seeds[start:start + n]
        for s, seed in enumerate(chunk):
            env.reset(s, int(seed), options)
        active = np.zeros(env.n_sims, dtype=bool)
        active[:len(chunk)] = True
        roots = np.full(env.n_sims, root, dtype=np.int32)
        for _ in range(env.max_steps):
            obs = env.observations()
            reached = policy.reached(roots, obs)
            index = obs[:, 17].astype(int) if obs.shape[1] > 17 else np.full(len(obs), -1)
            for i in np.flatnonzero(active):
                key = (int(index[i]), int(reached[i]))
                counts[key] = counts.get(key, 0) + 1
            _, done = env.step(policy.act(roots, obs), active)
            active &= ~done
            if not active.any():
                break
    df = pd.DataFrame([(o, v, c) for (o, v), c in sorted(counts.items())],
                      columns=["obstacle", "vertex", "steps"])
    df["share"] = df["steps"] / df.groupby("obstacle")["steps"].transform("sum")
    return df
