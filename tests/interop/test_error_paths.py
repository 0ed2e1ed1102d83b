"""Error paths of the Gegelati graph and parameter readers that no other test reaches."""

from pathlib import Path

import pytest

from matpg.core.graph import MAX_EDGES
from matpg.interop.gegelati import DotGraph, GegelatiError, check_task, parse_dot
from matpg.interop.gegelati_params import read_params

DATA = Path(__file__).resolve().parents[1] / "data" / "gegelati"
TEXT = (DATA / "matpg_inverted_double_pendulum_0.dot").read_text()

LINES_397 = 'I720397 [shape=box style=invis label="18|0&1|3#1|5&#92;n"] //0.952614|0.360821|'
DECLARE_397 = 'P720397 [fillcolor="#cccccc" shape=point label="0"] //'
LINK_397 = "P720397 -> I720397[style=invis]"
EDGE_397 = "T100679 -> P720397 -> A150465"


def _edited(old: str, new: str, count: int = 1) -> str:
    """The file with the first ``count`` occurrences of ``old`` (-1: all) replaced."""
    assert old in TEXT, old
    return TEXT.replace(old, new, count)


def _labelled(label: str) -> str:
    """The file with action vertex A56588 (declared twice, one edge) labelled ``label``."""
    old = 'A56588 [fillcolor="#ff3366" shape=box margin=0.03 width=0 height=0 label="0"]'
    assert TEXT.count(old) == 2
    return _edited(old, old.replace('label="0"', f'label="{label}"'), -1)


def test_the_unedited_file_parses():
    g = parse_dot(TEXT)
    assert g.root == "T100679" and g.programs["P720397"].constants == [(0.952614, 0.360821)]


