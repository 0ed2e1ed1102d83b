"""Run-folder files: written atomically (temporary file, then rename), read back as rows.

A run interrupted at any moment leaves each file either as it was or complete, never
half written, so that the same command can resume from the folder; the temporary file a
kill leaves behind is removed when the folder is next used (:func:`remove_stale_temporaries`).
Checkpoints carry a format version and a checksum of their arrays (:func:`write_checkpoint`,
:func:`read_checkpoint`), and one process at a time may use a run folder
(:func:`folder_lock`).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import os
import re
import zipfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no folder lock
    fcntl = None

CHECKPOINT_FORMAT = 1
"""Format of the checkpoints this matpg writes. Version 1: the population's arrays
(``Population.to_arrays``), ``format_version`` and ``checksum``; a checkpoint without
``format_version`` (written before versions existed) is version 1 without a checksum."""

_ADVICE = "move it away to start the run over, or restore it from a copy"
_TEMPORARY = re.compile(r"^\..+\.tmp\d+$")


class RunFolderError(ValueError):
    """A run folder cannot be used as it is: a damaged file, a checkpoint of a newer
    format, or another process using it. The message names the file and what to do."""


class NewerCheckpointError(RunFolderError):
    """A checkpoint written by a newer matpg (a newer format): not damaged, but this matpg
    cannot read it."""


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename.

    Raises:
        OSError: the write failed (a full disk, say), naming ``path``; the temporary
            file is removed and ``path`` is left as it was.
    """
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as e:
        tmp.unlink(missing_ok=True)
        if isinstance(e, OSError) and e.filename is None:
            raise OSError(e.errno, e.strerror, str(path)) from e
        raise


NPZ_COMPRESSLEVEL = 1
"""zlib level of the ``.npz`` files matpg writes. ``np.savez_compressed`` uses level 6: a
paper-scale checkpoint (4 MB of arrays) takes about 5 times as long to write for a file a
third smaller, and a checkpoint is written every generation."""


def atomic_write_npz(path: Path, arrays: dict, compresslevel: int = NPZ_COMPRESSLEVEL) -> None:
    """A compressed ``.npz`` (as ``np.savez_compressed``, at zlib level
    ``compresslevel``), through a temporary file and a rename; ``np.load`` reads it."""
    buf = io.BytesIO()
    z = zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED, compresslevel=compresslevel)
    try:
        for name, value in arrays.items():
            with z.open(f"{name}.npy", "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(value), allow_pickle=False)
        z.close()
    except BaseException:
        # A Ctrl-C inside an entry's close leaves it open, and closing the archive would
        # then raise a ValueError in place of the KeyboardInterrupt: drop the half-built
        # archive (it is only in memory) without closing it.
        z.fp = None
        raise
    atomic_write_bytes(path, buf.getvalue())


def atomic_write_npy(path: Path, array: np.ndarray) -> None:
    """``np.save`` through a temporary file and a rename."""
    buf = io.BytesIO()
    np.save(buf, array)
    atomic_write_bytes(path, buf.getvalue())


def write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    """Write rows (dicts) as CSV, atomically; missing values are empty."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})
    atomic_write_bytes(path, buf.getvalue().encode())


def read_csv_rows(path: Path) -> list[dict]:
    """Rows of a CSV written by :func:`write_csv` (values as strings)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def remove_stale_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files (``.NAME.tmpPID``) that a killed writer left in
    ``folder``; return them. Call only while holding the folder's :func:`folder_lock`."""
    if not folder.is_dir():
        return []
    stale = [p for p in folder.iterdir() if p.is_file() and _TEMPORARY.match(p.name)]
    for p in stale:
        p.unlink(missing_ok=True)
    return stale


@contextlib.contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``folder`` (``flock`` on the folder itself, so no file
    is left behind; the system releases it when the process dies, even by SIGKILL).

    Raises:
        RunFolderError: another process holds the lock.
    """
    if fcntl is None:  # pragma: no cover - not POSIX
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunFolderError(f"{folder}: in use by another matpg process; wait for it "
                                 "to end, or use another --out") from None
        yield
    finally:
        os.close(fd)


def array_checksum(arrays: dict) -> np.ndarray:
    """SHA-256 of every array's name, dtype, shape and bytes, in name order, as ``(32,)``
    uint8 (a number array, so that code comparing every array of a checkpoint with
    ``equal_nan`` works on it too)."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return np.frombuffer(h.digest(), dtype=np.uint8).copy()


def write_checkpoint(path: Path, arrays: dict) -> None:
    """Write a checkpoint: ``arrays`` plus ``format_version`` and ``checksum`` (atomic)."""
    atomic_write_npz(path, {**arrays, "format_version": np.array(CHECKPOINT_FORMAT),
                            "checksum": array_checksum(arrays)})


def _first_line(e: Exception) -> str:
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


def read_checkpoint(path: Path) -> dict:
    """The arrays of a checkpoint written by :func:`write_checkpoint` (or by a matpg
    before versions, which has neither ``format_version`` nor ``checksum``), without them.

    Raises:
        RunFolderError: the file is not a readable ``.npz``, its checksum does not match
            its arrays, or it was written by a newer matpg (a newer format).
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception:  # noqa: BLE001 - every unreadable file is the same damage
        raise RunFolderError(f"{path}: damaged checkpoint (not a readable .npz archive); "
                             f"{_ADVICE}") from None
    version = arrays.pop("format_version", None)
    stored = arrays.pop("checksum", None)
    if version is None and stored is None:
        return arrays  # written before versions: format 1, no checksum
    if version is None or version.shape != () or version.dtype.kind not in "iu":
        raise RunFolderError(f"{path}: damaged checkpoint (bad format_version); {_ADVICE}")
    if int(version) > CHECKPOINT_FORMAT:
        raise NewerCheckpointError(
            f"{path}: written by a newer matpg (checkpoint format {int(version)}, this one "
            f"reads formats up to {CHECKPOINT_FORMAT}); upgrade matpg to resume this run")
    if stored is None or not np.array_equal(stored, array_checksum(arrays)):
        raise RunFolderError(f"{path}: damaged checkpoint (its arrays do not match their "
                             f"checksum); {_ADVICE}")
    return arrays


def read_run_rows(path: Path) -> list[dict]:
    """Rows of a run folder's CSV with an integer ``generation`` column.

    Raises:
        RunFolderError: the file cannot be read as such a table.
    """
    try:
        rows = read_csv_rows(path)
        for r in rows:
            int(r["generation"])
    except KeyError:
        raise RunFolderError(f"{path}: damaged (no generation column); {_ADVICE}") from None
    except (OSError, csv.Error, UnicodeDecodeError, TypeError, ValueError) as e:
        raise RunFolderError(f"{path}: damaged ({_first_line(e)}); {_ADVICE}") from None
    return rows


__all__ = ["CHECKPOINT_FORMAT", "NPZ_COMPRESSLEVEL", "NewerCheckpointError", "RunFolderError",
           "array_checksum",
           "atomic_write_bytes", "atomic_write_npy", "atomic_write_npz", "folder_lock",
           "read_checkpoint", "read_csv_rows", "read_run_rows", "remove_stale_temporaries",
           "write_checkpoint", "write_csv"]
