"""A configuration variant and its three names, decided in one place.

The paper's four configurations are tournament or lexicase selection of MAPLE or MATPG
agents. matpg adds lexicase on episode cases (no task labels) and agents that observe
something other than the obstacle's index (its structure). Each variant is named

- in matpg's tables and figures (:func:`matpg.analysis.tables.load_runs`'s
  ``configuration``): ``"Lexi. MATPG"``, ``"Lexi. ep. MATPG"``, ``"Lexi. MATPG (structure)"``;
- in the published re-test files' ``folder`` column
  (:func:`matpg.evaluate.retest.champion_identity`): ``naive_lexicase_matpg``,
  ``naive_lexicase_matpg_episodes``, ``naive_lexicase_matpg_structure``;
- in Table 1's ``Algo Sel.`` column: ``"MATPG Lexi."``, ``"MATPG Lexi. ep."``,
  ``"MATPG (structure) Lexi."``.
"""

from __future__ import annotations

from dataclasses import dataclass

SELECTION_LABELS = {"tournament": "Tourn.", "lexicase": "Lexi."}
ALGORITHM_LABELS = {"maple": "MAPLE", "matpg": "MATPG"}


@dataclass(frozen=True)
class Variant:
    """A configuration: ``algorithm`` (maple, matpg), ``selection`` (tournament, lexicase),
    ``episodes`` (lexicase on episode cases: no task labels; ignored for tournament) and
    ``observation`` (what the agents observe of the obstacle: ``index``, ``structure``)."""

    algorithm: str
    selection: str
    episodes: bool = False
    observation: str = "index"

    @property
    def _by_episodes(self) -> bool:
        return self.selection == "lexicase" and self.episodes

    def _parts(self) -> tuple[str, str, str]:
        """The selection's, the algorithm's and the observation's words."""
        sel = "Lexi. ep." if self._by_episodes else SELECTION_LABELS.get(
            self.selection, self.selection.capitalize())
        alg = ALGORITHM_LABELS.get(self.algorithm, self.algorithm.upper())
        observed = "" if self.observation == "index" else f" ({self.observation})"
        return sel, alg, observed

    @property
    def label(self) -> str:
        """matpg's label: ``"Lexi. MATPG"``, ``"Lexi. ep. MATPG (structure)"``."""
        sel, alg, observed = self._parts()
        return f"{sel} {alg}{observed}"

    @property
    def t1_label(self) -> str:
        """Table 1's label: the algorithm, with what it observes, then the selection
        (``"MATPG (structure) Lexi."``)."""
        sel, alg, observed = self._parts()
        return f"{alg}{observed} {sel}"

    @property
    def folder(self) -> str:
        """The published files' name: ``naive_<selection>_<algorithm>``, then ``_episodes``
        and ``_<observation>`` for matpg's variants (kept apart from the paper's four)."""
        name = f"naive_{self.selection}_{self.algorithm}"
        if self._by_episodes:
            name += "_episodes"
        if self.observation != "index":
            name += f"_{self.observation}"
        return name

    @classmethod
    def from_folder(cls, folder: str) -> Variant | None:
        """The variant a published-style folder name names (the inverse of :attr:`folder`);
        None for a name of another form or of an unknown selection or algorithm."""
        parts = folder.split("_")
        if len(parts) < 3 or parts[0] != "naive" or parts[1] not in SELECTION_LABELS \
                or parts[2] not in ALGORITHM_LABELS:
            return None
        rest = parts[3:]
        episodes = rest[:1] == ["episodes"] and parts[1] == "lexicase"
        if episodes:
            rest = rest[1:]
        if len(rest) > 1 or rest == ["index"]:
            return None
        return cls(parts[2], parts[1], episodes, rest[0] if rest else "index")
