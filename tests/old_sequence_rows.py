"""The sequence id rows as ``textarray`` made them up to 85a86d3 (per chunk ``np.unique`` over rows,
a dict per distinct shared gap), kept as the reference for the piece table's order and the ids.

The faster ``textarray.sequence_rows`` must give the same table in the same order, so files stay
byte-identical; the tests compare the two on systems where robots share gaps.
"""
from __future__ import annotations

import numpy as np

from lts2smv.abstraction.statetext import StateText
from lts2smv.lts_npz import PieceRows


class _Pieces:
    """A table of distinct text pieces; piece 0 is the empty text."""

    def __init__(self):
        self.ids: dict[str, int] = {"": 0}
        self.texts = [""]

    def id(self, s: str) -> int:
        hit = self.ids.get(s)
        if hit is None:
            hit = self.ids[s] = len(self.texts)
            self.texts.append(s)
        return hit


class _SequenceTables:
    """Piece ids of everything a sequence text is made of, gap g stored as g + 1 (so -1 fits)."""

    def __init__(self, text: StateText, k: int):
        self.text, self.k = text, k
        self.table = table = _Pieces()
        F = len(text.fixed_tokens)
        m = len(text.ev.intervals)
        self.m = m
        width = max(1, max((len(o) for o in text._own), default=0))
        self.none = none = F + 2  # no gap: sorts last
        self.gap_g = np.full((k, m, width), none, np.int64)
        self.gap_p = np.zeros((k, m, width), np.int64)
        for r in range(k):
            for a in range(m):
                for x, (g, piece) in enumerate(text._gaps(r, a)):
                    self.gap_g[r, a, x] = g + 1
                    self.gap_p[r, a, x] = table.id("," + piece)
        self.first_run = np.array([table.id("[" + text._run(0, g)) for g in range(none + 1)], np.int64)
        self.mid_run = np.zeros((none + 1, none + 1), np.int64)
        for p in range(F + 1):
            for g in range(p + 1, F + 1):
                self.mid_run[p, g] = table.id("," + text._run(p, g))
        self.close = np.array([table.id(("," + text._run(g, F) if g < F else "") + "]") for g in range(none + 1)], np.int64)
        self.empty = table.id("[" + (text._run(0, F) if F else "") + "]")
        self.masks: dict[tuple[int, int, int], int] = {}
        self.merged: dict[tuple, int] = {}

    def ids(self, keys: np.ndarray) -> np.ndarray:
        """Piece ids of the sequence texts of ``keys``: (run, gap) per gap entry, then the closing piece."""
        k, s = self.k, len(keys)
        width = self.gap_g.shape[2]
        G = np.concatenate([self.gap_g[r, keys[:, r]] for r in range(k)], axis=1)
        P = np.concatenate([self.gap_p[r, keys[:, r]] for r in range(k)], axis=1)
        R = np.broadcast_to(np.repeat(np.arange(k), width), G.shape)
        code = np.sort(((G * k + R) << 32) | P, axis=1)  # (gap, robot) order; piece ids < 2**32
        G, R, P = code >> 32, (code >> 32) % k, code & 0xFFFFFFFF
        G //= k
        valid = G < self.none
        dup = np.zeros_like(valid)
        dup[:, 1:] = valid[:, 1:] & (G[:, 1:] == G[:, :-1])
        start = valid & ~dup
        run = np.zeros_like(G)
        run[:, 0] = np.where(start[:, 0], self.first_run[G[:, 0]], 0)
        run[:, 1:] = np.where(start[:, 1:], self.mid_run[G[:, :-1], G[:, 1:]], 0)
        gap = np.where(start, P, 0)
        shared = start.copy()
        shared[:, :-1] &= dup[:, 1:]
        shared[:, -1] = False
        if shared.any():
            gap[shared] = self._merged_ids(keys, G, R, dup, shared)
        last = np.where(valid, G, 0).max(axis=1)
        closing = np.where(valid.any(axis=1), self.close[last], self.empty)
        out = np.empty((s, 2 * G.shape[1] + 1), np.int64)
        out[:, 0:-1:2] = run
        out[:, 1:-1:2] = gap
        out[:, -1] = closing
        return out

    def _mask(self, a: int, b: int, g: int) -> int:
        hit = self.masks.get((a, b, g))
        if hit is None:
            hit = self.masks[(a, b, g)] = self.text._mask(a, b, g)
        return hit

    def _merged_ids(self, keys, G, R, dup, shared) -> np.ndarray:
        """Piece ids of the gaps several robots share (entries ``shared`` of the sorted gap rows)."""
        k, text = self.k, self.text
        rows, cols = np.nonzero(shared)
        present = np.left_shift(1, R[rows, cols])
        chain = np.ones(len(rows), dtype=bool)
        for d in range(1, k):
            c = np.minimum(cols + d, G.shape[1] - 1)
            chain &= (cols + d < G.shape[1]) & dup[rows, c]
            present = present | np.where(chain, np.left_shift(1, R[rows, c]), 0)
        g = G[rows, cols] - 1
        inside = [((present >> r) & 1).astype(bool) for r in range(k)]
        columns = [g, present] + [np.where(inside[r], keys[rows, r], -1) for r in range(k)]
        for (i, j), p in text.slot_index.items():
            both = np.flatnonzero(inside[i] & inside[j])
            mask = np.zeros(len(rows), np.int64)
            if len(both):
                trip = np.stack([keys[rows[both], i], keys[rows[both], j], g[both]], axis=1)
                need, inv = np.unique(trip, axis=0, return_inverse=True)
                found = np.array([self._mask(a, b, gg) for a, b, gg in need.tolist()], np.int64)
                mask[both] = found[inv.reshape(-1)]
            columns.append(keys[rows, k + p] & mask)
        holes = np.stack(columns, axis=1)
        distinct, rep, inv = _unique_rows(holes)
        ids = np.empty(len(distinct), np.int64)
        for v, (row, r) in enumerate(zip(distinct.tolist(), rep.tolist())):
            cell = tuple(row)
            hit = self.merged.get(cell)
            if hit is None:
                who = tuple(x for x in range(k) if (row[1] >> x) & 1)
                key = tuple(int(x) for x in keys[rows[r]])
                hit = self.merged[cell] = self.table.id("," + text.merged_text(key, row[0], who))
            ids[v] = hit
        return ids[inv.reshape(-1)]


