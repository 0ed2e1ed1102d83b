"""Behavioural archive: a FIFO of recorded program executions, to reject clones.

Each entry is (group, observation, result). A newly mutated program whose results on the
archived observations are all within ``tolerance`` of one archived group's results behaves
like an existing program and is mutated again (SPEC section 3).

Which executions get recorded is decided by the evaluator from its own seeded stream, so
the archive is the same whatever the number of workers (see ``matpg.evaluate``).
"""

from __future__ import annotations

from collections import deque

import numpy as np


class BehaviourArchive:
    """FIFO of ``size`` entries of (group key, observation ``(n_obs,)``, result float64)."""

    def __init__(self, size: int = 50, tolerance: float = 1e-4):
        self.size = size
        self.tolerance = tolerance
        self.entries: deque = deque(maxlen=size)
        self._next_dead_key = -1
        self._table: tuple | None = None  # (observations, results, group, n_groups)

    def tables(self, n_obs: int = 0) -> tuple:
        """The entries as arrays: ``(observations (n, n_obs) float64, results (n,)
        float64, group (n,) intp, n_groups)``, where ``group`` numbers the entries' keys
        in order of first appearance. Built once per change of the entries (the archive
        is read thousands of times per generation between changes); shared, so read
        them, do not write into them. An empty archive gives ``(0, n_obs)`` observations.
        """
        if not self.entries:
            return (np.zeros((0, n_obs)), np.zeros(0), np.zeros(0, dtype=np.intp), 0)
        if self._table is None:
            index: dict = {}
            group = np.array([index.setdefault(e[0], len(index)) for e in self.entries],
                             dtype=np.intp)
            self._table = (np.stack([e[1] for e in self.entries]),
                           np.array([e[2] for e in self.entries]), group, len(index))
        return self._table

    def __len__(self) -> int:
        return len(self.entries)

    def add(self, key, observation: np.ndarray, result: float) -> None:
        """Record one execution; the oldest entry goes when the archive is full."""
        self.entries.append((key, np.array(observation, dtype=np.float64), float(result)))
        self._table = None

    def observations(self) -> np.ndarray:
        """``(n_entries, n_obs)`` float64 archived observations (``(0, 0)`` when empty).

        The array is shared until the entries change: read it, do not write into it."""
        if not self.entries:
            return np.zeros((0, 0))
        return self.tables()[0]

    def remap(self, program_remap: np.ndarray) -> None:
        """Follow a program renumbering; entries of freed programs keep a private key."""
        dead: dict[int, int] = {}
        entries = []
        for key, obs, result in self.entries:
            new = int(program_remap[key]) if 0 <= key < len(program_remap) else -1
            if new < 0:
                if key not in dead:
                    dead[key] = self._next_dead_key
                    self._next_dead_key -= 1
                new = dead[key] if key >= 0 else key
            entries.append((new, obs, result))
        self.entries = deque(entries, maxlen=self.size)
        self._table = None

    def to_arrays(self) -> dict:
        """Plain arrays for checkpoints."""
        if not self.entries:
            return {"archive_keys": np.zeros(0, np.int64),
                    "archive_obs": np.zeros((0, 0)), "archive_results": np.zeros(0)}
        return {
            "archive_keys": np.array([e[0] for e in self.entries], dtype=np.int64),
            "archive_obs": self.observations().copy(),
            "archive_results": np.array([e[2] for e in self.entries]),
        }

    def load_arrays(self, arrays: dict) -> None:
        """Inverse of :meth:`to_arrays`."""
        self.entries.clear()
        self._table = None
        for k, o, r in zip(arrays["archive_keys"], arrays["archive_obs"],
                           arrays["archive_results"], strict=True):
            self.add(int(k), o, r)
        keys = [e[0] for e in self.entries if e[0] < 0]
        self._next_dead_key = min(keys, default=0) - 1


__all__ = [
    "BehaviourArchive",
]
