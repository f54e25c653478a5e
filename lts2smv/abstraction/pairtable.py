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
# times n: coordinates lie in [0, n], so each float is off by at most n 2^-52 (even truncated) and
# a difference of two adds a relative 2^-53; a float difference beyond n 2^-48 has the exact sign
MARGIN = 2.0 ** -48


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
        matrix = np.asarray(matrix, dtype=np.int64)  # the codes below overflow compact keys (the sharded merge's)
        if len(matrix) and int(matrix[:, k:].max(initial=0)) >= BITS:
            raise ValueError("pair bits do not fit int64 cell codes")
        found, fresh = [], []  # fresh: (codes not in the table, a row having each, robots i, j)
        for p, (i, j) in enumerate(slots):
            code = (matrix[:, i] * self.m + matrix[:, j]) * BITS + matrix[:, k + p]
            uniq, first, inv = np.unique(code, return_index=True, return_inverse=True)
            miss = self.index.find(uniq) < 0
            fresh.append((uniq[miss], first[miss], np.full(miss.sum(), i), np.full(miss.sum(), j)))
            found.append((uniq, inv.reshape(-1)))
        codes, rows, robot_i, robot_j = (np.concatenate(c) for c in zip(*fresh))
        if len(codes):
            codes, first = np.unique(codes, return_index=True)
            self._add(matrix, codes, rows[first], robot_i[first], robot_j[first], witness_of)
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

    def _add(self, matrix: np.ndarray, codes: np.ndarray, rows: np.ndarray, robot_i: np.ndarray, robot_j: np.ndarray,
             witness_of) -> None:
        """Add the cells ``codes`` (distinct, none in the table), computed at the given rows' robots i, j."""
        witness = [witness_of(r) for r in rows.tolist()]
        points = list(zip(matrix[rows, robot_i].tolist(), [w[i] for w, i in zip(witness, robot_i.tolist())],
                          matrix[rows, robot_j].tolist(), [w[j] for w, j in zip(witness, robot_j.tolist())]))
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
        self.index.add(codes)
        self.see = np.concatenate([self.see, see])
        self.nonempty = np.concatenate([self.nonempty, meets.reshape(len(codes), -1).any(axis=1)])
        self.set_id = np.concatenate([self.set_id, np.array(number, dtype=np.int64)[inv.reshape(-1)]])
        self.orders = np.concatenate([self.orders, orders])


