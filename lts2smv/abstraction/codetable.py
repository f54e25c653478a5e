"""Rows of small integer columns packed into codes that sort like the rows, so that a block of rows
is one sort (the values of codes met so far: ``codeindex.Seen``)."""
from __future__ import annotations

from typing import Sequence

import numpy as np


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
