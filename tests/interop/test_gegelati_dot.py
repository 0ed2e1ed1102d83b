"""Gegelati graph files: parsing, import as champions, export and the round trip, and the
one-line errors of malformed or unsupported files."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from matpg.cli import app
from matpg.interop.gegelati import GegelatiError, graph_arrays, parse_dot, read_dot, to_dot
from matpg.interop.gegelati_champion import dot_champion
from tests.conftest import hard_observations
from tests.helpers import NO_REFERENCE, REFERENCE, one_line_error
from tests.interop import reference

DATA = Path(__file__).resolve().parents[1] / "data" / "gegelati"
MAPLE_HC = DATA / "maple_half_cheetah_2.dot"
MATPG_IDP = DATA / "matpg_inverted_double_pendulum_0.dot"
AGENTS = REFERENCE / "gecco2025" / "agents"


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def _act(pop, root, obs):
    return pop.policy().act(np.full(len(obs), root, np.int32), obs)


def test_parse_maple_file():
    g = read_dot(MAPLE_HC)
    assert g.root == "A309646" and not g.teams
    assert [c for _, c in g.actions["A309646"]] == [0, 1, 2, 3, 4, 5]
    p = g.programs["P1883524"]
    assert p.action is True and len(p.lines) == 6
    assert p.lines[2] == (17, 4, [(0, 0), (1, 4)])
    assert p.constants[2] == (-1.234409, -0.804560)


def test_parse_matpg_file_with_teams():
    g = read_dot(MATPG_IDP)
    assert g.root == "T100679"
    assert g.teams["T100679"] == [("P720395", "A56588"), ("P720396", "A130689"),
                                  ("P720397", "A150465")]
    assert g.actions["A150465"] == [("P720400", 0)]  # declared twice, kept once
    assert g.programs["P720395"].action is False


def test_import_maps_lines_and_constants():
    g = read_dot(MAPLE_HC)
    pop, root, cfg, _, _ = dot_champion(g, "half_cheetah")
    assert cfg.env.id.endswith("GegelatiApp/HalfCheetah-v0") and cfg.graph.algorithm == "maple"
    assert cfg.program.n_constants == 12  # 2 x the longest program (6 lines)
    lines, constants = pop.programs.genome(2)
    # 17|4&0|0#1|4 (cosC): r4 = cos(r0 * c0 of line 2); op1 and c1 kept in free slots.
    assert lines[2].tolist() == [17, 4, 0, 0, 1, 4, 2, 4, 1, 5]
    assert constants[4] == -1.234409 and constants[5] == -0.804560


def _maple_hand(o):
    """The six action programs of maple_half_cheetah_2.dot, read by hand from the file
    (registers start at 0; r[12], r[15], r[16] are r4, r7, r0)."""
    a0 = math.log(math.exp(o[7] * 0.751226))
    a1 = math.log(o[16]) if o[16] > 0 else (-math.inf if o[16] == 0 else math.nan)
    r6 = o[14] * -0.108833 + o[15] * 0.453714
    r4 = o[15] + math.cos((o[6] - o[13]) * -1.234409)
    a2 = (r4 + r6) * o[2] * 0.060687
    a3 = o[4] - o[7]
    a4 = math.sin(o[2] * 0.975384 - math.exp(reference.OPS[3](o[2], o[2], 0, 0)) * -0.029438)
    r0 = (o[0] - o[9] + o[4]) * 0.925615 - math.tan(o[11] * 0.094096) * 0.093015
    a5 = r0 * 0.738573 + o[6] * -0.279626
    return [a0, a1, a2, a3, a4, a5]


def _matpg_hand(o):
    """matpg_inverted_double_pendulum_0.dot by hand: three bids, the highest (ties to the
    later edge) picks one of three action vertices of class 0."""
    log9 = math.log(o[9]) if o[9] > 0 else (-math.inf if o[9] == 0 else math.nan)
    bids = [o[3] * log9 * -0.227405, o[3] * (o[9] + o[5]) * -0.227405,
            math.sin(o[3] * 0.952614)]
    bids = [-math.inf if b != b else b for b in bids]
    best = max(i for i in range(3) if bids[i] == max(bids))
    common = o[5] * -0.141370 - o[2] * 2.470212
    if best == 0:
        r2 = o[6] * -0.447753 - o[7] * 0.430592
        a = math.tan((r2 + common) * 0.915448)
    elif best == 1:
        a = o[5] * -0.141370 - o[2] * 2.484950
    else:
        a = (o[4] if o[5] < o[4] else o[5]) + common
    return [a]


def _tanh(values):
    return [math.tanh(-math.inf if v != v else v) for v in values]


def test_first_100_actions_of_an_episode_match_the_hand_formulas():
    """The MAPLE agent's first 100 actions in validation episode 0 of the application's
    half cheetah, each against its programs written out by hand."""
    import gymnasium as gym

    from matpg.envs.gegelati_app import TASKS, VALIDATION_SEED

    g = read_dot(MAPLE_HC)
    pop, root, _, _, _ = dot_champion(g, "half_cheetah")
    policy = pop.policy()
    env = gym.make(TASKS["half_cheetah"].env_id)
    obs, _ = env.reset(seed=VALIDATION_SEED)
    for _ in range(100):
        action = policy.act(np.array([root], np.int32), obs[None, :])[0]
        assert bits(action).tolist() == bits(np.array(_tanh(_maple_hand(obs.tolist())))).tolist()
        obs, *_ = env.step(action)


def test_team_agent_on_a_fixed_sequence_matches_the_hand_formulas(rng):
    """The MATPG agent (a root team, three bids) on 100 fixed observations, with ties
    (o3 = 0 gives three equal bids) and nan."""
    g = read_dot(MATPG_IDP)
    pop, root, _, _, _ = dot_champion(g, "inverted_double_pendulum")
    obs = rng.standard_normal((100, 11))
    obs[::7, 3] = 0.0  # every bid 0 (or -inf): the last edge wins
    obs[::11, 9] = -1.0  # log of a negative: nan bid
    got = _act(pop, root, obs)
    want = np.array([_tanh(_matpg_hand(o.tolist())) for o in obs])
    assert bits(got).tolist() == bits(want).tolist()


@pytest.mark.parametrize("path,task", [(MAPLE_HC, "half_cheetah"),
                                       (MATPG_IDP, "inverted_double_pendulum")])
def test_imported_agent_acts_as_the_reference_evaluator(path, task, rng):
    g = read_dot(path)
    pop, root, _, _, _ = dot_champion(g, task)
    obs = np.concatenate([hard_observations(rng, 400, pop.pp.n_obs),
                          rng.standard_normal((100, pop.pp.n_obs))])
    want = np.array([reference.act(g, o.tolist(), pop.gp.n_actions) for o in obs])
    assert bits(_act(pop, root, obs)).tolist() == bits(want).tolist()


def test_every_published_agent_acts_as_the_reference_evaluator(rng):
    if not AGENTS.is_dir():
        pytest.skip(NO_REFERENCE)
    files = sorted(AGENTS.glob("*/*/out_best.*.dot"))
    assert len(files) == 120
    for path in files:
        algo, task = path.parts[-3], path.parts[-2]
        g = read_dot(path)
        pop, root, _, _, _ = dot_champion(g, task, observations=29 if (
            task == "ant" and algo == "MAPLE") else None)
        obs = np.concatenate([hard_observations(rng, 100, pop.pp.n_obs),
                              rng.standard_normal((100, pop.pp.n_obs))])
        want = np.array([reference.act(g, o.tolist(), pop.gp.n_actions) for o in obs])
        assert bits(_act(pop, root, obs)).tolist() == bits(want).tolist(), path


@pytest.mark.parametrize("path", [MAPLE_HC, MATPG_IDP])
def test_written_file_reads_back_to_the_same_graph(path):
    """Gegelati -> matpg -> Gegelati: the same lines, operands (the unused ones included),
    constants, edges and classes."""
    task = "half_cheetah" if path == MAPLE_HC else "inverted_double_pendulum"
    g = read_dot(path)
    pop, root, _, _, _ = dot_champion(g, task)
    back = parse_dot(to_dot(pop, root))
    assert [p.lines for p in back.programs.values()] == [p.lines for p in g.programs.values()]
    assert [p.constants for p in back.programs.values()] == \
        [p.constants for p in g.programs.values()]
    assert len(back.teams) == len(g.teams) and len(back.actions) == len(g.actions)
    assert sorted(len(e) for e in back.actions.values()) == \
        sorted(len(e) for e in g.actions.values())


def _app_champion(path: Path, team_root: bool) -> Path:
    """A random matpg champion of the application's half cheetah (17 observations), with
    nested teams for the MATPG one (as tests/conftest.py's champions)."""
    from matpg.config import config_from_dict
    from matpg.core.champion import save_champion
    from matpg.core.population import Population, build_params
    from matpg.envs.gegelati_app import TASKS

    cfg = config_from_dict({"env": {"id": TASKS["half_cheetah"].env_id},
                            "graph": {"algorithm": "matpg" if team_root else "maple",
                                      "n_roots": 30, "p_destination_is_action": 0.5},
                            "program": {"init_max_lines": 30}})
    pp, gp = build_params(cfg, 17, 6)
    pop = Population(pp, gp)
    rng = np.random.default_rng(5)
    pop.initialise(rng)
    from tests.helpers import grown_root

    root = grown_root(pop, rng, team_root)
    save_champion(path, pop, root, cfg, generation=2, n_obs=17, n_actions=6)
    return path


@pytest.mark.parametrize("team_root", [True, False])
def test_export_then_import_acts_bit_for_bit_as_the_champion(tmp_path, team_root):
    """matpg export --format gegelati, matpg import, then matpg act on both: the same bits
    on observations with nan, inf, -0 and huge values."""
    champion = _app_champion(tmp_path / "champion.npz", team_root)
    runner = CliRunner()
    dot, back = tmp_path / "agent.dot", tmp_path / "back.npz"
    result = runner.invoke(app, ["export", str(champion), "--format", "gegelati",
                                 "--out", str(dot)])
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["import", str(dot), "--task", "half_cheetah", "--out",
                                 str(back)])
    assert result.exit_code == 0, result.output
    obs = hard_observations(np.random.default_rng(2), 2000, 17)
    np.save(tmp_path / "obs.npy", obs)
    for name in ("champion", "back"):
        result = runner.invoke(app, ["act", str(tmp_path / f"{name}.npz"),
                                     str(tmp_path / "obs.npy"), "--out",
                                     str(tmp_path / f"{name}_actions.npy")])
        assert result.exit_code == 0, result.output
    a, b = np.load(tmp_path / "champion_actions.npy"), np.load(tmp_path / "back_actions.npy")
    assert bits(a).tolist() == bits(b).tolist()
    # and a second round gives the same file
    again = tmp_path / "again.dot"
    assert runner.invoke(app, ["export", str(back), "--format", "gegelati", "--out",
                               str(again)]).exit_code == 0
    first, second = parse_dot(dot.read_text()), parse_dot(again.read_text())
    assert [p.lines for p in first.programs.values()] == \
        [p.lines for p in second.programs.values()]