def pair_facts(labeler: StateLabeler, points: Sequence[tuple], most: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``StateLabeler._pair`` and ``order_code`` of many pairs (a, t, b, s) of robots at once:
    (i sees j, meets[x, y], order code of meeting pockets x, y or -1), one row per pair.

    Every fact is a pattern of signs of differences of boundary coordinates (arc ends, j's
    place). Across the two robots the signs come from floats, certified where both values are
    floats exactly or differ by more than their rounding; a pair with any uncertified sign is
    redone on the exact ranks of its coordinates among themselves.
    """
    entries: dict = {}  # (interval, parameter) -> its row in the arrays below
    of_a = np.array([entries.setdefault((a, t), len(entries)) for a, t, _, _ in points], dtype=np.int64)
    of_b = np.array([entries.setdefault((b, s), len(entries)) for _, _, b, s in points], dtype=np.int64)
    ends = np.zeros((len(entries), most, 2))
    exact = np.ones((len(entries), most, 2), dtype=bool)
    place = np.zeros((len(entries), 1))
    exact_place = np.ones((len(entries), 1), dtype=bool)
    turn = np.zeros((len(entries), most), dtype=np.int64)  # sign of an arc's start minus its end
    valid = np.zeros((len(entries), most), dtype=bool)
    for e, (a, t) in enumerate(entries):
        x = labeler.ev.intervals[a].edge + t
        place[e, 0] = fx = float(x)
        exact_place[e, 0] = fx == x
        for y, (u, v) in enumerate(labeler._arcs(a, t)):
            fu, fv = float(u), float(v)
            ends[e, y] = fu, fv
            exact[e, y] = fu == u, fv == v
            turn[e, y] = (u > v) - (u < v)
            valid[e, y] = True
    margin = labeler.ev.n * MARGIN
    see, meets, codes, ok = _facts(ends[of_a], exact[of_a], ends[of_b], exact[of_b], place[of_b], exact_place[of_b],
                                   turn[of_a], turn[of_b], valid[of_a], valid[of_b], margin)
    bad = np.flatnonzero(~ok)
    if len(bad):
        ranks = np.array([_ranks(labeler, points[c], most) for c in bad.tolist()], dtype=np.float64)
        sure = np.ones((len(bad), most, 2), dtype=bool)
        see[bad], meets[bad], codes[bad], _ = _facts(
            ranks[:, 1:1 + 2 * most].reshape(-1, most, 2), sure, ranks[:, 1 + 2 * most:].reshape(-1, most, 2), sure,
            ranks[:, :1], sure[:, 0, :1], turn[of_a[bad]], turn[of_b[bad]], valid[of_a[bad]], valid[of_b[bad]], 0.0)
    return see, meets, codes


def _facts(p, p_exact, q, q_exact, w, w_exact, p_turn, q_turn, p_valid, q_valid, margin):
    """(see, meets, codes, every sign certified) from robot i's arc ends p, j's q and j's place w."""
    def sign(u, u_exact, v, v_exact):
        d = u - v
        return np.sign(d).astype(np.int64), (u_exact & v_exact) | (np.abs(d) > margin)

    sides, sides_ok = sign(w, w_exact, p.reshape(len(p), -1), p_exact.reshape(len(p), -1))  # (n, 2 most)
    sides = sides.reshape(p.shape)
    see = ~(_inside(sides[..., 0], sides[..., 1], p_turn) & p_valid).any(axis=1)
    s = [[sign(p[:, :, None, u], p_exact[:, :, None, u], q[:, None, :, v], q_exact[:, None, :, v]) for v in (0, 1)] for u in (0, 1)]
    (s00, ok00), (s01, ok01) = s[0]
    (s10, ok10), (s11, ok11) = s[1]
    meets = ((s00 == 0) | _inside(s00, s01, q_turn[:, None, :]) | _inside(-s00, -s10, p_turn[:, :, None]))
    pairs = p_valid[:, :, None] & q_valid[:, None, :]
    meets &= pairs
    code = 27 * (s00 + 1) + 9 * (s01 + 1) + 3 * (s10 + 1) + (s11 + 1)
    sure = ((ok00 & ok01 & ok10 & ok11) | ~pairs).all(axis=(1, 2))
    sure &= (sides_ok.reshape(p.shape).all(axis=2) | ~p_valid).all(axis=1)
    return see, meets, np.where(meets, code, -1).astype(np.int8), sure


def _inside(to_start: np.ndarray, to_end: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """``labels._inside`` from signs: x strictly inside the arc from s clockwise to e, given the
    signs of x - s, x - e and s - e."""
    return np.where(turn < 0, (to_start > 0) & (to_end < 0), (to_start > 0) | (to_end < 0))


def _ranks(labeler: StateLabeler, point: tuple, most: int) -> list[int]:
    """Exact ranks of j's place, i's arc ends and j's arc ends (-1 padded) among themselves."""
    a, t, b, s = point
    arcs_a, arcs_b = labeler._arcs(a, t), labeler._arcs(b, s)
    values = [labeler.ev.intervals[b].edge + s, *chain.from_iterable(arcs_a), *chain.from_iterable(arcs_b)]
    order = sorted(range(len(values)), key=values.__getitem__)
    rank, r = [0] * len(values), 0
    for u, v in zip(order, order[1:]):
        r += values[v] != values[u]
        rank[v] = r
    split = 1 + 2 * len(arcs_a)
    out = [-1] * (1 + 4 * most)
    out[:split] = rank[:split]
    out[1 + 2 * most:1 + 2 * most + 2 * len(arcs_b)] = rank[split:]
    return out