def _unique_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``np.unique(rows, axis=0, return_index=True, return_inverse=True)``, via one int64 code when the columns fit."""
    low = rows.min(axis=0) if len(rows) else np.zeros(rows.shape[1], np.int64)
    span = (rows.max(axis=0) - low + 1) if len(rows) else np.ones(rows.shape[1], np.int64)
    bits = [max(1, int(x - 1).bit_length()) for x in span.tolist()]
    if sum(bits) > 62:
        distinct, rep, inv = np.unique(rows, axis=0, return_index=True, return_inverse=True)
        return distinct, rep, inv.reshape(-1)
    code = np.zeros(len(rows), np.int64)
    for c, b in enumerate(bits):
        code = (code << b) | (rows[:, c] - low[c])
    _, rep, inv = np.unique(code, return_index=True, return_inverse=True)
    return rows[rep], rep, inv.reshape(-1)


def sequence_rows(text: StateText, matrix, chunk: int = 100_000, spill=None) -> PieceRows:
    """The sequence texts of the keys in ``matrix`` (one row per state, sliced by rows), as
    ``text.sequence_json`` gives; with ``spill`` (a binary temporary file) the ids are written
    there block by block and memory-mapped, not held."""
    n = len(matrix)
    tables = _SequenceTables(text, text.k)
    flats, counts = [], []
    for lo in range(0, n, chunk):
        ids = tables.ids(np.asarray(matrix[lo:lo + chunk]))
        keep = ids != 0
        flat = ids[keep].astype(np.int32)
        if spill is None:
            flats.append(flat)
        else:
            spill.write(flat.tobytes())
        counts.append(keep.sum(axis=1))
    offsets = np.zeros(n + 1, np.int64)
    if n:
        np.cumsum(np.concatenate(counts), out=offsets[1:])
    if spill is not None and offsets[-1]:
        spill.flush()
        flat = np.memmap(spill, dtype=np.int32, mode="r", shape=(int(offsets[-1]),))
    else:
        flat = np.concatenate(flats) if flats else np.zeros(0, np.int32)
    return PieceRows(tables.table.texts, flat, offsets)
