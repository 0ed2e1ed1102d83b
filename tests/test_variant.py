"""A configuration variant's three names, and the folder name read back."""

import itertools

import pytest

from matpg.analysis.stats import T1_ROWS, t1_label, t1_row_label
from matpg.variant import Variant

# (algorithm, selection, episodes, observation) -> label, folder, T1 label (by hand)
NAMES = [
    (("maple", "tournament", False, "index"), "Tourn. MAPLE", "naive_tournament_maple",
     "MAPLE Tourn."),
    (("matpg", "lexicase", False, "index"), "Lexi. MATPG", "naive_lexicase_matpg",
     "MATPG Lexi."),
    (("matpg", "lexicase", True, "index"), "Lexi. ep. MATPG", "naive_lexicase_matpg_episodes",
     "MATPG Lexi. ep."),
    (("maple", "lexicase", False, "structure"), "Lexi. MAPLE (structure)",
     "naive_lexicase_maple_structure", "MAPLE (structure) Lexi."),
    (("matpg", "lexicase", True, "structure"), "Lexi. ep. MATPG (structure)",
     "naive_lexicase_matpg_episodes_structure", "MATPG (structure) Lexi. ep."),
    # Episode cases are a lexicase setting: a tournament has no such variant.
    (("matpg", "tournament", True, "index"), "Tourn. MATPG", "naive_tournament_matpg",
     "MATPG Tourn."),
]


@pytest.mark.parametrize("fields,label,folder,t1", NAMES)
def test_each_variant_has_its_three_names(fields, label, folder, t1):
    v = Variant(*fields)
    assert (v.label, v.folder, v.t1_label) == (label, folder, t1)
    assert t1_label(v.label) == t1  # Table 1's label read from matpg's label
    assert t1_row_label(v.folder) == t1  # and from the re-test files' folder


def test_every_variant_is_read_back_from_its_folder():
    for alg, sel, ep, obs in itertools.product(["maple", "matpg"], ["tournament", "lexicase"],
                                               [False, True], ["index", "structure"]):
        v = Variant(alg, sel, ep, obs)
        back = Variant.from_folder(v.folder)
        assert back is not None and back.folder == v.folder and back.label == v.label


@pytest.mark.parametrize("folder", ["naive_lexicase", "best_lexicase_matpg",
                                    "naive_random_matpg", "naive_lexicase_tpg",
                                    "naive_lexicase_matpg_structure_extra",
                                    "naive_lexicase_matpg_index"])
def test_other_folder_names_name_no_variant(folder):
    assert Variant.from_folder(folder) is None
    assert t1_row_label(folder) is None


def test_table1_rows_are_the_papers_four_in_its_order():
    assert T1_ROWS == {"naive_tournament_maple": "MAPLE Tourn.",
                       "naive_tournament_matpg": "MATPG Tourn.",
                       "naive_lexicase_maple": "MAPLE Lexi.",
                       "naive_lexicase_matpg": "MATPG Lexi."}
    assert list(T1_ROWS) == ["naive_tournament_maple", "naive_tournament_matpg",
                             "naive_lexicase_maple", "naive_lexicase_matpg"]
