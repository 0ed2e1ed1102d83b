"""``versions.record``'s stretches, on hand-made version sets: every recorded column
counts as a change, and a resume drops the stretches that start at or after it."""

import pytest

from matpg import versions

NOW = {c: f"{c}-1" for c in versions.COLUMNS[1:]}


@pytest.mark.parametrize("column", versions.COLUMNS[1:])
def test_a_change_of_any_recorded_version_is_a_new_stretch(tmp_path, column):
    versions.record(tmp_path, 0, now=NOW)
    changed = {**NOW, column: f"{column}-2"}
    if column in versions.PHYSICS:  # refused unless allowed, and the message names it
        with pytest.raises(versions.VersionChangeError, match=f"ran with {column} {column}-1"):
            versions.record(tmp_path, 4, now=changed)
        assert [r["from_generation"] for r in versions.read(tmp_path)] == ["0"]
    versions.record(tmp_path, 4, allow_change=True, now=changed)
    rows = versions.read(tmp_path)
    assert [(r["from_generation"], r[column]) for r in rows] == [
        ("0", f"{column}-1"), ("4", f"{column}-2")]
    # resumed later under the same versions: nothing new
    versions.record(tmp_path, 6, now=changed)
    assert versions.read(tmp_path) == rows


def test_a_resume_drops_the_stretch_that_starts_at_its_generation(tmp_path):
    # Generation 5 was started under another numpy (allowed), and the process killed
    # before its checkpoint: resumed at 5 under the first versions, the run never ran
    # under the other numpy, so its row goes and nothing is refused.
    versions.record(tmp_path, 0, now=NOW)
    versions.record(tmp_path, 5, allow_change=True, now={**NOW, "numpy": "numpy-2"})
    assert [r["from_generation"] for r in versions.read(tmp_path)] == ["0", "5"]
    versions.record(tmp_path, 5, now=NOW)
    assert [(r["from_generation"], r["numpy"]) for r in versions.read(tmp_path)] == [
        ("0", "numpy-1")]
