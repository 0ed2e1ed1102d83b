"""Run-folder writes (``matpg.run_folder``): a write that fails half way leaves the file as
it was, and no temporary file behind (written in place, the same failure leaves a
truncated file: these tests fail then); a checkpoint read back otherwise than written
fails its checksum."""

import errno
import os

import numpy as np
import pytest

from matpg import run_folder
from matpg.run_folder import (
    RunFolderError,
    atomic_write_bytes,
    atomic_write_npy,
    atomic_write_npz,
    read_checkpoint,
    write_checkpoint,
)


def _full_disk(*_):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


class _FullDiskFile:
    """A binary file whose write stores part of the data, then finds the disk full."""

    def __init__(self, f):
        self.f = f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.f.close()

    def fileno(self):
        return self.f.fileno()

    def flush(self):
        self.f.flush()

    def write(self, data):
        self.f.write(data[:3])
        self.f.flush()
        _full_disk()


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


@pytest.mark.parametrize("fails", ["fsync", "write"])
def test_a_failed_rewrite_leaves_the_old_bytes_and_no_temporary(tmp_path, monkeypatch, fails):
    path = tmp_path / "file.bin"
    atomic_write_bytes(path, b"old bytes")
    assert path.read_bytes() == b"old bytes"
    with monkeypatch.context() as m:
        if fails == "fsync":  # the data reached the file object, the disk refused it
            m.setattr(os, "fsync", _full_disk)
        else:  # the disk fills up during the write itself
            real_open = open
            m.setattr(run_folder, "open", lambda *a, **k: _FullDiskFile(real_open(*a, **k)),
                      raising=False)
        with pytest.raises(OSError) as failed:
            atomic_write_bytes(path, b"new bytes, longer than the old ones")
    assert failed.value.errno == errno.ENOSPC
    assert failed.value.filename == str(path)  # the error names the file meant
    assert path.read_bytes() == b"old bytes"
    assert _leftovers(tmp_path) == []
    # and the next write, on a disk with room again, lands whole
    atomic_write_bytes(path, b"new")
    assert path.read_bytes() == b"new" and _leftovers(tmp_path) == []


def test_a_failed_first_write_leaves_no_file(tmp_path, monkeypatch):
    path = tmp_path / "new.bin"
    monkeypatch.setattr(os, "fsync", _full_disk)
    with pytest.raises(OSError):
        atomic_write_bytes(path, b"data")
    assert list(tmp_path.iterdir()) == []


def test_failed_rewrites_of_the_run_files_keep_them_readable(tmp_path, monkeypatch):
    """The writers of run files go through the atomic write: the checkpoint, ``.npz`` and
    ``.npy`` files keep their old contents (and the checkpoint its checksum)."""
    ck, npz, npy = tmp_path / "checkpoint.npz", tmp_path / "a.npz", tmp_path / "a.npy"
    old = {"x": np.arange(5.0), "y": np.eye(2)}
    write_checkpoint(ck, old)
    atomic_write_npz(npz, old)
    atomic_write_npy(npy, np.arange(3))
    before = {p: p.read_bytes() for p in (ck, npz, npy)}
    with monkeypatch.context() as m:
        m.setattr(os, "fsync", _full_disk)
        new = {"x": np.arange(7.0), "y": np.ones((3, 3))}
        for write in (lambda: write_checkpoint(ck, new), lambda: atomic_write_npz(npz, new),
                      lambda: atomic_write_npy(npy, np.arange(9))):
            with pytest.raises(OSError):
                write()
    assert {p: p.read_bytes() for p in (ck, npz, npy)} == before
    assert _leftovers(tmp_path) == []
    back = read_checkpoint(ck)
    assert np.array_equal(back["x"], old["x"]) and np.array_equal(back["y"], old["y"])


@pytest.mark.parametrize("retype", [
    lambda a: a.view(np.float64),  # the same bytes read as another dtype
    lambda a: a.reshape(2, 2),  # the same bytes in another shape
], ids=["dtype", "shape"])
def test_a_checkpoint_array_read_back_otherwise_fails_its_checksum(tmp_path, retype):
    """The checksum covers every array's dtype and shape, not only its bytes: an array
    whose header was damaged into another dtype or shape is refused."""
    path = tmp_path / "checkpoint.npz"
    write_checkpoint(path, {"x": np.arange(4, dtype=np.int64), "y": np.ones(3)})
    with np.load(path) as z:
        stored = {k: z[k] for k in z.files}
    stored["x"] = retype(stored["x"])
    assert stored["x"].tobytes() == np.arange(4, dtype=np.int64).tobytes()
    atomic_write_npz(path, stored)  # the old checksum kept
    with pytest.raises(RunFolderError, match="do not match their checksum"):
        read_checkpoint(path)


def test_the_temporary_a_killed_writer_leaves_is_removed_when_the_folder_is_next_used(
        tmp_path, monkeypatch):
    """A writer killed (SIGKILL) between writing its temporary and the rename leaves the
    temporary beside the file: ``remove_stale_temporaries`` must know it for one, and
    remove nothing else."""
    renames, real_replace = [], os.replace

    def replace(src, dst):
        renames.append((str(src), str(dst)))
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    path = tmp_path / "checkpoint.npz"
    atomic_write_bytes(path, b"complete")
    [(tmp, dst)] = renames
    assert dst == str(path) and os.path.dirname(tmp) == str(tmp_path)  # one folder: atomic
    with open(tmp, "wb") as f:  # what the kill leaves
        f.write(b"half")
    assert [str(p) for p in run_folder.remove_stale_temporaries(tmp_path)] == [tmp]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.npz"]
    assert path.read_bytes() == b"complete"
