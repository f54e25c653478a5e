"""Index-level view of the events and exact helpers for the arrangement of the robots' cut curves.

Geometry answers which intervals' robots can meet, and the curves and constants where the state
of robots in given intervals changes; the helpers intersect them exactly (quadratic numbers).
"""
from __future__ import annotations

from fractions import Fraction
from typing import Iterable, Sequence

from lts2smv.abstraction.events import Events, Mover
from lts2smv.geometry.mobius import Mobius, meeting_points
from lts2smv.geometry.quadratic import Quad, rational_between

_NONE: list[int] = []
_NO_SET: frozenset[int] = frozenset()


class Geometry:
    """Index-level view of the events: comparisons, partners and the curves between intervals."""

    def __init__(self, events: Events, allowed: frozenset[int] | None = None, caches: tuple[dict, dict] | None = None):
        self.ev = events
        self.m = len(events.intervals)
        self.comparisons = events.comparisons
        partners: list[set[int]] = [set() for _ in range(self.m)]
        for a, b in self.comparisons:
            if allowed is None or (a in allowed and b in allowed):
                partners[a].add(b)
                partners[b].add(a)
        self.partners = [sorted(p) for p in partners]
        self.partner_sets = [frozenset(p) for p in partners]
        self._constants, self._curves = caches if caches is not None else ({}, {})
        self.derived: dict = {}  # exact objects other modules derive from the geometry alone, by their own keys

    def restricted(self, allowed: Iterable[int]) -> "Geometry":
        """The same polygon with only the robots in ``allowed`` intervals present (shared caches)."""
        view = Geometry.__new__(Geometry)
        view.ev, view.m, view.comparisons = self.ev, self.m, self.comparisons
        allowed = frozenset(allowed)
        # Only the allowed intervals have partners: the others share one empty list and set (never changed).
        view.partners, view.partner_sets = [_NONE] * self.m, [_NO_SET] * self.m
        for a in allowed:
            if 0 <= a < self.m:
                view.partners[a] = [c for c in self.partners[a] if c in allowed]
                view.partner_sets[a] = frozenset(view.partners[a])
        view._constants, view._curves, view.derived = self._constants, self._curves, self.derived
        return view

    def comps(self, a: int, b: int) -> Sequence:
        return self.comparisons.get((a, b), ())

    def mover_pairs(self, a: int, b: int) -> list[tuple[Mover, Mover]]:
        """Pairs (mover of the robot in a, mover of the robot in b) that can meet."""
        mv_a, mv_b = self.ev.movers[a], self.ev.movers[b]
        return [(mv_a[c.first], mv_b[c.second]) for c in self.comps(a, b)]

    def threshold_map(self, mine: Mover, other: Mover) -> Mobius:
        """Parameter of my robot at which ``mine`` meets ``other``, as a map of the other's parameter."""
        return mine.map.inverse().after(other.map)

    def constants(self, b: int) -> list[Quad]:
        """Parameters in interval b where two events of another robot coincide or reach its interval end."""
        cache_key = (b, tuple(self.partners[b]))
        found = self._constants.get(cache_key)
        if found is not None:
            return found
        iv = self.ev.intervals[b]
        lo, hi = Quad(iv.lo), Quad(iv.hi)
        out: list[Quad] = []
        for a in self.partners[b]:
            ia = self.ev.intervals[a]
            maps = [(self.threshold_map(A, B), A, B) for A, B in self.mover_pairs(a, b)]
            for f, A, B in maps:
                for end in (ia.lo, ia.hi):
                    value = A.map(end)
                    den = B.map.b1 * value - B.map.a1
                    if den != 0:
                        out.append(Quad(B.map.inverse()(value)))
            for x in range(len(maps)):
                for y in range(x + 1, len(maps)):
                    out.extend(meeting_points(maps[x][0], maps[y][0]))
        found = sorted_unique(q for q in out if lo < q < hi)
        self._constants[cache_key] = found
        return found

    def curves(self, b: int, c: int) -> list[Mobius]:
        """Maps s_b -> s_c: where two robots' movers meet, or where two events of a third coincide."""
        common = self.partner_sets[b] & self.partner_sets[c]
        key = (b, c, tuple(sorted(common)))
        found = self._curves.get(key)
        if found is not None:
            return found
        maps: list[Mobius] = []
        for B, C in self.mover_pairs(b, c):
            maps.append(C.map.inverse().after(B.map))
        for a in sorted(common):
            for A1, B1 in self.mover_pairs(a, b):
                tau1 = self.threshold_map(A1, B1)
                for A2, C2 in self.mover_pairs(a, c):
                    maps.append(C2.map.inverse().after(A2.map).after(tau1))
        unique: dict[Mobius, Mobius] = {}
        for f in maps:
            if f.slope_sign != 0:
                unique.setdefault(f.normalized(), f)
        found = list(unique.values())
        self._curves[key] = found
        return found


def preimages(f: Mobius, values: Iterable[Quad]) -> list[Quad]:
    """The t with f(t) = v for each v (skipping v at the map's pole)."""
    inv = f.inverse()
    out = []
    for v in values:
        try:
            out.append(inv.at_quad(v))
        except ZeroDivisionError:
            pass
    return out


def coincidences(moving: Sequence[Mobius], still: Sequence[Quad]) -> list[Quad]:
    """Parameters where a moving value meets a still one or another moving one."""
    out = []
    for f in moving:
        out.extend(preimages(f, still))
    for x in range(len(moving)):
        for y in range(x + 1, len(moving)):
            out.extend(meeting_points(moving[x], moving[y]))
    return out


def sorted_unique(values: Iterable[Quad]) -> list[Quad]:
    out: list[Quad] = []
    for q in sorted(values):
        if not out or not out[-1].same(q):
            out.append(q)
    return out


def samples_between(lo: Fraction, hi: Fraction, cuts: Sequence[Quad]) -> list[Fraction]:
    """One rational inside each open piece of (lo, hi) cut at the sorted, distinct ``cuts``."""
    bounds = [Quad(lo), *cuts, Quad(hi)]
    return [rational_between(x, y) for x, y in zip(bounds, bounds[1:])]
