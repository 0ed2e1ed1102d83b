"""Exported agents (Python module, C file) act bit for bit as ``matpg act``, the
interpreter, on observations with nan, inf and huge values; ``matpg act`` and ``matpg
render`` on the command line."""

import importlib.util
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from matpg.cli import app
from tests.conftest import hard_observations

KINDS = ("matpg", "maple")


@pytest.fixture(scope="module")
def interpreter(champions, tmp_path_factory):
    """``{kind: (observations, actions of matpg act)}`` on 3000 hard observations."""
    folder = tmp_path_factory.mktemp("act")
    obs = hard_observations(np.random.default_rng(7), 3000, 19)
    np.save(folder / "obs.npy", obs)
    out = {}
    for kind in KINDS:
        result = CliRunner().invoke(app, ["act", str(champions[kind]), str(folder / "obs.npy"),
                                          "--out", str(folder / f"{kind}.npy")])
        assert result.exit_code == 0, result.output
        out[kind] = (obs, np.load(folder / f"{kind}.npy"))
    return out


def _bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def _export(champion, path):
    result = CliRunner().invoke(app, ["export", str(champion), "--out", str(path)])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("kind", KINDS)
def test_python_export_is_bit_identical(kind, champions, interpreter, tmp_path):
    _export(champions[kind], tmp_path / "agent.py")
    spec = importlib.util.spec_from_file_location(f"agent_{kind}", tmp_path / "agent.py")
    agent = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(agent)
    obs, expected = interpreter[kind]
    actions = np.array([agent.act(o) for o in obs])
    assert np.array_equal(_bits(actions), _bits(expected))
    assert agent.ACTIONS[0] == "bthigh" and agent.INPUTS[-1] == "obstacle_distance"
    assert agent.path(obs[0])[0] == ("T0" if kind == "matpg" else "A0")


@pytest.mark.parametrize("kind", KINDS)
def test_c_export_is_bit_identical(kind, champions, interpreter, tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no C compiler (cc)")
    _export(champions[kind], tmp_path / "agent.c")
    binary = tmp_path / "agent"
    subprocess.run([cc, "-O2", "-std=c99", "-Wall", "-Werror", "-Wno-unused-parameter",
                    "-DMATPG_MAIN", str(tmp_path / "agent.c"), "-o", str(binary), "-lm"],
                   check=True, capture_output=True)
    obs, expected = interpreter[kind]
    run = subprocess.run([str(binary)], input=obs.tobytes(), capture_output=True, check=True)
    actions = np.frombuffer(run.stdout, dtype=np.float64).reshape(-1, 6)
    assert np.array_equal(_bits(actions), _bits(expected))


def test_act_and_export_reject_bad_input(champions, tmp_path):
    np.save(tmp_path / "wrong.npy", np.zeros((3, 5)))
    for args, message in [
        (["act", str(champions["maple"]), str(tmp_path / "wrong.npy"), "--out", "a.npy"],
         "expected a real (n, 19) array"),
        (["act", str(champions["maple"]), str(tmp_path / "none.npy"), "--out", "a.npy"],
         "not a .npy array"),
        (["export", str(champions["maple"]), "--out", "agent.rs"], "--format"),
        (["export", str(tmp_path / "none.npz"), "--out", "agent.py"], "no such champion"),
    ]:
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 2 and message in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1


RENDER = """
import sys
from typer.testing import CliRunner
from matpg.cli import app
for out in sys.argv[2:]:
    result = CliRunner().invoke(app, ["render", sys.argv[1], "--out", out, "--steps", "6",
                                      "--width", "64", "--height", "48", "--seed", "1"])
    print(result.output.strip())
    if result.exit_code:
        sys.exit(result.exit_code)
"""


def test_render_writes_one_frame_per_step(champions, tmp_path):
    import imageio.v2 as imageio

    videos = [str(tmp_path / "episode.gif"), str(tmp_path / "episode.mp4")]
    errors = []
    for backend in ("egl", "osmesa"):
        result = subprocess.run([sys.executable, "-c", RENDER, str(champions["matpg"]), *videos],
                                env={**os.environ, "MUJOCO_GL": backend}, capture_output=True,
                                text=True, timeout=300)
        if result.returncode == 0:
            break
        assert "cannot render offscreen" in result.stdout, result.stdout + result.stderr
        errors.append(result.stdout.strip().splitlines()[-1])
    else:
        pytest.skip(f"no offscreen GL backend: {errors}")
    assert result.stdout.count("6 frames written") == 2
    assert imageio.mimread(videos[0]).__len__() == 6
    with imageio.get_reader(videos[1]) as reader:
        assert reader.count_frames() == 6
        assert reader.get_data(0).shape == (48, 64, 3)
