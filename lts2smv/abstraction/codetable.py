"""Tables of integer codes: rows of small columns packed into codes that sort like the rows, and
the values of the codes met so far, so that a block is one sort and only new codes reach Python."""
from __future__ import annotations

from typing import Sequence

import numpy as np


class Seen:
    """Values of the codes met so far, kept sorted: a block of codes is one ``np.unique`` and one
    ``searchsorted``, and only codes never met reach ``make`` (in increasing order)."""

    def __init__(self, dtype):
        self.codes = np.zeros(0, dtype)
        self.values = np.zeros(0, np.int64)

    def lookup(self, codes: np.ndarray, make) -> np.ndarray:
        """The value of every code; ``make(where)`` gives those of the new distinct codes, where
        indexes a first occurrence of each in ``codes``."""
        distinct, first, inv = np.unique(codes, return_index=True, return_inverse=True)
        at = np.searchsorted(self.codes, distinct)
        known = np.zeros(len(distinct), bool)
        inside = at < len(self.codes)
        known[inside] = self.codes[at[inside]] == distinct[inside]
        values = np.empty(len(distinct), np.int64)
        values[known] = self.values[at[known]]
        new = np.flatnonzero(~known)
        if len(new):
            values[new] = make(first[new])
            self.codes = np.insert(self.codes, at[new], distinct[new])
            self.values = np.insert(self.values, at[new], values[new])
        return values[inv.reshape(-1)]


class Packing:
    """Rows of non-negative integer columns of fixed bit widths as codes whose order is the rows'
    lexicographic order: int64 when they fit in 63 bits, else big-endian words viewed as bytes."""

    def __init__(self, widths: Sequence[int]):
        self.words: list[list[tuple[int, int]]] = [[]]
        used = 0
        for c, w in enumerate(widths):
            if used + w > 63 and self.words[-1]:
                self.words.append([])
                used = 0
            self.words[-1].append((c, w))
            used += w
        self.dtype = np.int64 if len(self.words) == 1 else np.dtype((np.void, 8 * len(self.words)))

    def codes(self, columns: Sequence[np.ndarray]) -> np.ndarray:
        n = len(columns[0])
        out = np.zeros((n, len(self.words)), np.int64)
        for x, word in enumerate(self.words):
            for c, w in word:
                out[:, x] = (out[:, x] << w) | columns[c]
        if len(self.words) == 1:
            return out[:, 0]
        return np.ascontiguousarray(out.astype(">i8")).view(self.dtype).reshape(-1)
