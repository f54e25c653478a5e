"""Pair-cell facts kept across label calls: each distinct cell (a, b, bits) computed once per process.

Whether robot i sees robot j, which of their pockets meet and the ``order_code`` of each meeting
pocket pair depend only on the pair cell (``StateLabeler`` caches them by that too), so a table
of the cells met so far serves every later slice and shard of the same system: numpy arrays
indexed by the cells' numbers in the order first met (``CodeIndex``); only
cells not in it yet are computed, from the witness of a state having them (``pair_facts``).
"""
from __future__ import annotations

from itertools import chain
from typing import Sequence

import numpy as np

from lts2smv.abstraction.codeindex import CodeIndex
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
        self.index = CodeIndex()  # the cells' codes, numbered in the order first met
        self.see = np.zeros(0, dtype=bool)
        self.nonempty = np.zeros(0, dtype=bool)
        self.set_id = np.zeros(0, dtype=np.int64)  # number of the cell's meet set in ``sets``
        self.orders = np.zeros((0, self.most, self.most), dtype=np.int8)  # order codes, -1 where no meet
        self.sets: list[frozenset] = []
        self.masks = np.zeros((0, self.most, self.most), dtype=bool)  # per meet set: (x, y) in it
        self.ranks = np.zeros((0, self.most, self.most), dtype=np.int64)  # per meet set: (x, y)'s place in its iteration
        self._number: dict[frozenset, int] = {}

    def cells(self, matrix: np.ndarray, k: int, slots: Sequence[tuple[int, int]], witness_of) -> np.ndarray:
        """Per row and pair slot of ``matrix``, the number of its cell in the table (new cells added)."""
        if len(matrix) and int(matrix[:, k:].max(initial=0)) >= BITS:
            raise ValueError("pair bits do not fit int64 cell codes")
        found = []
        fresh: dict[int, tuple[int, int, int, int]] = {}  # missing code -> (row, i, j, p) of one state having it
        for p, (i, j) in enumerate(slots):
            code = (matrix[:, i] * self.m + matrix[:, j]) * BITS + matrix[:, k + p]
            uniq, first, inv = np.unique(code, return_index=True, return_inverse=True)
            hit = self.index.find(uniq)
            for c, row in zip(uniq[hit < 0].tolist(), first[hit < 0].tolist()):
                fresh.setdefault(c, (row, i, j, p))
            found.append((uniq, inv.reshape(-1)))
        if fresh:
            self._add(matrix, k, fresh, witness_of)
        out = np.zeros((len(matrix), len(slots)), dtype=np.int64)
        for p, (uniq, inv) in enumerate(found):
            out[:, p] = self.index.find(uniq)[inv]
        return out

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
        codes = sorted(fresh)
        points = []
        for code in codes:
            row, i, j, p = fresh[code]
            w = witness_of(row)
            points.append((int(matrix[row, i]), w[i], int(matrix[row, j]), w[j]))
        see, meets, orders = pair_facts(self.labeler, points, self.most)
        packed = np.packbits(meets.reshape(len(codes), -1), axis=1)
        kinds, first, inv = np.unique(packed, axis=0, return_index=True, return_inverse=True)
        number, new_sets = [], []
        for f in first.tolist():  # as ``StateLabeler._pair`` makes it: pairs in lexicographic order
            meet = frozenset(map(tuple, np.argwhere(meets[f]).tolist()))
            number.append(self._number.setdefault(meet, len(self._number)))
            if number[-1] == len(self.sets) + len(new_sets):
                new_sets.append(meet)
        self._add_sets(new_sets)
        self.index.add(np.array(codes, dtype=np.int64))
        self.see = np.concatenate([self.see, see])
        self.nonempty = np.concatenate([self.nonempty, meets.reshape(len(codes), -1).any(axis=1)])
        self.set_id = np.concatenate([self.set_id, np.array(number, dtype=np.int64)[inv.reshape(-1)]])
        self.orders = np.concatenate([self.orders, orders])


def pair_facts(labeler: StateLabeler, points: Sequence[tuple], most: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``StateLabeler._pair`` and ``order_code`` of many pairs (a, t, b, s) of robots at once:
    (i sees j, meets[x, y], order code of meeting pockets x, y or -1), one row per pair.

    Every fact compares boundary coordinates (arc ends, j's place), so each pair's coordinates
    are replaced by their exact ranks among themselves, and the comparisons made on the ranks.
    """
    n = len(points)
    ranks = np.full((n, 1 + 4 * most), -1, dtype=np.int64)  # j's place, i's arcs' ends, j's arcs' ends
    valid = np.zeros((n, 2, most), dtype=bool)
    for c, (a, t, b, s) in enumerate(points):
        arcs_a, arcs_b = labeler._arcs(a, t), labeler._arcs(b, s)
        values = [labeler.ev.intervals[b].edge + s, *chain.from_iterable(arcs_a), *chain.from_iterable(arcs_b)]
        order = sorted(range(len(values)), key=values.__getitem__)
        rank, r = [0] * len(values), 0
        for u, v in zip(order, order[1:]):
            r += values[v] != values[u]
            rank[v] = r
        split = 1 + 2 * len(arcs_a)
        ranks[c, :split] = rank[:split]
        ranks[c, 1 + 2 * most:1 + 2 * most + 2 * len(arcs_b)] = rank[split:]
        valid[c, 0, :len(arcs_a)] = True
        valid[c, 1, :len(arcs_b)] = True
    where = ranks[:, 0]
    arcs = ranks[:, 1:].reshape(n, 2, most, 2)
    p0, p1 = arcs[:, 0, :, None, 0], arcs[:, 0, :, None, 1]  # (n, most, 1): robot i's pocket x
    q0, q1 = arcs[:, 1, None, :, 0], arcs[:, 1, None, :, 1]  # (n, 1, most): robot j's pocket y
    see = ~(_inside(where[:, None], arcs[:, 0, :, 0], arcs[:, 0, :, 1]) & valid[:, 0]).any(axis=1)
    meets = ((p0 == q0) | _inside(p0, q0, q1) | _inside(q0, p0, p1)) & valid[:, 0, :, None] & valid[:, 1, None, :]
    code = np.zeros(meets.shape, dtype=np.int64)
    for u in (p0, p1):
        for v in (q0, q1):
            code = 3 * code + np.sign(u - v) + 1
    return see, meets, np.where(meets, code, -1).astype(np.int8)


def _inside(x: np.ndarray, s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """``labels._inside`` on ranks: x strictly inside the arc from s clockwise to e."""
    return np.where(s < e, (s < x) & (x < e), (x > s) | (x < e))
