"""matpg.bench.callgrind: the benchmark's loops counted under callgrind."""

from __future__ import annotations

import shutil

import pytest
from typer.testing import CliRunner

from matpg.bench import callgrind as instructions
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
    # The C loop steps the same states with the same mj_step calls, and little else.
    if first["c_per_step"] is not None:
        assert first["c_physics_per_step"] == first["floor_physics_per_step"]
        assert first["c_physics_per_step"] < first["c_per_step"] < first["floor_per_step"]
        assert first["ratio_c"] == first["c_per_step"] / first["engine_per_step"]


def test_the_c_loops_files_hold_the_episodes_and_an_empty_run(tmp_path):
    """What the C count runs under callgrind: the recorded episodes, and the same program
    with none (its set-up, subtracted); natively here."""
    import json
    import subprocess

    from matpg.bench.c_loop import CLoopUnavailable

    try:
        n = instructions._prepare_c("HalfCheetah-v5", {}, 3, 40, 1, 20, tmp_path)
    except CLoopUnavailable as e:
        pytest.skip(f"no C loop here: {e}")
    assert n == 1
    exe = (tmp_path / "c_exe").read_text()
    steps = {}
    for name in ("episodes", "empty"):
        done = subprocess.run([exe, str(tmp_path / "c0_model.mjb"),
                               str(tmp_path / f"c0_{name}.bin")],
                              capture_output=True, text=True, check=True)
        steps[name] = json.loads(done.stdout)["steps"]
    assert steps == {"episodes": 120, "empty": 0}


def test_no_c_loop_with_the_floor_plane(tmp_path):
    from matpg.bench.c_loop import CLoopUnavailable

    with pytest.raises(CLoopUnavailable, match="only steps"):
        instructions._prepare_c("Obstacles/HalfCheetahObstacles-v0", {"ground": "plane"}, 1,
                                20, 1, 10, tmp_path)
