"""Run-folder rows and checksums: write_csv, read_csv_rows, read_run_rows, array_checksum."""

import hashlib

import numpy as np
import pytest

from matpg.run_folder import (
    RunFolderError,
    array_checksum,
    read_csv_rows,
    read_run_rows,
    write_csv,
)

# ---------------------------------------------------------------- array_checksum


def test_array_checksum_is_sha256_of_name_dtype_shape_and_bytes_in_name_order():
    b = np.array([1, 2], dtype="<i4")
    a = np.array([[0.5, -1.0, 2.0]], dtype="<f8")
    h = hashlib.sha256()
    h.update(b"a|<f8|(1, 3)|" + a.tobytes())
    h.update(b"b|<i4|(2,)|" + b.tobytes())
    got = array_checksum({"b": b, "a": a})
    assert got.shape == (32,) and got.dtype == np.uint8
    assert got.tobytes() == h.digest()


def test_array_checksum_ignores_insertion_order_but_not_which_name_holds_which_array():
    x, y = np.arange(3.0), np.arange(3.0) + 10
    assert np.array_equal(array_checksum({"x": x, "y": y}), array_checksum({"y": y, "x": x}))
    assert not np.array_equal(array_checksum({"x": x, "y": y}),
                              array_checksum({"x": y, "y": x}))
    assert not np.array_equal(array_checksum({"x": x}), array_checksum({"z": x}))


def test_array_checksum_tells_apart_arrays_of_equal_bytes():
    """Same bytes, another dtype or shape: another checksum."""
    zeros_i, zeros_f = np.zeros(4, dtype=np.int32), np.zeros(4, dtype=np.float32)
    assert zeros_i.tobytes() == zeros_f.tobytes()
    assert not np.array_equal(array_checksum({"a": zeros_i}), array_checksum({"a": zeros_f}))
    m = np.arange(6, dtype=np.int64)
    assert not np.array_equal(array_checksum({"a": m.reshape(2, 3)}),
                              array_checksum({"a": m.reshape(3, 2)}))


def test_array_checksum_changes_with_one_value_and_not_with_memory_layout():
    a = np.arange(12.0).reshape(3, 4)
    changed = a.copy()
    changed[2, 3] = 11.5
    assert not np.array_equal(array_checksum({"a": a}), array_checksum({"a": changed}))
    assert np.array_equal(array_checksum({"a": a}), array_checksum({"a": np.asfortranarray(a)}))
    assert np.array_equal(array_checksum({"a": a[:, ::2]}),
                          array_checksum({"a": a[:, ::2].copy()}))


def test_array_checksum_of_no_arrays_is_the_empty_digest():
    assert array_checksum({}).tobytes() == hashlib.sha256().digest()


# ------------------------------------------------------------- write_csv / read_csv_rows


def test_write_csv_writes_the_columns_in_order_with_missing_and_none_empty(tmp_path):
    """Keys outside ``columns`` are left out; 0, False and "" are values, not missing."""
    path = tmp_path / "metrics.csv"
    rows = [{"b": 2, "generation": 0, "extra": "dropped"},
            {"generation": 1, "b": None, "a": 0},
            {"a": False, "generation": 2, "b": "x,y"}]
    write_csv(path, rows, ["generation", "b", "a"])
    assert path.read_bytes() == b'generation,b,a\n0,2,\n1,,0\n2,"x,y",False\n'
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.csv"]  # no temporary left


def test_write_csv_of_no_rows_writes_the_header(tmp_path):
    path = tmp_path / "empty.csv"
    write_csv(path, [], ["generation", "score"])
    assert path.read_text() == "generation,score\n"
    assert read_csv_rows(path) == []


def test_read_csv_rows_reads_back_write_csv_as_strings(tmp_path):
    """Values come back as strings, missing ones as "", a field's own newlines and
    leading spaces kept."""
    path = tmp_path / "rows.csv"
    rows = [{"generation": 0, "note": 'say "hi"', "score": 1.5},
            {"generation": 1, "note": "two\r\nlines", "score": None},
            {"generation": 2, "note": " padded", "score": -0.0}]
    write_csv(path, rows, ["generation", "score", "note"])
    back = read_csv_rows(path)
    assert back == [{"generation": "0", "score": "1.5", "note": 'say "hi"'},
                    {"generation": "1", "score": "", "note": "two\r\nlines"},
                    {"generation": "2", "score": "-0.0", "note": " padded"}]
    assert list(back[0]) == ["generation", "score", "note"]


# --------------------------------------------------------------------- read_run_rows


def test_read_run_rows_returns_the_rows_unchanged(tmp_path):
    path = tmp_path / "metrics.csv"
    path.write_text("generation,train_max\n0,1.5\n1,\n12,3\n")
    assert read_run_rows(path) == [{"generation": "0", "train_max": "1.5"},
                                   {"generation": "1", "train_max": ""},
                                   {"generation": "12", "train_max": "3"}]


def test_read_run_rows_of_a_header_only_file_is_empty(tmp_path):
    path = tmp_path / "metrics.csv"
    path.write_text("generation,train_max\n")
    assert read_run_rows(path) == []


def test_read_run_rows_without_a_generation_column_names_it(tmp_path):
    path = tmp_path / "metrics.csv"
    path.write_text("gen,train_max\n0,1.5\n")
    with pytest.raises(RunFolderError, match="no generation column") as e:
        read_run_rows(path)
    assert str(path) in str(e.value)


@pytest.mark.parametrize("text", [
    "generation,x\n0,1\n1.5,2\n",  # not an integer
    "generation,x\n0,1\n,2\n",  # empty generation
    "x,generation\n1,0\n2\n",  # short row: no generation field
])
def test_read_run_rows_refuses_a_row_without_an_integer_generation(tmp_path, text):
    path = tmp_path / "metrics.csv"
    path.write_text(text)
    with pytest.raises(RunFolderError, match="damaged") as e:
        read_run_rows(path)
    assert str(path) in str(e.value)


def test_read_run_rows_refuses_a_missing_or_undecodable_file(tmp_path):
    with pytest.raises(RunFolderError, match="damaged"):
        read_run_rows(tmp_path / "absent.csv")
    path = tmp_path / "metrics.csv"
    path.write_bytes(b"generation,x\n0,\xff\xfe\x80\n")
    with pytest.raises(RunFolderError, match="damaged"):
        read_run_rows(path)