def test_obstacle_champions_round_trip_through_the_format(champions, rng):
    """Any matpg agent (here the obstacle task's, 19 observations, nested teams): written,
    read back with the same sizes, it acts the same bits."""
    from dataclasses import replace

    from matpg.core.champion import load_champion
    from matpg.core.population import Population

    for path in champions.values():
        champ = load_champion(path)
        pop = champ.population
        arrays, root, n_constants = graph_arrays(parse_dot(to_dot(pop, champ.root)))
        back = Population.from_arrays(arrays, replace(pop.pp, n_constants=n_constants), pop.gp)
        obs = hard_observations(rng, 1000, 19)
        assert bits(_act(back, root, obs)).tolist() == \
            bits(_act(pop, champ.root, obs)).tolist()


# ---------------------------------------------------------------- malformed files
def _edited(tmp_path: Path, old: str, new: str, source: Path = MATPG_IDP) -> Path:
    text = source.read_text()
    assert old in text
    path = tmp_path / "bad.dot"
    path.write_text(text.replace(old, new, 1))
    return path


BAD = {
    "unknown instruction": ("6|7&1|9#1|8", "20|7&1|9#1|8", ["unknown instruction index 20"]),
    "cycle": ("A150465 -> P720400", "A150465 -> P720400\n\t\tT100679 -> P720396 -> T200\n"
              "\t\tT200 [fillcolor=\"#66ddff\"]\n\t\tT200 -> P720397 -> T100679",
              ["cycle"]),
    "missing vertex": ("T100679 -> P720397 -> A150465", "T100679 -> P720397 -> A999",
                       ["undeclared vertex A999"]),
    # One of A56588's two declarations relabelled: the declarations disagree (the label
    # against the edge count is tests/interop/test_error_paths.py's).
    "declared twice": ('label="0"]\n\t\tA130689', 'label="0-1"]\n\t\tA130689',
                       ["A56588", "declared again with another label"]),
    "missing program": ("A130689 -> P720399", "A130689 -> P777",
                        ["undeclared program P777"]),
    "bad source": ("18|0&1|3#1|5", "18|0&2|3#1|5", ["data source 2"]),
    "bad register": ("18|0&1|3#1|5", "18|9&1|3#1|5", ["destination register 9"]),
    "constant count": ("//0.952614|0.360821|", "//0.952614|", ["1 constants for 1 lines"]),
    "not the format": ("digraph{", "digraph{\n\t\tX1 -> Y2", ["not a line"]),
    "program constants": ('P720397 [fillcolor="#cccccc" shape=point label="0"] //',
                          'P720397 [fillcolor="#cccccc" shape=point label="0"] //3|4|',
                          ["program constants"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_file_is_one_line_and_exit_code_2(tmp_path, case):
    old, new, words = BAD[case]
    path = _edited(tmp_path, old, new)
    result = CliRunner().invoke(app, ["import", str(path), "--task", "inverted_double_pendulum",
                                      "--out", str(tmp_path / "c.npz")])
    one_line_error(result, *words)
    assert not (tmp_path / "c.npz").exists()


def test_more_classes_than_the_task_has_actions(tmp_path):
    """A half cheetah agent (6 classes) imported as the pendulum (1 action)."""
    result = CliRunner().invoke(app, ["import", str(MAPLE_HC), "--task",
                                      "inverted_double_pendulum", "--out",
                                      str(tmp_path / "c.npz")])
    one_line_error(result, "more than inverted_double_pendulum's 1 actions")


def test_agent_of_a_bigger_task(tmp_path):
    """Observation 16 cannot be read by an 11-observation task's agent."""
    path = _edited(tmp_path, "0-1-2-3-4-5", "0", MAPLE_HC)
    text = path.read_text().split("\n")
    keep = []
    edges = 0
    for line in text:  # keep one action edge so that the label fits
        if line.strip().startswith("A309646 -> "):
            edges += 1
            if edges > 1:
                continue
        keep.append(line)
    path.write_text("\n".join(keep))
    result = CliRunner().invoke(app, ["import", str(path), "--task", "inverted_double_pendulum",
                                      "--out", str(tmp_path / "c.npz")])
    one_line_error(result, "reads observation")


@pytest.mark.parametrize("args,words", [
    (["--task", "pong"], ["--task", "half_cheetah"]),
    (["--task", "half_cheetah", "--observations", "5"], ["--observations"]),
])
def test_bad_options(tmp_path, args, words):
    result = CliRunner().invoke(app, ["import", str(MAPLE_HC), *args, "--out",
                                      str(tmp_path / "c.npz")])
    one_line_error(result, *words)


def test_missing_file_and_two_roots(tmp_path):
    result = CliRunner().invoke(app, ["import", str(tmp_path / "none.dot"), "--task",
                                      "hopper", "--out", str(tmp_path / "c.npz")])
    one_line_error(result, "cannot read")
    with pytest.raises(GegelatiError, match="2 roots"):
        parse_dot(MATPG_IDP.read_text().replace("T100679 -> P720397 -> A150465",
                                                "T100679 -> P720397 -> A130689"))


def test_imported_champion_works_with_show_and_export(tmp_path):
    champion = tmp_path / "c.npz"
    runner = CliRunner()
    assert runner.invoke(app, ["import", str(MATPG_IDP), "--task", "inverted_double_pendulum",
                               "--out", str(champion)]).exit_code == 0
    result = runner.invoke(app, ["show", str(champion)])
    assert result.exit_code == 0 and "T0 (team, root" in result.output
    result = runner.invoke(app, ["export", str(champion), "--out", str(tmp_path / "a.py")])
    assert result.exit_code == 0, result.output


def test_import_gives_the_runs_bodies_unless_told_otherwise(tmp_path):
    """An imported agent plays on MuJoCo 2.1.0's capsule inertias (the GECCO runs' bodies)
    by default, on the current MuJoCo's with --capsule-inertia exact: other returns."""
    from matpg.core.champion import load_champion

    runner = CliRunner()
    returns = {}
    for choice in ("mujoco210", "exact", None):
        champion = tmp_path / f"{choice}.npz"
        extra = [] if choice is None else ["--capsule-inertia", choice]
        result = runner.invoke(app, ["import", str(DATA / "maple_half_cheetah_2.dot"), "--task",
                                     "half_cheetah", "--out", str(champion), *extra])
        assert result.exit_code == 0, result.output
        kwargs = load_champion(champion).config.env.kwargs
        assert kwargs["capsule_inertia"] == (choice or "mujoco210")
        result = runner.invoke(app, ["evaluate", str(champion), "--episodes", "1", "--seed",
                                     "6416846135168433", "--json"])
        assert result.exit_code == 0, result.output
        returns[choice] = json.loads(result.output[result.output.index("{"):])["mean"]
    assert returns[None] == returns["mujoco210"] != returns["exact"]
    result = runner.invoke(app, ["import", str(DATA / "maple_half_cheetah_2.dot"), "--task",
                                 "half_cheetah", "--out", str(tmp_path / "x.npz"),
                                 "--capsule-inertia", "2.1.0"])
    one_line_error(result, "capsule_inertia: expected one of exact, mujoco210")
