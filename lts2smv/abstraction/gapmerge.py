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

from lts2smv.abstraction.statetext import StateText


class GapMerge:
    """``text.merged_text`` for many (gap, robots, intervals, pair bits) cells, with the per-robot
    tokens and the per-interval-pair comparisons made once."""

    def __init__(self, text: StateText):
        self.text = text
        self._tokens: dict[tuple[int, int, int], list[str]] = {}
        self._pairs: dict[tuple[int, int, int, int], tuple[list[int], list[int]]] = {}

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
