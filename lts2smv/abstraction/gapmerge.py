"""The JSON text of the movers of several robots sharing a gap of F, by counting instead of sorting.

Between movers of two robots the pair bits (or, where no bit compares them, their ranges) say
which lies first, and a robot's own movers keep their order. So each mover's place is its rank
among its own plus the number of other robots' movers before it. Those places are all different
exactly when the "lies first" relation is a strict total order (a tournament is transitive iff
its scores are 0..n-1), and then every comparison sort, ``StateText._merge`` too, gives that
order; otherwise the text is left to ``StateText.merged_text``.
"""
from __future__ import annotations

from operator import add
from typing import Sequence

import numpy as np

from lts2smv.abstraction.codeindex import Seen
from lts2smv.abstraction.codetable import Packing
from lts2smv.abstraction.statetext import StateText


class GapMerge:
    """``text.merged_text`` for many (gap, robots, intervals, pair bits) cells, with the per-robot
    tokens and the per-interval-pair comparisons made once."""

    def __init__(self, text: StateText):
        self.text = text
        self._tokens: dict[tuple[int, int, int], list[str]] = {}
        self._pairs: dict[tuple[int, int, int, int], tuple[list[int], list[int]]] = {}
        k, m, F = text.k, len(text.ev.intervals), len(text.fixed_tokens)
        self.slots = list(text.slot_index.items())
        self.who = []  # per set of robots (bits): the robots, and (x, y, column of their pair bits) per pair
        for bits in range(1 << k):
            who = [r for r in range(k) if (bits >> r) & 1]
            self.who.append((who, [(x, y, 2 + k + text.slot_index[(who[x], who[y])])
                                   for x in range(len(who)) for y in range(x + 1, len(who))]))
        lists: dict[tuple[str, ...], int] = {}
        self.lists = np.zeros((m, F + 1), np.int64)  # [interval, gap]: its movers' suffixes, numbered from 1
        for a in range(m):
            for g, xs in text._own[a].items():
                self.lists[a, g] = lists.setdefault(tuple(text.ev.movers[a][x].suffix for x in xs), len(lists) + 1)
        comparisons = max((len(v) for v in text.ev.comparisons.values()), default=0)
        gb, ab = max(1, F.bit_length()), max(1, m.bit_length())
        self.pair_codes = Packing([ab, ab, gb, max(1, comparisons)])
        self.cell_codes = Packing([gb, k] + [max(1, len(lists).bit_length())] * k + [31] * len(self.slots))
        self.outcomes = Seen(self.pair_codes.dtype)
        self.cells = Seen(self.cell_codes.dtype)
        self._outcome_ids: dict[tuple, int] = {}

    def piece_ids(self, rows: np.ndarray, piece) -> np.ndarray:
        """``piece("," + text)`` of each shared gap ``rows`` (columns: gap, robots as bits, interval + 1
        or 0 per robot, the pair bits comparing movers there per pair), called in row order for texts
        first met; a text is made once per (gap, robots, their movers' suffixes, pair outcomes)."""
        k = self.text.k
        g, a = rows[:, 0], rows[:, 2:2 + k] - 1
        columns = [g, rows[:, 1]] + [np.where(a[:, r] >= 0, self.lists[a[:, r], g], 0) for r in range(k)]
        for (i, j), p in self.slots:
            both = np.flatnonzero((a[:, i] >= 0) & (a[:, j] >= 0))
            col = np.zeros(len(rows), np.int64)
            if len(both):
                codes = self.pair_codes.codes([a[both, i], a[both, j], g[both], rows[both, 2 + k + p]])
                col[both] = self.outcomes.lookup(codes, lambda where: self._outcome(rows[both[where]], i, j, p))
            columns.append(col)

        def make(where):
            out = np.empty(len(where), np.int64)
            for x in np.argsort(where, kind="stable").tolist():
                row = rows[where[x]].tolist()
                who, slots = self.who[row[1]]
                bits = [(x_, y, row[c]) for x_, y, c in slots]
                out[x] = piece("," + self.text_of(row[0], [b - 1 for b in row[2:2 + k]], who, bits))
            return out

        return self.cells.lookup(self.cell_codes.codes(columns), make)

    def _outcome(self, rows: np.ndarray, i: int, j: int, p: int) -> list[int]:
        """Numbers (from 1) of the pair outcomes ``pair`` of robots i < j in these shared-gap rows."""
        k, out = self.text.k, []
        for row in rows.tolist():
            over = self.pair(row[2 + i] - 1, row[2 + j] - 1, row[0], row[2 + k + p])
            out.append(self._outcome_ids.setdefault((tuple(over[0]), tuple(over[1])), len(self._outcome_ids) + 1))
        return out

    def tokens(self, r: int, a: int, g: int) -> list[str]:
        """Robot r's movers in gap g of interval a as JSON strings, in their own order."""
        hit = self._tokens.get((r, a, g))
        if hit is None:
            text = self.text
            movers = text.ev.movers[a]
            hit = self._tokens[(r, a, g)] = [text.quote(text.names[r] + movers[x].suffix) for x in text._own[a][g]]
        return hit

    def pair(self, a: int, b: int, g: int, beta: int) -> tuple[list[int], list[int]]:
        """For movers of intervals a and b (a robot before one in b, pair bits beta) in gap g: how
        many of b's lie before each of a's, and how many of a's before each of b's."""
        hit = self._pairs.get((a, b, g, beta))
        if hit is None:
            text = self.text
            comps = text._comps(a, b)
            ma, mb = text.ev.movers[a], text.ev.movers[b]
            xs, ys = text._own[a][g], text._own[b][g]
            over_a, over_b = [0] * len(xs), [0] * len(ys)
            for i, x in enumerate(xs):
                for j, y in enumerate(ys):
                    c = comps.get((x, y))
                    if ((beta >> c) & 1) if c is not None else mb[y].hi <= ma[x].lo:
                        over_a[i] += 1
                    else:
                        over_b[j] += 1
            hit = self._pairs[(a, b, g, beta)] = (over_a, over_b)
        return hit

    def text_of(self, g: int, intervals: Sequence[int], present: Sequence[int], bits: Sequence[tuple[int, int, int]]) -> str:
        """The movers' JSON of robots ``present`` (robot r in ``intervals[r]``) in gap g, where
        ``bits`` holds (x, y, pair bits) for the robots present[x] < present[y]."""
        toks = [self.tokens(r, intervals[r], g) for r in present]
        score = [range(len(t)) for t in toks]
        for x, y, beta in bits:
            over_x, over_y = self.pair(intervals[present[x]], intervals[present[y]], g, beta)
            score[x] = list(map(add, score[x], over_x))
            score[y] = list(map(add, score[y], over_y))
        out = [None] * sum(map(len, toks))
        for places, tokens in zip(score, toks):
            for place, tok in zip(places, tokens):
                out[place] = tok
        if None in out:
            text = self.text
            key = list(intervals) + [0] * len(text.slot_index)
            for x, y, beta in bits:
                key[text.k + text.slot_index[(present[x], present[y])]] = beta
            return text.merged_text(key, g, present)
        return ",".join(out)
