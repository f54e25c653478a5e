"""State keys as integer arrays: packing into few words, lookup by sorted codes, role permutation.

A key is each robot's interval, then one bit mask per robot pair. As rows of an int64 matrix
they are packed into as few 64-bit words as their value ranges allow, so that a whole key
array is deduplicated, sorted or looked up with numpy instead of one tuple per state.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.space import pair_slots


def key_matrix(keys: Sequence[Sequence[int]], width: int) -> np.ndarray:
    """The keys as an (n, width) int64 matrix."""
    if not len(keys):
        return np.zeros((0, width), np.int64)
    return np.array(keys, dtype=np.int64).reshape(len(keys), width)


def _layout(widths: Sequence[int]) -> list[list[tuple[int, int]]]:
    """Columns per word: (column, shift) with at most 63 bits in a word, columns in order."""
    words: list[list[tuple[int, int]]] = [[]]
    used = 0
    for col, w in enumerate(widths):
        if used + w > 63:
            words.append([])
            used = 0
        words[-1].append((col, used))
        used += w
    return words


class KeyCodes:
    """One integer code (or a few words viewed as one opaque row) per key, for equality and lookup.

    All interval columns get one width and all pair-bit columns another, so keys with their
    robots permuted fit the same layout.
    """

    def __init__(self, matrix: np.ndarray, k: int):
        def width(cols: np.ndarray) -> int:
            return max(1, int(cols.max()).bit_length()) if cols.size else 1

        widths = [width(matrix[:, :k])] * k + [width(matrix[:, k:])] * (matrix.shape[1] - k)
        self.widths = widths
        self.layout = _layout(widths)

    def codes(self, matrix: np.ndarray) -> np.ndarray:
        """Codes of rows (values must fit the widths of the matrix this was made from)."""
        if matrix.size and (matrix.min() < 0 or any(int(matrix[:, c].max()) >> w for c, w in enumerate(self.widths))):
            raise ValueError("a key value does not fit the code layout")
        words = np.zeros((len(matrix), len(self.layout)), np.int64)
        for w, cols in enumerate(self.layout):
            for col, shift in cols:
                words[:, w] |= matrix[:, col] << shift
        if len(self.layout) == 1:
            return words[:, 0]
        return np.ascontiguousarray(words).view(np.dtype((np.void, 8 * len(self.layout)))).ravel()


def sorted_search(ordered: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """``np.searchsorted(ordered, queries)``, the queries taken in increasing order: then each search
    starts near the last one instead of missing the cache at every level (about 7 times faster for
    10^7 random queries among 8.5 * 10^7 codes)."""
    if len(queries) < 2:
        return np.searchsorted(ordered, queries)
    order = np.argsort(queries)
    pos = np.empty(len(queries), np.int64)
    pos[order] = np.searchsorted(ordered, queries[order])
    return pos


class SortedCodes:
    """Key codes sorted once, for many lookups: each query code's position among the codes."""

    def __init__(self, codes: np.ndarray):
        self.sorter = np.argsort(codes, kind="stable")
        self.ordered = codes[self.sorter]
        if len(codes) < 1 << 31:
            self.sorter = self.sorter.astype(np.int32)

    def repeated(self) -> tuple[int, int] | None:
        """Two positions of one code, if some code is held twice."""
        same = np.flatnonzero(self.ordered[1:] == self.ordered[:-1])
        if not len(same):
            return None
        return int(self.sorter[same[0]]), int(self.sorter[same[0] + 1])

    def positions(self, queries: np.ndarray) -> np.ndarray:
        """Position of each query code (int64); KeyError if one is missing."""
        if not len(self.ordered) and len(queries):
            raise KeyError("a query code is not among the codes (there are none)")
        pos = sorted_search(self.ordered, queries)
        pos[pos == len(self.ordered)] = 0
        if len(queries) and not np.array_equal(self.ordered[pos], queries):
            raise KeyError("a query code is not among the codes")
        return self.sorter[pos].astype(np.int64)


class SwapTable:
    """Pair bits seen from the other robot, for whole columns: comparisons of (a, b) as those of (b, a).

    ``target[a * m + b, n]`` is where comparison n of (a, b) lands among those of (b, a), or -1.
    """

    def __init__(self, geo: Geometry):
        self.m = m = geo.m
        width = max((len(v) for v in geo.comparisons.values()), default=0)
        self.width = width
        target = np.full((m * m, max(width, 1)), -1, np.int64)
        for (a, b), comps in geo.comparisons.items():
            back = {(c.first, c.second): n for n, c in enumerate(geo.comps(b, a))}
            for n, c in enumerate(comps):
                target[a * m + b, n] = back[(c.second, c.first)]
        self.target = target

    def swap(self, a: np.ndarray, b: np.ndarray, bits: np.ndarray) -> np.ndarray:
        """Column form of ``Roles.swap_bits``: bit back[n] set iff comparison n of (a, b) is clear."""
        rows = self.target[a * self.m + b]
        out = np.zeros(len(bits), np.int64)
        for n in range(self.width):
            t = rows[:, n]
            clear = ((bits >> n) & 1) == 0
            hit = (t >= 0) & clear
            out[hit] |= np.left_shift(1, t[hit])
        return out


def permute_matrix(matrix: np.ndarray, k: int, slots: Sequence[tuple[int, int]], slot_index: dict,
                   perm: Sequence[int], table: SwapTable) -> np.ndarray:
    """Column form of ``Roles.permute_key``: every key with robot i's role given to robot perm[i]."""
    inv = [0] * k
    for i, p in enumerate(perm):
        inv[p] = i
    out = np.empty_like(matrix)
    for p in range(k):
        out[:, p] = matrix[:, inv[p]]
    for n, (p, q) in enumerate(slots):
        i, j = inv[p], inv[q]
        if i < j:
            out[:, k + n] = matrix[:, k + slot_index[(i, j)]]
        else:
            out[:, k + n] = table.swap(matrix[:, j], matrix[:, i], matrix[:, k + slot_index[(j, i)]])
    return out


def exchanged_keys(matrix: np.ndarray, k: int, table: SwapTable):
    """(m, every key of ``matrix`` with the roles of robots 0 and m exchanged) for m = 1 .. k - 1:
    robot m's moves are robot 0's seen through this relabelling (``symmetry``)."""
    slots = pair_slots(k)
    slot_index = {x: p for p, x in enumerate(slots)}
    for m in range(1, k):
        perm = list(range(k))
        perm[0], perm[m] = m, 0
        yield m, permute_matrix(matrix, k, slots, slot_index, perm, table)
