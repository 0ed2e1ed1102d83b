"""Every numeric option check of the CLI, at its edge: the last value refused gives its one-line
error; the first value accepted passes that check, so the command stops at the next one (a
later bad option given on purpose), not at the option under test."""

import pytest

from tests.helpers import one_line_error
from tests.helpers import run_cli as _run

MISSING = "no_such_champion.npz"

# (arguments with the edge value refused, its error's words,
#  arguments with the first value accepted, the words of the later error they stop at)
EDGES = [
    (["show", MISSING, "--usage", "-1"], ["--usage"],
     ["show", MISSING, "--usage", "0", "--trace", "t.txt"], ["--trace"]),
    (["show", MISSING, "--seed", "-1"], ["--seed"],
     ["show", MISSING, "--seed", "0", "--trace", "t.txt"], ["--trace"]),
    (["render", MISSING, "--out", "v.mp4", "--width", "14"], ["--width"],
     ["render", MISSING, "--out", "v.mp4", "--width", "16", "--steps", "0"], ["--steps"]),
    (["render", MISSING, "--out", "v.mp4", "--height", "14"], ["--height"],
     ["render", MISSING, "--out", "v.mp4", "--height", "16", "--steps", "0"], ["--steps"]),
    (["render", MISSING, "--out", "v.mp4", "--width", "17"], ["--width"],
     ["render", MISSING, "--out", "v.mp4", "--width", "18", "--steps", "0"], ["--steps"]),
    (["render", MISSING, "--out", "v.mp4", "--steps", "0"], ["--steps"],
     ["render", MISSING, "--out", "v.mp4", "--steps", "1", "--seed", "-1"], ["--seed"]),
    (["render", MISSING, "--out", "v.mp4", "--seed", "-1"], ["--seed"],
     ["render", MISSING, "--out", "v.mp4", "--seed", "0"], [MISSING]),
    (["evaluate", MISSING, "--episodes", "0"], ["--episodes"],
     ["evaluate", MISSING, "--episodes", "1", "--seed", "-1"], ["--seed"]),
    (["evaluate", MISSING, "--seed", "-1"], ["--seed"],
     ["evaluate", MISSING, "--seed", "0", "--out", "r.txt"], ["--out"]),
    (["ablate", "study.yaml", "--workers", "-1"], ["--workers"],
     ["ablate", "study.yaml", "--workers", "0", "--runs-at-once", "0"], ["--runs-at-once"]),
    (["ablate", "study.yaml", "--runs-at-once", "0"], ["--runs-at-once"],
     ["ablate", "study.yaml", "--runs-at-once", "1", "--executor", "x"], ["--executor"]),
    (["bench", "--workers", "-1"], ["--workers must be >= 0"],
     ["bench", "--workers", "0", "--ground", "x"], ["--ground"]),
    (["bench", "--seconds", "0"], ["--seconds > 0"],
     ["bench", "--seconds", "1e-9", "--ground", "x"], ["--ground"]),
    (["bench", "--sims", "0"], ["--sims >= 1"],
     ["bench", "--sims", "1", "--ground", "x"], ["--ground"]),
    (["bench", "--instructions", "--episodes", "0"], ["--episodes"],
     ["bench", "--instructions", "--episodes", "1", "--single-model"], ["--single-model"]),
    (["obstacles", "render", "--width", "15"], ["--width"],
     ["obstacles", "render", "--width", "16", "--obstacle-file", "none.yaml"],
     ["--obstacle-file"]),
    (["obstacles", "render", "--height", "15"], ["--height"],
     ["obstacles", "render", "--height", "16", "--obstacle-file", "none.yaml"],
     ["--obstacle-file"]),
    (["obstacles", "render", "--obstacles", "5"], ["--obstacles", "'5'"],
     ["obstacles", "render", "--obstacles", "4,5"], ["--obstacles", "'5'"]),
    (["obstacles", "compare-ground", MISSING, "--episodes", "1"], ["--episodes"],
     ["obstacles", "compare-ground", MISSING, "--episodes", "2", "--seed", "-1"], ["--seed"]),
    (["obstacles", "compare-ground", MISSING, "--seed", "-1"], ["--seed"],
     ["obstacles", "compare-ground", MISSING, "--seed", "0", "--ground", "x"], ["--ground"]),
    (["gecco-agents", "--episodes", "0"], ["--episodes"],
     ["gecco-agents", "--episodes", "1", "--capsule-inertia", "x"], ["--capsule-inertia"]),
]


@pytest.mark.parametrize("refused, words, accepted, later", EDGES,
                         ids=[" ".join(e[0][:1] + e[0][-2:]) for e in EDGES])
def test_numeric_options_refuse_their_edge_and_accept_the_next_value(
        refused, words, accepted, later, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    one_line_error(_run(*refused), *words)
    result = _run(*accepted)
    one_line_error(result, *later)
    for w in words:
        if w not in later:
            assert w not in result.output, result.output


def test_an_obstacle_index_one_past_the_catalogue_is_refused(champions, tmp_path, monkeypatch):
    """``--obstacles`` of show/render/evaluate: indices 0..n-1 of the champion's catalogue."""
    path = champions["matpg"]
    monkeypatch.chdir(tmp_path)
    one_line_error(_run("evaluate", path, "--obstacles", "5", "--episodes", "1"),
                   "--obstacles", "no obstacle 5", "0..4")
    one_line_error(_run("evaluate", path, "--obstacles", "-1", "--episodes", "1"),
                   "--obstacles", "no obstacle -1")


def test_obstacle_names_are_taken_in_any_case():
    """``--obstacles Down,WALL`` is ``1,0`` (for the fifth round's survivor R25)."""
    from matpg.cli.common import obstacle_list
    from matpg.config import config_from_dict

    cfg = config_from_dict({"env": {"id": "Obstacles/HalfCheetahObstacles-v0",
                                    "obstacles": [0, 1]}})
    assert obstacle_list("Down,WALL,maze", cfg) == [1, 0, 4]
    assert obstacle_list(" 3 , Jump", cfg) == [3, 2]
