"""matpg.instructions: the benchmark's loops counted under callgrind."""

from __future__ import annotations

import shutil

import pytest
from typer.testing import CliRunner

from matpg import instructions
from matpg.cli import app

HAVE_VALGRIND = shutil.which("valgrind") is not None and shutil.which("callgrind_annotate")


def test_the_total_is_read_from_callgrinds_report():
    stderr = ("==12== Events    : Ir\n==12== Collected : 6,147,500,906\n==12==\n"
              "==12== I   refs:      6,147,500,906\n")
    assert instructions._parse_total(stderr) == 6_147_500_906
    with pytest.raises(RuntimeError, match="no instruction total: boom"):
        instructions._parse_total("boom\n")


def test_each_mode_plays_the_same_steps():
    # The modes differ only in the loop played after the common set-up, and the engine
    # must play exactly the recorded episodes (count_instructions subtracts the set-up).
    args = ("Obstacles/HalfCheetahObstacles-v0", {"ground": "plane"}, 2, 30, 1, 20, 8)
    steps = {mode: instructions._play(mode, *args) for mode in instructions.MODES}
    assert len(set(steps.values())) == 1 and steps["floor"] > 0


def test_bench_instructions_without_valgrind_is_a_one_line_error(monkeypatch):
    real = shutil.which
    monkeypatch.setattr(shutil, "which", lambda tool: None if "grind" in tool else real(tool))
    result = CliRunner().invoke(app, ["bench", "--instructions", "--env", "HalfCheetah-v5"])
    assert result.exit_code == 2
    assert result.output.strip() == ("error: --instructions: valgrind is not installed (it "
                                     "counts the instructions)")
    result = CliRunner().invoke(app, ["bench", "--instructions", "--episodes", "0"])
    assert result.exit_code == 2 and "--episodes: must be >= 1, found 0" in result.output
    result = CliRunner().invoke(app, ["bench", "--episodes", "4"])
    assert result.exit_code == 2 and "--episodes: only with --instructions" in result.output


@pytest.mark.slow
@pytest.mark.skipif(not HAVE_VALGRIND, reason="valgrind is not installed")
def test_counts_are_deterministic_and_the_floor_is_mostly_physics():
    # Each count is a run's total minus the set-up run's; the set-up's own count varies by a
    # few million instructions between runs (the interpreter's allocations), of some 20
    # billion, so the counts of the same loops agree to 10 million instructions in all.
    kwargs = dict(episodes=2, max_steps=500, n_roots=20, sims=8)
    first = instructions.count_instructions("HalfCheetah-v5", {}, **kwargs)
    second = instructions.count_instructions("HalfCheetah-v5", {}, **kwargs)
    assert first["steps"] == second["steps"] == 1000 and first["hc_per_step"] is None
    for key in ("floor_per_step", "floor_physics_per_step", "engine_per_step",
                "engine_physics_per_step"):
        assert first[key] > 0
        assert abs(first[key] - second[key]) * first["steps"] <= 10_000_000
    # Both loops are mostly MuJoCo's stepping, and they step the same states, so the same
    # physics (the batch steps each simulation with mj_step; on the benchmark's 64
    # episodes the two counts inside mj_step were equal to the last instruction).
    assert 0.5 * first["floor_per_step"] < first["floor_physics_per_step"] < first["floor_per_step"]
    assert abs(first["engine_physics_per_step"] / first["floor_physics_per_step"] - 1) < 0.001
