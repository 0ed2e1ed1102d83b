"""The library versions that ran a run: recorded in its folder, checked when it resumes.

A run folder's ``versions.csv`` has one row per stretch of generations run under one set of
versions (``from_generation`` is the first generation of the stretch). A resume or an
extension under another version of a library that computes the results (MuJoCo, NumPy,
Numba, llvmlite, Gymnasium, Python) is refused, since it would mix two physics in one run
without a word; with ``allow_change`` it goes on and the change is a new row at the
generation where it happened. matpg's own commit is recorded too, but a change of it alone
is not refused (code changes keep results, or the tests say so).
"""

from __future__ import annotations

import functools
import platform
import subprocess
from importlib import metadata
from pathlib import Path

from matpg.run_folder import RunFolderError, read_csv_rows, write_csv

FILE = "versions.csv"
# Libraries whose version can change a run's numbers.
PHYSICS = ("python", "mujoco", "numpy", "numba", "llvmlite", "gymnasium")
COLUMNS = ("from_generation", *PHYSICS, "scipy", "matpg")


class VersionChangeError(RunFolderError):
    """A run would resume under other versions of the libraries that compute it."""


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return ""


@functools.cache
def matpg_revision() -> str:
    """matpg's git commit (with ``+dirty`` for uncommitted changes) when it runs from a
    checkout, else its package version; read once per process, so that every run of a
    process records the same."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=here,
                                capture_output=True, text=True, timeout=10)
        if commit.returncode == 0:
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                   cwd=here, capture_output=True, text=True, timeout=10)
            return commit.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return _version("matpg")


def current() -> dict[str, str]:
    """The versions this process runs with (``from_generation`` left out)."""
    found = {p: _version(p) for p in PHYSICS if p != "python"}
    return {"python": platform.python_version(), **found, "scipy": _version("scipy"),
            "matpg": matpg_revision()}


def read(folder: Path) -> list[dict]:
    """The rows of ``folder/versions.csv`` (an empty list when the run has none)."""
    path = Path(folder) / FILE
    return read_csv_rows(path) if path.is_file() else []


def changes(recorded: dict, now: dict) -> list[tuple[str, str, str]]:
    """``(library, recorded, now)`` for each physics library whose version differs."""
    return [(p, recorded.get(p, ""), now.get(p, "")) for p in PHYSICS
            if recorded.get(p, "") != now.get(p, "")]


def record(folder: Path, generation: int, allow_change: bool = False,
           now: dict | None = None) -> None:
    """Check and record the versions of a run that starts or resumes at ``generation``.

    A new row is written when anything (matpg's commit included) differs from the last
    row; a folder without ``versions.csv`` (a run older than the file) gets its first row at
    ``generation``.

    Raises:
        VersionChangeError: a physics library differs from the last row and
            ``allow_change`` is False (the message names both versions).
    """
    folder = Path(folder)
    now = current() if now is None else now
    rows = [r for r in read(folder) if int(r["from_generation"]) < generation]
    if rows:
        last = rows[-1]
        diff = changes(last, now)
        if diff and not allow_change:
            lib, there, here = diff[0]
            more = f", and {len(diff) - 1} more" if len(diff) > 1 else ""
            raise VersionChangeError(
                f"{folder}: ran with {lib} {there} (from generation {last['from_generation']}"
                f"), this is {lib} {here}{more}; install the run's versions "
                f"({folder / FILE}), or pass --allow-version-change to go on and record the "
                "change")
        if all(last.get(c, "") == now.get(c, "") for c in COLUMNS[1:]):
            write_csv(folder / FILE, rows, list(COLUMNS))  # drops rows run again
            return
    write_csv(folder / FILE, [*rows, {"from_generation": generation, **now}], list(COLUMNS))
