"""The authors' files fetched, checked and found: a local HTTP server on 127.0.0.1 stands in
for their repositories (the base URL is a setting); a wrong file is refused and nothing is
kept, a broken download is tried again and never leaves a half file."""

import hashlib
import threading
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

from matpg import reference_files as rf


class _Handler(SimpleHTTPRequestHandler):
    """Serves the mirror folder; ``server.breaks[name]`` > 0 cuts that file short (and
    counts down); ``server.wrong`` names files served with other bytes."""

    def log_message(self, *args):
        pass

    def do_GET(self):
        name = self.path.lstrip("/")
        self.server.requests.append(name)
        if self.server.breaks.get(name, 0) > 0:
            self.server.breaks[name] -= 1
            data = (Path(self.directory) / name).read_bytes()
            self.send_response(200)
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data[:len(data) // 2])  # then the connection closes
            self.close_connection = True
            return
        if name in self.server.wrong:
            self.send_response(200)
            body = b"not the published file\n"
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)
            return
        super().do_GET()


@pytest.fixture
def mirror(tmp_path, monkeypatch):
    """A mirror of three made-up files on 127.0.0.1, and the registry naming them."""
    root = tmp_path / "mirror"
    files = {"eurogp2026/a.csv": b"x,y\n1,2\n" * 200, "gecco2025/logs/b.std": b"Gen 0\n" * 300,
             "c.xml": b"<mujoco/>\n"}
    entries = []
    for name, data in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_bytes(data)
        entries.append(rf.ReferenceFile(name, "owner/repo", "0" * 40, name,
                                        hashlib.sha256(data).hexdigest(), len(data)))
    monkeypatch.setattr(rf, "registry", lambda: entries)
    server = ThreadingHTTPServer(("127.0.0.1", 0), partial(_Handler, directory=str(root)))
    server.requests, server.breaks, server.wrong = [], {}, set()
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server, f"http://127.0.0.1:{server.server_address[1]}", files
    server.shutdown()
    server.server_close()


def test_fetch_downloads_checks_and_skips_what_is_there(mirror, tmp_path):
    server, url, files = mirror
    dest = tmp_path / "cache"
    paths = rf.fetch(dest, base_url=url, retries=0)
    assert sorted(p.relative_to(dest).as_posix() for p in paths) == sorted(files)
    for name, data in files.items():
        assert (dest / name).read_bytes() == data
    asked = len(server.requests)
    rf.fetch(dest, base_url=url, retries=0)  # everything there and right: nothing asked
    assert len(server.requests) == asked


def test_a_file_that_does_not_match_its_checksum_is_refused_and_not_kept(mirror, tmp_path):
    server, url, _ = mirror
    server.wrong.add("c.xml")
    dest = tmp_path / "cache"
    with pytest.raises(ValueError, match="c.xml"):
        rf.fetch(dest, base_url=url, only="c.xml", retries=0)
    assert not any(dest.rglob("*c.xml*")) and not [p for p in dest.rglob("*") if p.is_file()]


def test_a_broken_download_is_tried_again_and_never_leaves_a_half_file(mirror, tmp_path):
    server, url, files = mirror
    name = "gecco2025/logs/b.std"
    dest = tmp_path / "cache"
    server.breaks[name] = 1
    rf.fetch(dest, base_url=url, only="b.std", retries=1)
    assert (dest / name).read_bytes() == files[name]
    assert server.requests.count(name) == 2
    server.breaks[name] = 5  # broken every time: an error, and no file at all
    (dest / name).unlink()
    with pytest.raises(Exception):  # noqa: B017 - requests' error for a cut connection
        rf.fetch(dest, base_url=url, only="b.std", retries=1)
    assert [p.name for p in dest.rglob("*") if p.is_file()] == []


def test_find_dir_prefers_the_given_folder_then_the_cache_and_says_how_to_fetch(
        tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv(rf.ENV_DIR, str(cache))
    monkeypatch.setattr(rf, "checkout_dir", lambda: tmp_path / "none")
    with pytest.raises(rf.ReferenceMissing, match="matpg reference fetch"):
        rf.find_dir(need="eurogp2026/all_data.csv")
    (cache / "eurogp2026").mkdir(parents=True)
    (cache / "eurogp2026" / "all_data.csv").write_text("x\n")
    assert rf.find_dir(need="eurogp2026/all_data.csv") == cache
    assert rf.find_dir(tmp_path) == tmp_path
    with pytest.raises(rf.ReferenceMissing, match="not found"):
        rf.find_dir(tmp_path / "nowhere")


def test_the_registry_pins_every_file_and_matches_the_developers_copy():
    entries = rf.registry()
    assert len({e.name for e in entries}) == len(entries) == 276
    assert all(len(e.commit) == 40 and len(e.sha256) == 64 for e in entries)
    assert entries[0].url().startswith(rf.GITHUB_RAW + "/gegelati/")
    copy = rf.checkout_dir()
    if not copy.is_dir():
        pytest.skip(f"no developers' copy of the authors' data at {copy} to compare with")
    present = [e for e in entries if (copy / e.name).is_file()]
    assert len(present) >= 150
    assert [e.name for e in present if rf.sha256(copy / e.name) != e.sha256] == []


def test_matpg_reference_fetch_on_the_command_line(mirror, tmp_path):
    from typer.testing import CliRunner

    from matpg.cli import app
    from tests.helpers import one_line_error

    server, url, files = mirror
    dest = tmp_path / "cache"
    result = CliRunner().invoke(app, ["reference", "fetch", "--dest", str(dest),
                                      "--base-url", url])
    assert result.exit_code == 0, result.output
    assert f"{len(files)} files: {len(files)} in {dest}" in result.output
    server.wrong.add("c.xml")
    (dest / "c.xml").unlink()
    one_line_error(CliRunner().invoke(app, ["reference", "fetch", "--dest", str(dest),
                                            "--base-url", url, "--only", "c.xml"]),
                   "refused", "c.xml")
    assert not (dest / "c.xml").exists()
