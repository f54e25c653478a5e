"""Sequences and witnesses of states as JSON text, from the walk's integer data.

A state's key (each robot's interval, then one bit mask per robot pair) fixes its token order:
inside an interval a robot's movers keep their order and their gaps of F, so only movers of
different robots in one gap need ordering, and there the pair bits say which lies first
(movers whose ranges do not overlap are ordered by their ranges). The order is computed once
per contested gap, its robots' intervals and the bits that compare movers there; no geometry
is re-evaluated per state. Witness points are formatted once per (interval, parameter).
"""
from __future__ import annotations

import json
from functools import cmp_to_key
from typing import Sequence

from lts2smv.abstraction.events import Events
from lts2smv.geometry.exact import format_number


def _quote(text: str) -> str:
    return json.dumps(text)


class StateText:
    """Token tuples and JSON fragments of states of ``k`` robots named ``names``."""

    def __init__(self, ev: Events, names: Sequence[str]):
        self.ev = ev
        self.names = tuple(names)
        self.k = len(names)
        self.slot_index = {(i, j): n for n, (i, j) in enumerate((i, j) for i in range(self.k) for j in range(i + 1, self.k))}
        self.fixed_tokens = [f.token for f in ev.fixed]
        self._own = [self._own_order(a) for a in range(len(ev.intervals))]
        self._comp_index: dict[tuple[int, int], dict[tuple[int, int], int]] = {}
        self._alone: dict = {}
        self._masks: dict = {}
        self._runs: dict = {}
        self._merged: dict = {}
        self._quoted: dict[str, str] = {}
        self._points: dict = {}

    def _own_order(self, a: int) -> dict[int, list[int]]:
        """A robot's movers in interval a, by gap, in clockwise order (fixed inside the interval)."""
        iv = self.ev.intervals[a]
        mid = (iv.lo + iv.hi) / 2
        by_gap: dict[int, list[int]] = {}
        for x, mv in enumerate(self.ev.movers[a]):
            by_gap.setdefault(mv.gap, []).append(x)
        movers = self.ev.movers[a]
        return {g: sorted(xs, key=lambda x: movers[x].map(mid)) for g, xs in by_gap.items()}

    def _comps(self, a: int, b: int) -> dict[tuple[int, int], int]:
        hit = self._comp_index.get((a, b))
        if hit is None:
            hit = {(c.first, c.second): n for n, c in enumerate(self.ev.comparisons.get((a, b), ()))}
            self._comp_index[(a, b)] = hit
        return hit

    def _gaps(self, r: int, a: int) -> tuple[tuple[int, str], ...]:
        """Robot r alone in interval a: (gap, its tokens there as JSON) in gap order."""
        hit = self._alone.get((r, a))
        if hit is None:
            movers = self.ev.movers[a]
            hit = tuple(
                (g, ",".join(self.quote(self.names[r] + movers[x].suffix) for x in xs))
                for g, xs in sorted(self._own[a].items())
            )
            self._alone[(r, a)] = hit
        return hit

    def _mask(self, a: int, b: int, g: int) -> int:
        """Bits of the pair (robot in a, robot in b) that compare two movers in gap g."""
        hit = self._masks.get((a, b, g))
        if hit is None:
            hit = 0
            for (x, _), c in self._comps(a, b).items():
                if self.ev.movers[a][x].gap == g:
                    hit |= 1 << c
            self._masks[(a, b, g)] = hit
        return hit

    def _run(self, lo: int, hi: int) -> str:
        """Fixed tokens lo..hi-1 as JSON (no movers between them)."""
        hit = self._runs.get((lo, hi))
        if hit is None:
            hit = self._runs[(lo, hi)] = ",".join(self.quote(t) for t in self.fixed_tokens[lo:hi])
        return hit

    def _segments(self, key: Sequence[int]) -> list[tuple[int, tuple[str, ...] | None, str]]:
        """(gap, tokens or None, JSON) of every gap holding movers, in clockwise order."""
        k = self.k
        occupied: dict[int, list[int]] = {}
        alone: dict[int, str] = {}
        for r in range(k):
            for g, text in self._gaps(r, key[r]):
                if g in occupied:
                    occupied[g].append(r)
                else:
                    occupied[g] = [r]
                    alone[g] = text
        out = []
        for g in sorted(occupied):
            present = occupied[g]
            if len(present) == 1:
                out.append((g, None, alone[g]))
                continue
            out.append((g, *self._merged_pair(key, g, present)))
        return out

    def _merged_pair(self, key: Sequence[int], g: int, present: Sequence[int]) -> tuple[tuple[str, ...], str]:
        """(tokens, JSON) of the movers of robots ``present`` (two or more) in gap g, cached."""
        k = self.k
        intervals = tuple(key[r] for r in present)
        bits = tuple(
            key[k + self.slot_index[(i, j)]] & self._mask(key[i], key[j], g)
            for x, i in enumerate(present) for j in present[x + 1:]
        )
        cache_key = (g, tuple(present), intervals, bits)
        hit = self._merged.get(cache_key)
        if hit is None:
            tokens = self._merge(key, g, present)
            hit = (tokens, ",".join(self.quote(t) for t in tokens))
            if len(self._merged) > 300_000:
                self._merged.clear()
            self._merged[cache_key] = hit
        return hit

    def merged_text(self, key: Sequence[int], g: int, present: Sequence[int]) -> str:
        """JSON text of the movers of robots ``present`` (two or more) sharing gap g."""
        return self._merged_pair(key, g, present)[1]

    def _merge(self, key: Sequence[int], g: int, present) -> tuple[str, ...]:
        """Movers of several robots in gap g in clockwise order, from the pair bits of ``key``."""
        ev, k = self.ev, self.k
        items = [(r, rank, x) for r in present for rank, x in enumerate(self._own[key[r]][g])]

        def cmp(p, q) -> int:
            (r, rank_p, x), (s, rank_q, y) = p, q
            if r == s:
                return -1 if rank_p < rank_q else 1
            flip = 1
            if r > s:
                (r, x), (s, y), flip = (s, y), (r, x), -1
            a, b = key[r], key[s]
            c = self._comps(a, b).get((x, y))
            if c is not None:
                after = (key[k + self.slot_index[(r, s)]] >> c) & 1
            else:
                after = ev.movers[b][y].hi <= ev.movers[a][x].lo
            return flip if after else -flip

        items.sort(key=cmp_to_key(cmp))
        return tuple(self.names[r] + ev.movers[key[r]][x].suffix for r, _, x in items)

    def quote(self, token: str) -> str:
        hit = self._quoted.get(token)
        if hit is None:
            hit = self._quoted[token] = _quote(token)
        return hit

    def sequence(self, key: Sequence[int]) -> tuple[str, ...]:
        """The state's tokens in clockwise order from p1."""
        out: list[str] = []
        last = 0
        for g, tokens, _ in self._segments(key):
            out.extend(self.fixed_tokens[last : g + 1])
            if tokens is None:
                r = next(r for r in range(self.k) if g in self._own[key[r]])
                out.extend(self.names[r] + self.ev.movers[key[r]][x].suffix for x in self._own[key[r]][g])
            else:
                out.extend(tokens)
            last = g + 1
        out.extend(self.fixed_tokens[last:])
        return tuple(out)

    def sequence_json(self, key: Sequence[int]) -> str:
        """``json.dumps(list(sequence(key)), separators=(",", ":"))`` without building the list."""
        parts = []
        last = 0
        for g, _, text in self._segments(key):
            parts.append(self._run(last, g + 1))
            parts.append(text)
            last = g + 1
        if last < len(self.fixed_tokens):
            parts.append(self._run(last, len(self.fixed_tokens)))
        return "[" + ",".join(parts) + "]"

    def point(self, a: int, t) -> tuple[str, str]:
        """The robot's point at parameter t of interval a, formatted exactly."""
        hit = self._points.get((a, t))
        if hit is None:
            p = self.ev.point_at(self.ev.intervals[a].edge, t)
            hit = (format_number(p.x), format_number(p.y))
            hit = (hit, json.dumps(list(hit), separators=(",", ":")))
            if len(self._points) > 300_000:
                self._points.clear()
            self._points[(a, t)] = hit
        return hit

    def witness(self, intervals: Sequence[int], params: Sequence) -> tuple[tuple[str, str], ...]:
        return tuple(self.point(a, t)[0] for a, t in zip(intervals, params))

    def witness_json(self, intervals: Sequence[int], params: Sequence) -> str:
        return "[" + ",".join(self.point(a, t)[1] for a, t in zip(intervals, params)) + "]"
