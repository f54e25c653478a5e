"""Sequence and witness texts of many states at once: runs of piece ids into small tables of text.

``StateText.sequence_json`` joins, with commas inside brackets, the fixed tokens up to each gap
of F holding movers, that gap's movers, and so on to the last fixed tokens. A robot's gaps and
its movers' text in each are fixed by its interval, so per state the occupied gaps are its
robots' gaps sorted (numpy, a few columns per state); only a gap that several robots share needs
their pair bits: its cell (gap, robots, their intervals, the bits comparing movers in that gap) is
a code looked up among those met so far (``codetable``), and a new cell's text is made by
``gapmerge`` (as ``StateText.merged_text`` gives it). A witness text is one formatted point
per robot, made once per distinct (interval, parameter). Every text is then a run of ids into a
table of distinct pieces, joined with bytes operations many states at a time, and the total
length is known before any text is made.
"""
from __future__ import annotations

from itertools import chain
from typing import Sequence

import numpy as np
from gmpy2 import mpq

from lts2smv.abstraction.codeindex import Seen
from lts2smv.abstraction.codetable import Packing
from lts2smv.abstraction.gapmerge import GapMerge
from lts2smv.abstraction.statetext import StateText
from lts2smv.lts_npz import PieceRows, PointRows, canonical_points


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


BLOCK = 25_000  # states whose (states x gap entries) arrays stay in the caches


