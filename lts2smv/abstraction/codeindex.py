"""Numbers of distinct int64 codes in the order they were first added, found with a sorted copy.

The label caches (pair cells, triple situations) keep their facts in numpy arrays indexed by
these numbers, so a lookup of many codes is one ``searchsorted`` instead of a dict per code.
"""
from __future__ import annotations

import numpy as np


class CodeIndex:
    """Append-only numbering of codes: ``find`` gives each code's number, -1 if never added."""

    def __init__(self):
        self.codes = np.zeros(0, dtype=np.int64)
        self._sorted = np.zeros(0, dtype=np.int64)
        self._at = np.zeros(0, dtype=np.int64)  # _sorted[n] is codes[_at[n]]

    def __len__(self) -> int:
        return len(self.codes)

    def find(self, codes: np.ndarray) -> np.ndarray:
        if not len(self._sorted):
            return np.full(len(codes), -1, dtype=np.int64)
        pos = np.minimum(np.searchsorted(self._sorted, codes), len(self._sorted) - 1)
        return np.where(self._sorted[pos] == codes, self._at[pos], -1)

    def add(self, codes: np.ndarray) -> None:
        """Number the distinct codes ``codes``, none of them added before, after the others."""
        self.codes = np.concatenate([self.codes, np.asarray(codes, dtype=np.int64)])
        self._at = np.argsort(self.codes, kind="stable")
        self._sorted = self.codes[self._at]
