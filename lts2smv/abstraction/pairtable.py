"""Pair-cell facts kept across label calls: each distinct cell (a, b, bits) computed once per process.

Whether robot i sees robot j, which of their pockets meet and the ``order_code`` of each meeting
pocket pair depend only on the pair cell (``StateLabeler`` caches them by that too), so a table
of the cells met so far serves every later slice and shard of the same system: numpy arrays
appended to in the order cells are first met, found through a sorted copy of their codes; only
cells not in it yet are computed, in Python, from the witness of a state having them.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lts2smv.abstraction.coverarray import order_code
from lts2smv.abstraction.labels import StateLabeler

BITS = 1 << 32  # the pair bits of a cell stay below this


class PairTable:
    """The facts of the pair cells met so far: see, nonempty meet set, meet set number, order codes."""

    def __init__(self, labeler: StateLabeler):
        ev = labeler.ev
        self.labeler = labeler
        self.m = len(ev.intervals)
        if self.m * self.m >= (1 << 63) // BITS:
            raise ValueError(f"{self.m} intervals: pair cells do not fit int64 codes")
        self.most = max((len(p) for p in ev.pockets), default=0)
        self.codes = np.zeros(0, dtype=np.int64)  # cell codes, in the order first met
        self.see = np.zeros(0, dtype=bool)
        self.nonempty = np.zeros(0, dtype=bool)
        self.set_id = np.zeros(0, dtype=np.int64)  # number of the cell's meet set in ``sets``
        self.orders = np.zeros((0, self.most, self.most), dtype=np.int8)  # order codes, -1 where no meet
        self.sets: list[frozenset] = []
        self.masks = np.zeros((0, self.most, self.most), dtype=bool)  # per meet set: (x, y) in it
        self.ranks = np.zeros((0, self.most, self.most), dtype=np.int64)  # per meet set: (x, y)'s place in its iteration
        self._number: dict[frozenset, int] = {}
        self._sorted = np.zeros(0, dtype=np.int64)
        self._at = np.zeros(0, dtype=np.int64)  # _sorted[n] is codes[_at[n]]

    def cells(self, matrix: np.ndarray, k: int, slots: Sequence[tuple[int, int]], witness_of) -> np.ndarray:
        """Per row and pair slot of ``matrix``, the number of its cell in the table (new cells added)."""
        if len(matrix) and int(matrix[:, k:].max(initial=0)) >= BITS:
            raise ValueError("pair bits do not fit int64 cell codes")
        found = []
        fresh: dict[int, tuple[int, int, int, int]] = {}  # missing code -> (row, i, j, p) of one state having it
        for p, (i, j) in enumerate(slots):
            code = (matrix[:, i] * self.m + matrix[:, j]) * BITS + matrix[:, k + p]
            uniq, first, inv = np.unique(code, return_index=True, return_inverse=True)
            hit = self._find(uniq)
            for c, row in zip(uniq[hit < 0].tolist(), first[hit < 0].tolist()):
                fresh.setdefault(c, (row, i, j, p))
            found.append((uniq, inv.reshape(-1)))
        if fresh:
            self._add(matrix, k, fresh, witness_of)
        out = np.zeros((len(matrix), len(slots)), dtype=np.int64)
        for p, (uniq, inv) in enumerate(found):
            out[:, p] = self._find(uniq)[inv]
        return out

    def _find(self, uniq: np.ndarray) -> np.ndarray:
        """Table numbers of the codes ``uniq``, -1 for those not in it."""
        if not len(self._sorted):
            return np.full(len(uniq), -1, dtype=np.int64)
        pos = np.minimum(np.searchsorted(self._sorted, uniq), len(self._sorted) - 1)
        return np.where(self._sorted[pos] == uniq, self._at[pos], -1)

    def _add_sets(self, sets: list[frozenset]) -> None:
        mask = np.zeros((len(sets), self.most, self.most), dtype=bool)
        rank = np.full((len(sets), self.most, self.most), -1, dtype=np.int64)
        for s, meet in enumerate(sets):
            for n, (x, y) in enumerate(meet):
                mask[s, x, y], rank[s, x, y] = True, n
        self.sets.extend(sets)
        self.masks = np.concatenate([self.masks, mask])
        self.ranks = np.concatenate([self.ranks, rank])

    def _add(self, matrix: np.ndarray, k: int, fresh: dict, witness_of) -> None:
        labeler = self.labeler
        codes = sorted(fresh)
        see = np.zeros(len(codes), dtype=bool)
        nonempty = np.zeros(len(codes), dtype=bool)
        set_id = np.zeros(len(codes), dtype=np.int64)
        orders = np.full((len(codes), self.most, self.most), -1, dtype=np.int8)
        new_sets: list[frozenset] = []
        for c, code in enumerate(codes):
            row, i, j, p = fresh[code]
            w = witness_of(row)
            a, b, bits = int(matrix[row, i]), int(matrix[row, j]), int(matrix[row, k + p])
            see[c], meet = labeler._pair(a, b, bits, w[i], w[j])
            nonempty[c] = bool(meet)
            set_id[c] = self._number.setdefault(meet, len(self._number))
            if set_id[c] == len(self.sets) + len(new_sets):
                new_sets.append(meet)
            arcs_a, arcs_b = labeler._arcs(a, w[i]), labeler._arcs(b, w[j])
            for x, y in meet:
                orders[c, x, y] = order_code(arcs_a[x], arcs_b[y])
        self._add_sets(new_sets)
        self.codes = np.concatenate([self.codes, np.array(codes, dtype=np.int64)])
        self.see = np.concatenate([self.see, see])
        self.nonempty = np.concatenate([self.nonempty, nonempty])
        self.set_id = np.concatenate([self.set_id, set_id])
        self.orders = np.concatenate([self.orders, orders])
        self._at = np.argsort(self.codes, kind="stable")
        self._sorted = self.codes[self._at]