class _SequenceTables:
    """Piece ids of everything a sequence text is made of, gap g stored as g + 1 (so -1 fits)."""

    def __init__(self, text: StateText, k: int):
        self.text, self.k = text, k
        self.table = table = _Pieces()
        F = len(text.fixed_tokens)
        m = len(text.ev.intervals)
        self.m, self.F = m, F
        width = max(1, max((len(o) for o in text._own), default=0))
        self.none = none = F + 2  # no gap: sorts last
        rb = max(1, (k - 1).bit_length())
        rows = [[((g + 1) << rb | r, table.id("," + piece)) for g, piece in text._gaps(r, a)] for r in range(k) for a in range(m)]
        self.piece_bits = pb = max(1, max((p for row in rows for _, p in row), default=0).bit_length())
        self.robot_mask = (1 << rb) - 1
        self.shift = rb + pb
        dtype = np.int32 if (((none << rb) | self.robot_mask) << pb) < 2**31 else np.int64
        self.entry = np.array([[(sort << pb) | piece for sort, piece in row] + [none << self.shift] * (width - len(row))
                               for row in rows], dtype)  # row r * m + a: (gap, robot, piece), by gap, missing gaps last
        first_run = [table.id("[" + text._run(0, g)) for g in range(none + 1)]
        self.run = np.zeros((none + 1, none + 1), np.int32)  # [previous gap or 0 for none, gap]
        for p in range(F + 1):
            for g in range(p + 1, F + 1):
                self.run[p, g] = table.id("," + text._run(p, g))  # p = 0 too: its pieces keep their table places
        self.run[0] = first_run
        self.close = np.array([table.id(("," + text._run(g, F) if g < F else "") + "]") for g in range(none + 1)], np.int32)
        self.empty = table.id("[" + (text._run(0, F) if F else "") + "]")
        self.masks = Seen(np.int64)
        bits = max((len(v) for v in text.ev.comparisons.values()), default=0)
        self.holes = Packing([max(1, F.bit_length()), k] + [max(1, m.bit_length())] * k + [max(1, bits)] * len(text.slot_index))
        self.merged = Seen(self.holes.dtype)
        self.gaps = GapMerge(text)

    def ids(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(flat piece ids, count per state) of the sequence texts of ``keys``: (run, gap) per
        occupied gap, then the closing piece. The gaps several robots share are numbered for the
        whole of ``keys`` at once (their first-met order), the rest is made in cache-sized blocks."""
        flats, counts, holes = [], [], []
        for lo in range(0, len(keys), BLOCK):
            flat, count, shared = self._block(keys[lo:lo + BLOCK], -1 - sum(map(len, holes)))
            flats.append(flat)
            counts.append(count)
            holes.append(shared)
        flat = np.concatenate(flats) if flats else np.zeros(0, np.int32)
        holes = np.concatenate(holes) if holes else np.zeros((0, 2), np.int64)
        if len(holes):
            codes = self.holes.codes(holes.T)
            ids = self.merged.lookup(codes, lambda where: self.gaps.piece_ids(holes[where], self.table.id))
            at = np.flatnonzero(flat < 0)
            flat[at] = ids[-1 - flat[at]]
        return flat, np.concatenate(counts) if counts else np.zeros(0, np.int64)

    def _block(self, keys: np.ndarray, mark: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``ids`` of a block, with mark, mark - 1, ... in place of the shared gaps, and those
        gaps' rows (gap, robots as bits, interval + 1 or 0 per robot, masked pair bits)."""
        k, s = self.k, len(keys)
        E = self.entry.shape[1] * k
        code = np.sort(self.entry[keys[:, :k] + np.arange(k) * self.m].reshape(s, E), axis=1)
        G = code >> self.shift
        valid = G < self.none
        start = np.empty_like(valid)
        start[:, 0] = True
        np.not_equal(G[:, 1:], G[:, :-1], out=start[:, 1:])
        start &= valid
        at = np.zeros_like(G)  # into the run table: [previous gap or 0, gap]
        np.multiply(G[:, :-1], len(self.run), out=at[:, 1:])
        at += G
        whole = np.empty((s, 2 * E + 1), np.int32)
        whole[:, 0:-1:2] = self.run.reshape(-1).take(at)
        whole[:, 1:-1:2] = code & ((1 << self.piece_bits) - 1)
        dup = valid ^ start
        rows, cols = np.nonzero(start[:, :-1] & dup[:, 1:])
        whole[rows, 2 * cols + 1] = mark - np.arange(len(rows))
        holes = self._holes(keys, code, dup, rows, cols, G[rows, cols] - 1)
        used = np.count_nonzero(valid, axis=1)
        last = G[np.arange(s), np.maximum(used - 1, 0)]
        whole[:, -1] = np.where(used > 0, self.close[last], self.empty)
        keep = np.empty((s, 2 * E + 1), bool)
        keep[:, 0:-1:2] = start
        keep[:, 1:-1:2] = start
        keep[:, -1] = True
        return whole.reshape(-1).take(np.flatnonzero(keep)), 2 * np.count_nonzero(start, axis=1) + 1, holes

    def _holes(self, keys, code, dup, rows, cols, g) -> np.ndarray:
        """The rows of the gaps several robots share (entry (rows, cols) of the sorted gap rows, gap g):
        what their text depends on (gap, robots, their intervals, the pair bits comparing movers there)."""
        k, text = self.k, self.text
        width = code.shape[1]
        if not len(rows):
            return np.zeros((0, 2 + k + len(text.slot_index)), np.int64)

        def robot(c):
            return ((code[rows, c] >> self.piece_bits) & self.robot_mask).astype(np.int64)

        present = np.left_shift(1, robot(cols))
        chain = np.ones(len(rows), dtype=bool)
        for d in range(1, k):
            c = np.minimum(cols + d, width - 1)
            chain &= (cols + d < width) & dup[rows, c]
            present = present | np.where(chain, np.left_shift(1, robot(c)), 0)
        inside = [((present >> r) & 1).astype(bool) for r in range(k)]
        interval = [keys[rows, r] for r in range(k)]
        columns = [g, present] + [np.where(inside[r], interval[r] + 1, 0) for r in range(k)]
        pairs = list(text.slot_index.items())
        both = [np.flatnonzero(inside[i] & inside[j]) for (i, j), _ in pairs]
        size = self.F + 1
        trip = np.concatenate([(interval[i][w] * self.m + interval[j][w]) * size + g[w] for ((i, j), _), w in zip(pairs, both)])
        found = self.masks.lookup(trip, lambda where: [self.text._mask(*_untrip(int(trip[x]), self.m, size)) for x in where.tolist()])
        lo = 0
        for ((i, j), p), w in zip(pairs, both):
            mask = np.zeros(len(rows), np.int64)
            mask[w] = found[lo:lo + len(w)]
            lo += len(w)
            columns.append(keys[rows, k + p] & mask)
        return np.stack(columns, axis=1)


def _untrip(code: int, m: int, size: int) -> tuple[int, int, int]:
    """(a, b, g) of the code (a * m + b) * size + g."""
    ab, g = divmod(code, size)
    return ab // m, ab % m, g


def sequence_rows(text: StateText, matrix, chunk: int = 100_000, spill=None) -> PieceRows:
    """The sequence texts of the keys in ``matrix`` (one row per state, sliced by rows), as
    ``text.sequence_json`` gives; with ``spill`` (a binary temporary file) the ids are written
    there block by block and memory-mapped, not held."""
    n = len(matrix)
    tables = _SequenceTables(text, text.k)
    flats, counts = [], []
    for lo in range(0, n, chunk):
        flat, count = tables.ids(np.asarray(matrix[lo:lo + chunk], np.int64))  # keys may come narrow (uint8)
        if spill is None:
            flats.append(flat)
        else:
            spill.write(memoryview(flat).cast("B"))
        counts.append(count)
    offsets = np.zeros(n + 1, np.int64)
    if n:
        np.cumsum(np.concatenate(counts), out=offsets[1:])
    if spill is not None and offsets[-1]:
        spill.flush()
        flat = np.memmap(spill, dtype=np.int32, mode="r", shape=(int(offsets[-1]),))
    else:
        flat = np.concatenate(flats) if flats else np.zeros(0, np.int32)
    return PieceRows(tables.table.texts, flat, offsets)


def _point_text(text: StateText):
    """point(a, t): ``text.point(a, t)[1]``, the robot's point at t of interval a as JSON, in gmpy2.

    gmpy2 rationals are exact and print reduced as ``n/d`` or ``n``, as ``format_number`` does.
    """
    ev = text.ev
    ends = []
    for iv in ev.intervals:
        a, b = ev.vertices[iv.edge], ev.vertices[(iv.edge + 1) % ev.n]
        ends.append((mpq(a.x), mpq(a.y), mpq(b.x - a.x), mpq(b.y - a.y)))

    def point(a: int, t) -> str:
        x0, y0, dx, dy = ends[a]
        t = mpq(t)
        return f'["{x0 + dx * t}","{y0 + dy * t}"]'

    return point


def witness_rows(text: StateText, intervals: np.ndarray, witnesses: Sequence[Sequence]) -> PointRows:
    """The witness points (``text.witness_json``) of states with these intervals and parameters.

    Parameters are numbered once per distinct value (one dict lookup each, all in C), the points
    formatted once per distinct (interval, parameter number) and numbered by first appearance.
    """
    n, k = intervals.shape
    flat = list(chain.from_iterable(witnesses))
    if len(flat) != n * k:
        raise ValueError(f"{len(flat)} witness parameters for {n} states of {k} robots")
    values = list(dict.fromkeys(flat))
    number = dict(zip(values, range(len(values))))
    numbers = np.fromiter(map(number.__getitem__, flat), dtype=np.int64, count=n * k).reshape(n, k)
    return witness_points(text, intervals, numbers, values)


def witness_points(text: StateText, intervals, numbers, values: list, out: np.ndarray | None = None) -> PointRows:
    """The points of robots in ``intervals`` at parameters ``values[numbers]`` (both n x k, sliced by
    rows); the ids go to ``out`` if given."""
    base = max(1, len(values))
    point = _point_text(text)
    return canonical_points(_Codes(intervals, numbers, base), lambda c: point(c // base, values[c % base]), out)


class _Codes:
    """interval * base + parameter number, a block of rows at a time."""

    def __init__(self, intervals, numbers, base: int):
        self.intervals, self.numbers, self.base = intervals, numbers, base

    def __len__(self) -> int:
        return len(self.intervals)

    def __getitem__(self, rows: slice) -> np.ndarray:
        return np.asarray(self.numbers[rows], np.int64) + np.asarray(self.intervals[rows], np.int64) * self.base
