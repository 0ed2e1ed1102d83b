"""Behaviour sharing: equal effective graphs get one id, and sharing never changes a result."""

from pathlib import Path

import numpy as np
import pandas as pd

from matpg.config import load_config
from matpg.core.population import GraphParams, Population
from matpg.core.program import ProgramParams
from matpg.evaluate import sharing
from matpg.evaluate.jobs import Jobs, Results
from matpg.evolve.train import SHARING_COLUMNS, TIMING_COLUMNS, train
from matpg.kernels.constants import ACTION_VERTEX, TEAM_VERTEX

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "experiments" / "obstacles" / "smoke_lexi_matpg.yaml"


def _pop():
    pop = Population(ProgramParams(n_obs=5, init_max_lines=6),
                     GraphParams(n_actions=6, n_roots=9, team_ratio=0.34))
    pop.initialise(np.random.default_rng(0))
    return pop


def _line(instruction, destination, *slots):
    """A genome line: (instruction, destination, source0, location0, ...)."""
    line = np.zeros(10, np.int32)
    line[0], line[1] = instruction, destination
    for i, (src, loc) in enumerate(slots):
        line[2 + 2 * i], line[3 + 2 * i] = src, loc
    return line


def test_clones_share_an_id_and_a_different_program_does_not():
    pop = _pop()
    roots = pop.roots()
    team = int(roots[pop.graph.kind[roots] == TEAM_VERTEX][0])
    action = int(roots[pop.graph.kind[roots] == ACTION_VERTEX][0])
    team_clone, action_clone = pop._clone(team), pop._clone(action)
    other = pop._clone(action)
    programs, classes = pop.graph.edges(other)
    # r0 = o0 + o1: surely not the program it replaces (a fresh random one)
    pid = pop.programs.add(np.array([_line(1, 0, (2, 0), (2, 1))]), np.zeros(10))
    pop.graph.set_edges(other, [pid, *programs[1:]], classes)
    ids = sharing.behaviour_ids(pop.policy(), np.array([team, action, team_clone,
                                                        action_clone, other]))
    assert ids[0] == ids[2] and ids[1] == ids[3]
    assert len(set(ids[[0, 1, 4]].tolist())) == 3


def test_introns_and_unread_constants_do_not_change_the_id():
    pop = _pop()
    # r0 = o0 * c0 + o1 * c1 (addC reads constants c0, c1)
    effective = _line(12, 0, (2, 0), (2, 1), (1, 0), (1, 1))
    intron = _line(2, 5, (2, 3), (2, 4))  # writes r5, never read
    constants = np.arange(10, dtype=np.float64) + 1.0
    a = pop.programs.add(np.array([effective]), constants)
    b = pop.programs.add(np.array([intron, effective, intron]), constants)
    changed = constants.copy()
    changed[7] = -3.0  # a constant no effective line reads
    c = pop.programs.add(np.array([effective]), changed)
    read = constants.copy()
    read[1] = -3.0  # a constant the program reads
    d = pop.programs.add(np.array([effective]), read)
    vertices = [pop._new_vertex(ACTION_VERTEX, [p], [2]) for p in (a, b, c, d)]
    ids = sharing.behaviour_ids(pop.policy(), np.array(vertices))
    assert ids[0] == ids[1] == ids[2] != ids[3]


def test_share_plays_each_group_once_and_keeps_every_capture():
    # roots 0..3 with behaviour ids 0, 1, 0, 0 on two seeds; captures at steps 5 and 7
    roots = np.repeat(np.arange(4), 2).astype(np.int32)
    ids = np.repeat([0, 1, 0, 0], 2)
    seeds = np.tile([10, 11], 4).astype(np.int64)
    capture = np.full(8, -1, np.int32)
    capture[[4, 6]] = [5, 7]  # roots 2 and 3 on seed 10, at different steps
    jobs = Jobs(roots, seeds, np.zeros(8, np.int32), capture)
    played, source = sharing.share(jobs, ids)
    # behaviour 0 seed 10: captures 5 and 7 (two jobs); seed 11: one; behaviour 1: two
    assert len(played) == 5
    res = Results(np.arange(5.0), np.arange(5, dtype=np.int32) + 100,
                  np.arange(5.0)[:, None] * np.ones((5, 3)), np.zeros(5, np.int32))
    out = sharing.expand(res, source, jobs)
    # every job got the result of a played job of the same behaviour, seed and task
    for j in range(8):
        k = source[j]
        assert ids[roots == played.roots[k]][0] == ids[j]
        assert played.seeds[k] == seeds[j]
        if capture[j] >= 0:
            assert played.capture[k] == capture[j]
            assert not np.isnan(out.captured[j]).any()
        else:
            assert np.isnan(out.captured[j]).all()
    # root 0 on seed 10 copies the capturing job of root 2; root 3's capture plays alone
    assert source[0] == source[4] != source[6]
    assert source[5] == source[7] == source[1]


def test_training_with_sharing_equals_training_without(tmp_path):
    # 60 roots: enough for offspring that behave like their parents (18 share nothing)
    cfg = load_config(SMOKE, {"env.obstacles": [0, 1], "generations": 3, "graph.n_roots": 60,
                              "env.max_steps": 30, "validation.every": 2})
    train(cfg, tmp_path / "shared", workers=1, progress=False, share=True)
    train(cfg, tmp_path / "plain", workers=1, progress=False, share=False)
    drop = [*TIMING_COLUMNS, *SHARING_COLUMNS]
    a = pd.read_csv(tmp_path / "shared" / "metrics.csv")
    b = pd.read_csv(tmp_path / "plain" / "metrics.csv")
    pd.testing.assert_frame_equal(a.drop(columns=drop), b.drop(columns=drop))
    assert (b["n_played"] == b["n_episodes"]).all()
    assert (a["n_played"] < a["n_episodes"]).any(), "nothing shared"
    for gen in range(3):
        name = f"scores/gen_{gen:05d}.npy"
        assert np.array_equal(np.load(tmp_path / "shared" / name),
                              np.load(tmp_path / "plain" / name))
    with np.load(tmp_path / "shared" / "checkpoint.npz") as x, \
            np.load(tmp_path / "plain" / "checkpoint.npz") as y:
        assert x.files == y.files
        for k in x.files:
            assert np.array_equal(x[k], y[k], equal_nan=True), k
