"""Sequence and witness texts of many states at once: rows of piece ids into small tables of text.

A state's sequence text (``StateText.sequence_json``) is fixed by its robots' intervals except
in the gaps of F that movers of several robots share; there it is fixed by the pair bits that
compare movers in that gap (``StateText._mask``). So per distinct interval tuple the text is a
template, constant pieces with holes at the shared gaps, and per distinct (gap, robots there,
their intervals, masked bits) a hole text: both are made once by ``StateText`` itself and each
state is a row of piece ids. A witness text is one formatted point per robot, made once per
distinct (interval, parameter). The texts are then joined with bytes operations, many states at
a time, and their total length is known before any is made.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lts2smv.abstraction.statetext import StateText


class PieceRows:
    """Texts as rows of ids into ``pieces`` (one row per state, joined in order, b"" pieces fill)."""

    def __init__(self, pieces: list[str], ids: np.ndarray):
        self.pieces = np.empty(len(pieces), dtype=object)
        self.pieces[:] = [p.encode("ascii") for p in pieces]
        self.ids = ids
        self._lengths = np.array([len(p) for p in self.pieces], dtype=np.int64)

    def __len__(self) -> int:
        return len(self.ids)

    def text(self, i: int) -> str:
        return b"".join(self.pieces[self.ids[i]].tolist()).decode("ascii")

    def texts(self, lo: int, hi: int) -> list[str]:
        rows = self.pieces[self.ids[lo:hi]].tolist()
        return [b"".join(r).decode("ascii") for r in rows]

    def joined(self, lo: int, hi: int) -> bytes:
        """``",".join(texts(lo, hi))`` as bytes."""
        if hi <= lo:
            return b""
        parts = np.empty((hi - lo, self.ids.shape[1] + 1), dtype=object)
        parts[:, :-1] = self.pieces[self.ids[lo:hi]]
        parts[:, -1] = b","
        flat = parts.ravel().tolist()
        flat.pop()
        return b"".join(flat)

    def total_length(self) -> int:
        """Length of ``joined(0, len(self))``."""
        n = len(self.ids)
        return int(self._lengths[self.ids].sum()) + max(0, n - 1)


def _template(text: StateText, intervals: Sequence[int]) -> list:
    """``sequence_json``'s parts for these intervals: strings, and (gap, robots) where robots share a gap."""
    occupied: dict[int, list[int]] = {}
    alone: dict[int, str] = {}
    for r in range(text.k):
        for g, piece in text._gaps(r, intervals[r]):
            if g in occupied:
                occupied[g].append(r)
            else:
                occupied[g] = [r]
                alone[g] = piece
    parts: list = []
    last = 0
    for g in sorted(occupied):
        parts.append(text._run(last, g + 1))
        present = occupied[g]
        parts.append(alone[g] if len(present) == 1 else (g, tuple(present)))
        last = g + 1
    if last < len(text.fixed_tokens):
        parts.append(text._run(last, len(text.fixed_tokens)))
    return parts


def _split(parts: list) -> tuple[list[str], list[tuple[int, tuple[int, ...]]]]:
    """Constant pieces around the holes of ``"[" + ",".join(parts) + "]"`` (one more than holes)."""
    consts, holes = [], []
    current = "["
    for n, part in enumerate(parts):
        if n:
            current += ","
        if isinstance(part, str):
            current += part
        else:
            consts.append(current)
            holes.append(part)
            current = ""
    consts.append(current + "]")
    return consts, holes


def sequence_rows(text: StateText, matrix: np.ndarray) -> PieceRows:
    """The sequence texts of the keys in ``matrix`` (one row per state), as ``text.sequence_json`` gives."""
    k, n = text.k, len(matrix)
    if not n:
        return PieceRows([""], np.zeros((0, 1), np.int32))
    ivs = matrix[:, :k]
    m = int(ivs.max()) + 1
    tcode = np.zeros(n, np.int64)
    for r in range(k):
        tcode = tcode * m + ivs[:, r]
    uniq, first, tinv = np.unique(tcode, return_index=True, return_inverse=True)
    tinv = tinv.reshape(-1)
    piece_id: dict[str, int] = {"": 0}
    pieces = [""]

    def pid(s: str) -> int:
        hit = piece_id.get(s)
        if hit is None:
            hit = piece_id[s] = len(pieces)
            pieces.append(s)
        return hit

    templates = []
    for row in first.tolist():
        intervals = tuple(int(x) for x in matrix[row, :k])
        templates.append(_split(_template(text, intervals)))
    holes = max(len(h) for _, h in templates)
    pairs = len(text.slot_index)
    const_ids = np.zeros((len(uniq), holes + 1), np.int32)
    hole_desc = np.full((len(uniq), max(holes, 1)), -1, np.int64)
    hole_mask = np.zeros((len(uniq), max(holes, 1), max(pairs, 1)), np.int64)
    descs: dict[tuple, int] = {}
    desc_list = []
    for u, (consts, hs) in enumerate(templates):
        row = first[u]
        for h, c in enumerate(consts[:-1]):
            const_ids[u, h] = pid(c)
        const_ids[u, holes] = pid(consts[-1])
        for h, (g, present) in enumerate(hs):
            d = (g, present, tuple(int(matrix[row, r]) for r in present))
            hole_desc[u, h] = descs.setdefault(d, len(descs))
            if hole_desc[u, h] == len(desc_list):
                desc_list.append(d)
            for x, i in enumerate(present):
                for j in present[x + 1:]:
                    hole_mask[u, h, text.slot_index[(i, j)]] = text._mask(int(matrix[row, i]), int(matrix[row, j]), g)
    ids = np.zeros((n, 2 * holes + 1), np.int32)
    for h in range(holes):
        ids[:, 2 * h] = const_ids[tinv, h]
    ids[:, 2 * holes] = const_ids[tinv, holes]
    bits = matrix[:, k:]
    for h in range(holes):
        desc = hole_desc[tinv, h]
        rows = np.flatnonzero(desc >= 0)
        if not len(rows):
            continue
        masked = bits[rows] & hole_mask[tinv[rows], h]
        table = np.concatenate([desc[rows, None], masked], axis=1)
        _, rep, inv = np.unique(table, axis=0, return_index=True, return_inverse=True)
        inv = inv.reshape(-1)
        texts = np.empty(len(rep), np.int32)
        for v, r in enumerate(rep.tolist()):
            g, present, _ = desc_list[int(desc[rows[r]])]
            key = tuple(int(x) for x in matrix[rows[r]])
            texts[v] = pid(text.merged_text(key, g, present))
        ids[rows, 2 * h + 1] = texts[inv]
    return PieceRows(pieces, ids)


def witness_rows(text: StateText, intervals: np.ndarray, witnesses: Sequence[Sequence]) -> PieceRows:
    """The witness texts (``text.witness_json``) of states with these intervals and parameters."""
    n, k = intervals.shape
    if not n:
        return PieceRows([""], np.zeros((0, 1), np.int32))
    pieces = ["[", ",", "]"]
    ids = np.empty((n, 2 * k + 1), np.int32)
    ids[:, 0] = 0
    ids[:, 2:2 * k:2] = 1
    ids[:, 2 * k] = 2
    point_id: dict = {}
    for r in range(k):
        column = list(zip(intervals[:, r].tolist(), (w[r] for w in witnesses)))
        for p in dict.fromkeys(column):
            if p not in point_id:
                point_id[p] = len(pieces)
                pieces.append(text.point(*p)[1])
        ids[:, 2 * r + 1] = np.fromiter(map(point_id.__getitem__, column), dtype=np.int32, count=n)
    return PieceRows(pieces, ids)
