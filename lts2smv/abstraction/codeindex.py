"""Codes met so far, kept sorted: numbers in the order first added, and values per code.

The label caches (pair cells, triple situations) keep their facts in numpy arrays indexed by
these numbers, and the sequence tables keep one value per code (``Seen``), so a lookup of many
codes is one ``searchsorted`` instead of a dict per code. Codes are int64 or fixed-size bytes
(``codetable.Packing``).
"""
from __future__ import annotations

import numpy as np


class CodeIndex:
    """Append-only numbering of codes: ``find`` gives each code's number, -1 if never added."""

    def __init__(self, dtype=np.int64):
        self._sorted = np.zeros(0, dtype=dtype)
        self._at = np.zeros(0, dtype=np.int64)  # _sorted[n] was added as number _at[n]

    def __len__(self) -> int:
        return len(self._at)

    def find(self, codes: np.ndarray) -> np.ndarray:
        if not len(self._sorted):
            return np.full(len(codes), -1, dtype=np.int64)
        pos = np.minimum(np.searchsorted(self._sorted, codes), len(self._sorted) - 1)
        return np.where(self._sorted[pos] == codes, self._at[pos], -1)

    def add(self, codes: np.ndarray) -> None:
        """Number the distinct codes ``codes``, none of them added before, after the others."""
        codes = np.asarray(codes, dtype=self._sorted.dtype)
        order = np.argsort(codes, kind="stable")
        pos = np.searchsorted(self._sorted, codes[order])
        self._sorted = np.insert(self._sorted, pos, codes[order])
        self._at = np.insert(self._at, pos, len(self._at) + order)


class Seen:
    """A value per code met so far: only codes never met reach ``make``, in increasing order."""

    def __init__(self, dtype):
        self.index = CodeIndex(dtype)
        self.values = np.zeros(0, np.int64)

    def lookup(self, codes: np.ndarray, make) -> np.ndarray:
        """The value of every code; ``make(where)`` gives those of the new distinct codes, where
        indexes a first occurrence of each in ``codes``."""
        distinct, first, inv = np.unique(codes, return_index=True, return_inverse=True)
        number = self.index.find(distinct)
        new = np.flatnonzero(number < 0)
        if len(new):
            self.values = np.concatenate([self.values, np.asarray(make(first[new]), dtype=np.int64)])
            number[new] = len(self.index) + np.arange(len(new))
            self.index.add(distinct[new])
        return self.values[number[inv.reshape(-1)]]
