"""The authors' published files that matpg uses: where each comes from, fetching them into a
cache, and finding them.

matpg does not ship the files (their repositories carry no licence that lets it): the
registry ``matpg/data/reference_files.csv`` names, for each file of the reference folder,
its repository, the pinned commit, its path there and its SHA-256. :func:`fetch` downloads
each file (with pooch: checked against its SHA-256, written to a temporary file and moved
into place only when whole, tried again on a failed connection) into the cache
(``$MATPG_REFERENCE``, else ``~/.cache/matpg/reference``), laid out as the reference folder.
:func:`find_dir` gives the reference folder to read: the one given, else the cache, else
``../shared/reference`` beside a checkout, where the developers keep a copy.
"""

from __future__ import annotations

import csv
import hashlib
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

ENV_DIR = "MATPG_REFERENCE"
ENV_URL = "MATPG_REFERENCE_URL"
GITHUB_RAW = "https://raw.githubusercontent.com"
FETCH_HINT = "run `matpg reference fetch` (or pass --reference-dir)"


class ReferenceMissing(FileNotFoundError):
    """A file of the authors' data is not in any reference folder."""


@dataclass(frozen=True)
class ReferenceFile:
    """One published file: ``name`` in the reference folder, from ``path`` of
    ``repository`` at ``commit``."""

    name: str
    repository: str
    commit: str
    path: str
    sha256: str
    size: int

    def url(self, base: str | None = None) -> str:
        """Where to download it: the repository's raw file at the pinned commit, or
        ``base/name`` from a mirror laid out as the reference folder."""
        if base:
            return f"{base.rstrip('/')}/{self.name}"
        return f"{GITHUB_RAW}/{self.repository}/{self.commit}/{self.path}"


def registry() -> list[ReferenceFile]:
    """Every file of the registry, in its order."""
    text = resources.files("matpg").joinpath("data/reference_files.csv").read_text()
    rows = list(csv.DictReader(text.splitlines()))
    return [ReferenceFile(r["file"], r["repository"], r["commit"], r["path"], r["sha256"],
                          int(r["bytes"])) for r in rows]


def cache_dir() -> Path:
    """The cache of fetched files: ``$MATPG_REFERENCE``, else ``~/.cache/matpg/reference``."""
    if os.environ.get(ENV_DIR):
        return Path(os.environ[ENV_DIR]).expanduser()
    return Path.home() / ".cache" / "matpg" / "reference"


def checkout_dir() -> Path:
    """``../shared/reference`` beside the checkout that holds this package."""
    return Path(__file__).resolve().parents[1].parent / "shared" / "reference"


def find_dir(given: str | os.PathLike | None = None, need: str | None = None) -> Path:
    """The reference folder to read: ``given`` (checked to exist), else the first of the
    cache and ``../shared/reference`` that holds ``need`` (a file name of the registry;
    None: that exists at all).

    Raises:
        ReferenceMissing: none holds it (the message says how to fetch the files).
    """
    if given is not None:
        folder = Path(given)
        if not folder.is_dir():
            raise ReferenceMissing(f"reference folder not found: {folder}")
        return folder
    for folder in (cache_dir(), checkout_dir()):
        if folder.is_dir() and (need is None or (folder / need).is_file()):
            return folder
    what = f"{need} of the authors' data" if need else "the authors' data"
    raise ReferenceMissing(f"{what} not found in {cache_dir()} or {checkout_dir()}; "
                           f"{FETCH_HINT}")


def sha256(path: Path) -> str:
    """The SHA-256 of a file, hex."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def fetch(dest: str | os.PathLike | None = None, base_url: str | None = None,
          only: str | None = None, retries: int = 2, progress=None,
          elsewhere: tuple = ()) -> list[Path]:
    """Download every registry file (whose name contains ``only``) that ``dest`` (default
    :func:`cache_dir`) lacks or holds with another SHA-256, unless one of the folders
    ``elsewhere`` holds it right; return the files' paths.

    A file is checked against its SHA-256 and moved into place only when whole and right:
    a wrong one is refused and nothing is kept; a broken connection is tried again
    ``retries`` times. ``base_url`` (default ``$MATPG_REFERENCE_URL``, else each file's
    repository at its pinned commit) is a mirror laid out as the reference folder.
    ``progress``, when given, is called with each file's name before it is fetched.

    Raises:
        ValueError: a downloaded file does not match its SHA-256 (the message names it).
        OSError: a file could not be downloaded (after the retries) or written.
    """
    import pooch

    pooch.get_logger().setLevel("WARNING")  # the caller says what is fetched
    folder = Path(dest) if dest is not None else cache_dir()
    base = base_url if base_url is not None else os.environ.get(ENV_URL)
    files = [f for f in registry() if only is None or only in f.name]
    fetcher = pooch.create(path=folder, base_url="", retry_if_failed=retries,
                           registry={f.name: f"sha256:{f.sha256}" for f in files},
                           urls={f.name: f.url(base) for f in files})
    paths = []
    for f in files:
        there = [d / f.name for d in (folder, *map(Path, elsewhere)) if (d / f.name).is_file()]
        right = next((p for p in there if sha256(p) == f.sha256), None)
        if right is not None:
            paths.append(right)
            continue
        if progress is not None:
            progress(f.name)
        paths.append(Path(fetcher.fetch(f.name)))
    return paths


__all__ = ["ENV_DIR", "ENV_URL", "FETCH_HINT", "ReferenceFile", "ReferenceMissing",
           "cache_dir", "checkout_dir", "fetch", "find_dir", "registry", "sha256"]
