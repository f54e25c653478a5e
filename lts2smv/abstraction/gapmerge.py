"""The JSON text of the movers of several robots sharing a gap of F, by counting instead of sorting.

Between movers of two robots the pair bits (or, where no bit compares them, their ranges) say
which lies first, and a robot's own movers keep their order. So each mover's place is its rank
among its own plus the number of other robots' movers before it. Those places are all different
exactly when the "lies first" relation is a strict total order (a tournament is transitive iff
its scores are 0..n-1), and then every comparison sort, ``StateText._merge`` too, gives that
order; otherwise the text is left to ``StateText.merged_text``.
"""
from __future__ import annotations

from typing import Sequence

from lts2smv.abstraction.statetext import StateText


class GapMerge:
    """``text.merged_text`` for many (gap, robots, intervals, pair bits) cells, with the per-robot
    tokens and the per-interval-pair comparisons made once."""

    def __init__(self, text: StateText):
        self.text = text
        self._tokens: dict[tuple[int, int, int], list[str]] = {}
        self._pairs: dict[tuple[int, int, int], list[tuple[int, int, int, bool]]] = {}

    def tokens(self, r: int, a: int, g: int) -> list[str]:
        """Robot r's movers in gap g of interval a as JSON strings, in their own order."""
        hit = self._tokens.get((r, a, g))
        if hit is None:
            text = self.text
            movers = text.ev.movers[a]
            hit = self._tokens[(r, a, g)] = [text.quote(text.names[r] + movers[x].suffix) for x in text._own[a][g]]
        return hit

    def pair(self, a: int, b: int, g: int) -> list[tuple[int, int, int, bool]]:
        """(i, j, bit or -1, b's j-th mover lies first) for the movers i of interval a and j of b in gap g."""
        hit = self._pairs.get((a, b, g))
        if hit is None:
            text = self.text
            comps = text._comps(a, b)
            ma, mb = text.ev.movers[a], text.ev.movers[b]
            hit = self._pairs[(a, b, g)] = [
                (i, j, comps.get((x, y), -1), mb[y].hi <= ma[x].lo)
                for i, x in enumerate(text._own[a][g]) for j, y in enumerate(text._own[b][g])
            ]
        return hit

    def text_of(self, g: int, intervals: Sequence[int], present: Sequence[int], bits: dict[tuple[int, int], int]) -> str:
        """The movers' JSON of robots ``present`` (in ``intervals``, pair bits ``bits[(r, s)]``) in gap g."""
        toks = {r: self.tokens(r, intervals[r], g) for r in present}
        score = {r: list(range(len(toks[r]))) for r in present}
        for x, r in enumerate(present):
            for s in present[x + 1:]:
                beta, sr, ss = bits[(r, s)], score[r], score[s]
                for i, j, c, first in self.pair(intervals[r], intervals[s], g):
                    if ((beta >> c) & 1) if c >= 0 else first:
                        sr[i] += 1
                    else:
                        ss[j] += 1
        total = sum(len(t) for t in toks.values())
        out = [None] * total
        for r in present:
            for place, tok in zip(score[r], toks[r]):
                out[place] = tok
        if None in out:
            key = list(intervals) + [0] * len(self.text.slot_index)
            for (r, s), beta in bits.items():
                key[self.text.k + self.text.slot_index[(r, s)]] = beta
            return self.text.merged_text(key, g, present)
        return ",".join(out)