# (old, new, words of the message): one per guard of parse_dot and _program_lines.
BAD = {
    "constants without the last '|'": (
        "//0.952614|0.360821|", "//0.952614|0.360821",
        r"I720397: constants '0.952614\|0.360821' do not end with '\|'"),
    "constants that are not numbers": (
        "//0.952614|0.360821|", "//0.952614|zero|",
        r"I720397: constants '0.952614\|zero\|' are not numbers"),
    "lines without the last separator": (
        'label="18|0&1|3#1|5&#92;n"', 'label="18|0&1|3#1|5"',
        "I720397: the program lines do not end with &#92;n"),
    "a line without its '&'": (
        'label="18|0&1|3#1|5&#92;n"', 'label="18|0|1|3#1|5&#92;n"',
        r"I720397: line 0 '18\|0\|1\|3#1\|5' is not instruction\|destination&"),
    "an operand that is not source|location": (
        'label="18|0&1|3#1|5&#92;n"', 'label="18|0&1|3#1-5&#92;n"',
        r"I720397: line 0: operand '1-5' is not source\|location"),
    "one operand": (
        'label="18|0&1|3#1|5&#92;n"', 'label="18|0&1|3&#92;n"',
        "I720397: line 0: 1 operands \\(the application's lines have 2\\)"),
    "three operands": (
        'label="18|0&1|3#1|5&#92;n"', 'label="18|0&1|3#1|5#0|1&#92;n"',
        "line 0: 3 operands"),
    "a program declared twice": (
        DECLARE_397, f"{DECLARE_397}\n\t\t{DECLARE_397}",
        r"graph:\d+: program P720397 declared twice"),
    "lines given twice": (
        LINES_397, f"{LINES_397}\n\t\t{LINES_397}",
        r"graph:\d+: program lines I720397 given twice"),
    "a link between two ids": (
        LINK_397, "P720397 -> I720396[style=invis]",
        "P720397 -> I720396: a program and its lines share their id"),
    "a short edge of a program not printed before": (
        EDGE_397, "T100679 -> P720397",
        "T100679 -> P720397 names no destination and the program was not printed"),
    "a program without lines": (
        LINES_397, "", r"program P720397 has no lines \(no I720397 line\)"),
    "a program without its link": (
        LINK_397, "", "program P720397 has no 'P720397 -> I720397' line"),
    "no constants for constant instructions": (
        'label="11|0&1|5#1|2&#92;n"] //-0.141370|2.484950|', 'label="11|0&1|5#1|2&#92;n"]',
        "I720399 has no per-line constants .* but uses constant instructions"),
    "lines of an undeclared program": (
        LINES_397, f'{LINES_397}\n\t\tI42 [shape=box style=invis label=""]',
        r"graph:\d+: lines I42 of an undeclared program P42"),
    "an edge from an undeclared team": (
        EDGE_397, "T5 -> P720397 -> A150465", r"graph:\d+: edge from an undeclared team T5"),
    "a team edge with an undeclared program": (
        EDGE_397, "T100679 -> P777 -> A150465",
        r"graph:\d+: edge with an undeclared program P777"),
    "an edge from an undeclared action vertex": (
        "A130689 -> P720399", "A999 -> P720399",
        r"graph:\d+: edge from an undeclared action vertex A999"),
    "a team without edges": (
        EDGE_397, f'{EDGE_397}\n\t\tT5 [fillcolor="#66ddff"]',
        "graph: team T5 has no outgoing edge"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_malformed_graph_file_is_refused_saying_what_is_wrong(case):
    old, new, words = BAD[case]
    with pytest.raises(GegelatiError, match=words) as e:
        parse_dot(_edited(old, new))
    assert "\n" not in str(e.value)


def test_the_forms_next_to_the_refused_ones_are_read():
    # Gegelati 1.4's short edge, for a program printed with its destination before.
    g = parse_dot(_edited("T100679 -> P720395 -> A56588",
                          "T100679 -> P720395 -> A56588\n\t\tT100679 -> P720395"))
    assert g.teams["T100679"][:2] == [("P720395", "A56588"), ("P720395", "A56588")]
    # No constants comment is fine for lines without constant instructions.
    g = parse_dot(_edited('label="11|0&1|5#1|2&#92;n"] //-0.141370|2.484950|',
                          'label="1|0&1|5#1|2&#92;n"]'))
    assert g.programs["P720399"].constants == [(0.0, 0.0)]
    # A label of as many classes as the vertex has edges.
    assert parse_dot(_labelled("3")).actions["A56588"] == [("P720398", 3)]


@pytest.mark.parametrize("label,n", [("0-1", 2), ("-0", 2), ("0--1", 3)])
def test_an_action_label_of_other_classes_than_its_edges_is_refused(label, n):
    with pytest.raises(GegelatiError, match=f"graph: action vertex A56588 has 1 action edges "
                                            f"but its label '{label}' lists {n} classes"):
        parse_dot(_labelled(label))


def _wide_team(n_edges: int) -> DotGraph:
    return DotGraph(teams={"T1": [(f"P{k}", "A1") for k in range(n_edges)]},
                    actions={"A1": [("P0", 0)]}, order=["T1", "A1"], root="T1",
                    source="wide.dot")


def test_check_task_refuses_a_vertex_of_more_edges_than_matpg_holds():
    with pytest.raises(GegelatiError, match=f"wide.dot: T1 has {MAX_EDGES + 1} edges; "
                                            f"matpg's vertices hold at most {MAX_EDGES}"):
        check_task(_wide_team(MAX_EDGES + 1), 4, 1, "pendulum")
    check_task(_wide_team(MAX_EDGES), 4, 1, "pendulum")


# ----------------------------------------------------------------- gegelati_params.py


def test_a_parameter_file_that_cannot_be_read_is_refused(tmp_path):
    with pytest.raises(GegelatiError, match=r"none.json: cannot read the parameter file "
                                            r"\(No such file or directory\)"):
        read_params(tmp_path / "none.json")
    folder = tmp_path / "folder.json"
    folder.mkdir()
    with pytest.raises(GegelatiError, match=r"folder.json: cannot read the parameter file "
                                            r"\(Is a directory\)"):
        read_params(folder)


@pytest.mark.parametrize("text", ["[1, 2]", "3", '"archiveSize"', "null",
                                  "// a comment\n[]"])
def test_a_parameter_file_that_is_no_json_object_is_refused(tmp_path, text):
    path = tmp_path / "p.json"
    path.write_text(text)
    with pytest.raises(GegelatiError, match=r"p.json: not a Gegelati parameter file "
                                            r"\(no JSON object\)"):
        read_params(path)


def test_a_json_object_with_comments_is_a_parameter_file(tmp_path):
    path = tmp_path / "p.json"
    path.write_text('// exported\n{"archiveSize": 50 /* roots */}')
    assert read_params(path) == {"archiveSize": 50}
