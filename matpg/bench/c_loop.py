"""The C loop of ``matpg bench``: the same episodes stepped by a tiny C program.

``c_loop.c`` (next to this file) replays recorded episodes with ``mj_step`` through
the MuJoCo library and headers shipped in the ``mujoco`` wheel, so ``matpg bench``
measures how far matpg is from a loop with no Python at all on the same model, the same
actions and the same start states. The program is compiled on first use with the C
compiler found (``$CC``, else ``cc``, ``gcc`` or ``clang``) into a cache folder
(``$MATPG_CACHE_DIR``, else ``$XDG_CACHE_HOME/matpg``, else ``~/.cache/matpg``), one
executable per source, compiler and MuJoCo library; the source tree is never written.

Without a compiler, headers or library, :func:`build` raises :class:`CLoopUnavailable`
with the reason, and the benchmark reports no C numbers.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

SOURCE = Path(__file__).with_name("c_loop.c")
MAGIC = 0x6D617470676331  # "matpgc1", as c_loop.c
VERSION = 2
ARRAYS = ("body_pos", "geom_pos", "bvh_aabb")
"""The model arrays an episode may set (c_loop.c's flags 1, 2, 4, in this order)."""
COMPILE_FLAGS = ("-O2", "-std=c99", "-D_POSIX_C_SOURCE=199309L")


class CLoopUnavailable(RuntimeError):
    """The C loop cannot be built or run here; the message says why."""


@dataclass(frozen=True)
class CLayout:
    """How the C loop builds an environment's observation (the Python floor's ``observe``):
    ``qpos[qpos_from:qpos_from + n_qpos]``, then ``qvel[:n_qvel]``, then with ``tail`` the
    obstacle env's (section index, obstacle centre - x, or 0 without an obstacle)."""

    qpos_from: int
    n_qpos: int
    n_qvel: int
    tail: bool = False


@dataclass(frozen=True)
class CStart:
    """One episode's start for the C loop: ``qpos``, ``qvel`` (float64), the model arrays
    that place this episode's obstacle (by name, among :data:`ARRAYS`; those not given are
    the model's own) and the tail's (index, centre)."""

    qpos: np.ndarray
    qvel: np.ndarray
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    index: float = -1.0
    centre: float = 0.0


def find_compiler() -> str | None:
    """Path of the C compiler to use (``$CC``, ``cc``, ``gcc``, ``clang``), or None."""
    candidates = [os.environ["CC"]] if os.environ.get("CC") else []
    for name in candidates + ["cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path:
            return path
    return None


def mujoco_paths() -> tuple[Path, Path]:
    """``(include folder, library file)`` of the installed ``mujoco`` wheel.

    Raises:
        CLoopUnavailable: the wheel ships no headers or no shared library.
    """
    root = Path(mujoco.__file__).parent
    include = root / "include"
    libs = sorted(root.glob("libmujoco.so*")) + sorted(root.glob("libmujoco*.dylib"))
    if not (include / "mujoco" / "mujoco.h").is_file():
        raise CLoopUnavailable(f"no MuJoCo headers in {include}")
    if not libs:
        raise CLoopUnavailable(f"no MuJoCo shared library in {root}")
    return include, libs[-1]


def cache_dir() -> Path:
    """Where compiled loops are kept (see module docstring)."""
    if os.environ.get("MATPG_CACHE_DIR"):
        return Path(os.environ["MATPG_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "matpg"


def build(compiler: str | None = None) -> Path:
    """The compiled C loop, compiled now if the cache does not have it.

    Raises:
        CLoopUnavailable: no compiler, no MuJoCo headers or library, or the compilation
            failed (its first error line is in the message).
    """
    compiler = compiler or find_compiler()
    if compiler is None:
        raise CLoopUnavailable("no C compiler (set CC, or install cc, gcc or clang)")
    include, lib = mujoco_paths()
    source = SOURCE.read_bytes()
    key = hashlib.sha256(b"\0".join([source, compiler.encode(), str(lib).encode(),
                                     mujoco.__version__.encode(),
                                     " ".join(COMPILE_FLAGS).encode()])).hexdigest()[:16]
    exe = cache_dir() / f"c_loop-{key}"
    if exe.is_file() and os.access(exe, os.X_OK):
        return exe
    exe.parent.mkdir(parents=True, exist_ok=True)
    tmp = exe.with_name(f".{exe.name}.tmp{os.getpid()}")
    cmd = [compiler, *COMPILE_FLAGS, "-I", str(include), str(SOURCE), str(lib),
           f"-Wl,-rpath,{lib.parent}", "-lm", "-o", str(tmp)]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        tmp.unlink(missing_ok=True)
        raise CLoopUnavailable(f"{compiler} could not run ({e})") from None
    if done.returncode != 0:
        tmp.unlink(missing_ok=True)
        first = next((line for line in done.stderr.splitlines() if "error" in line),
                     done.stderr.strip().splitlines()[0] if done.stderr.strip() else "")
        raise CLoopUnavailable(f"compiling {SOURCE.name} with {compiler} failed: {first}")
    os.replace(tmp, exe)
    return exe


def write_episodes(path: Path, model: mujoco.MjModel, layout: CLayout, frame_skip: int,
                   starts: list[CStart], actions: list[np.ndarray]) -> None:
    """Write the episode file ``c_loop.c`` reads (its header comment has the format)."""
    header = np.array([MAGIC, VERSION, len(starts), frame_skip, model.nq, model.nv,
                       model.nu, model.nbody, model.ngeom, model.nbvh, layout.qpos_from,
                       layout.n_qpos, layout.n_qvel, int(layout.tail)], dtype=np.int64)
    with open(path, "wb") as f:
        f.write(header.tobytes())
        for start, acts in zip(starts, actions, strict=True):
            acts = np.ascontiguousarray(acts, dtype=np.float64).reshape(-1, model.nu)
            unknown = set(start.arrays) - set(ARRAYS)
            if unknown:
                raise ValueError(f"the C loop sets only the model arrays {list(ARRAYS)}, "
                                 f"not {sorted(unknown)}")
            given = [name for name in ARRAYS if name in start.arrays]
            flags = sum(1 << ARRAYS.index(name) for name in given)
            f.write(np.array([len(acts), flags], dtype=np.int64).tobytes())
            f.write(np.ascontiguousarray(start.qpos, dtype=np.float64).tobytes())
            f.write(np.ascontiguousarray(start.qvel, dtype=np.float64).tobytes())
            for name in given:
                a = np.ascontiguousarray(start.arrays[name], dtype=np.float64)
                if a.size != getattr(model, name).size:
                    raise ValueError(f"{name}: {a.size} values for the model's "
                                     f"{getattr(model, name).size}")
                f.write(a.tobytes())
            f.write(np.array([start.index, start.centre], dtype=np.float64).tobytes())
            f.write(acts.tobytes())


class CLoop:
    """The C loop set up for one model and one set of episodes (files in a temporary
    folder, removed by :meth:`close`): :meth:`run` times one replay of every episode."""

    def __init__(self, exe: Path, model: mujoco.MjModel, layout: CLayout, frame_skip: int,
                 starts: list[CStart], actions: list[np.ndarray]):
        self.exe = exe
        self.model = model
        self._dir = tempfile.TemporaryDirectory(prefix="matpg-cloop-")
        folder = Path(self._dir.name)
        self.model_path = folder / "model.mjb"
        self.episodes_path = folder / "episodes.bin"
        mujoco.mj_saveModel(model, str(self.model_path), None)
        write_episodes(self.episodes_path, model, layout, frame_skip, starts, actions)
        self.n_episodes = len(starts)

    def run(self, final_states: bool = False) -> dict:
        """One replay: ``{"steps", "seconds", "cpu_seconds", "mujoco"}``; with
        ``final_states``, also ``"qpos"`` ``(n_episodes, nq)`` and ``"qvel"``
        ``(n_episodes, nv)``, the states each episode ended in.

        Raises:
            CLoopUnavailable: the program failed (its message is included).
        """
        cmd = [str(self.exe), str(self.model_path), str(self.episodes_path)]
        states = Path(self._dir.name) / "states.bin"
        if final_states:
            cmd.append(str(states))
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise CLoopUnavailable(f"the C loop failed: {done.stderr.strip()}")
        out = json.loads(done.stdout.strip().splitlines()[-1])
        if final_states:
            nq, nv = self.model.nq, self.model.nv
            flat = np.fromfile(states, dtype=np.float64).reshape(self.n_episodes, nq + nv)
            out["qpos"], out["qvel"] = flat[:, :nq].copy(), flat[:, nq:].copy()
        return out

    def close(self) -> None:
        """Remove the temporary files."""
        self._dir.cleanup()


__all__ = ["CLayout", "CLoop", "CLoopUnavailable", "CStart", "build", "cache_dir",
           "find_compiler", "mujoco_paths", "write_episodes"]
