"""Labels of one shard's walked states, made on its worker (``label_matrix`` in slices).

A state's labels depend on its key and, only where its covering is unsure, on its witness, so
they can be computed where the shard is walked; the merge reorders them and relabels the one
state whose witness it changes (the initial state's). Slices of at most ``SLICE`` states keep
``label_matrix`` in this process (a Dask worker may not fork a pool) and bound its memory.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.labelarray import label_matrix

SLICE = 150_000
WHY = 3  # a covering is unsure because of one triple of windows: (robot, pivot) each


def why_row(trio: Sequence[tuple[int, int]]) -> list[int]:
    """The windows of an unsure covering as a fixed-width integer row, -1 padded."""
    flat = [int(x) for pair in trio for x in pair][: 2 * WHY]
    return flat + [-1] * (2 * WHY - len(flat))


def why_trio(row: Sequence[int]) -> tuple[tuple[int, int], ...]:
    return tuple((int(row[i]), int(row[i + 1])) for i in range(0, len(row), 2) if row[i] >= 0)


def shard_labels(ev: Events, k: int, keys: np.ndarray, witness_of: Callable[[int], Sequence]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(label rows, local ids of unsure states, their windows) of the states ``keys`` (one row each)."""
    parts, unsure, why = [], [], []
    for lo in range(0, len(keys), SLICE):
        hi = min(len(keys), lo + SLICE)
        rows, bad = label_matrix(ev, k, keys[lo:hi], lambda r, lo=lo: witness_of(lo + r))
        parts.append(rows)
        for r, trio in bad:
            unsure.append(lo + r)
            why.append(why_row(trio))
    width = 3 + k * (k - 1) // 2
    labels = np.concatenate(parts) if parts else np.zeros((0, width), bool)
    return labels, np.array(unsure, np.int64), np.array(why, np.int64).reshape(len(why), 2 * WHY)
