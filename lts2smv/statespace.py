"""Every state and every transition of the free system, exactly, for up to three robots.

A state is identified by each robot's interval of I and, for each pair of robots, the order
of the movers that can meet (one bit per comparison). Robot m's moves are read off walks:
the other robots are fixed at one sample point of every cell of the arrangement that decides
where m's events lie (their pair curves, the curves where two of m's events coincide, the
points where one of m's events reaches an end of m's interval), and m is moved once round
the boundary; consecutive arcs of the walk are transitions. Every cell is sampled, so no exit
is missed: the first change is whatever cut lies next on the walk, for every configuration.
"""
from __future__ import annotations

from array import array
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, Iterable, Sequence

import numpy as np

from .events import Events, Mover
from .mobius import Mobius, meeting_points
from .quadratic import Quad, rational_between

Key = tuple[int, ...]


def pair_slots(k: int) -> list[tuple[int, int]]:
    return [(i, j) for i in range(k) for j in range(i + 1, k)]


@dataclass
class Space:
    """States as keys (intervals, then one bit mask per robot pair), witnesses, raw transitions."""

    events: Events
    k: int
    keys: list[Key] = field(default_factory=list)
    witness: list[tuple[Fraction, ...]] = field(default_factory=list)
    index: dict[Key, int] = field(default_factory=dict)
    src: array = field(default_factory=lambda: array("q"))
    act: array = field(default_factory=lambda: array("q"))
    dst: array = field(default_factory=lambda: array("q"))

    def add(self, key: Key, witness: tuple[Fraction, ...]) -> int:
        sid = self.index.get(key)
        if sid is None:
            sid = len(self.keys)
            self.index[key] = sid
            self.keys.append(key)
            self.witness.append(witness)
        return sid

    def transitions(self) -> np.ndarray:
        rows = np.stack([np.frombuffer(a, dtype=np.int64) for a in (self.src, self.act, self.dst)], axis=1) if len(self.src) else np.zeros((0, 3), np.int64)
        return np.unique(rows, axis=0)


class Geometry:
    """Index-level view of the events: comparisons, partners and the curves between intervals."""

    def __init__(self, events: Events):
        self.ev = events
        self.m = len(events.intervals)
        self.comparisons = events.comparisons
        partners: list[set[int]] = [set() for _ in range(self.m)]
        for a, b in self.comparisons:
            partners[a].add(b)
            partners[b].add(a)
        self.partners = [sorted(p) for p in partners]
        self._constants: dict[int, list[Quad]] = {}
        self._curves: dict[tuple[int, int], list[Mobius]] = {}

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
        found = self._constants.get(b)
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
        self._constants[b] = found
        return found

    def curves(self, b: int, c: int) -> list[Mobius]:
        """Maps s_b -> s_c: where two robots' movers meet, or where two events of a third coincide."""
        key = (b, c)
        found = self._curves.get(key)
        if found is not None:
            return found
        maps: list[Mobius] = []
        for B, C in self.mover_pairs(b, c):
            maps.append(C.map.inverse().after(B.map))
        common = set(self.partners[b]) & set(self.partners[c])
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


class Walker:
    """Enumerates states and transitions of k <= 3 robots on one polygon."""

    def __init__(self, events: Events, k: int):
        if not 1 <= k <= 3:
            raise ValueError("exact transitions are implemented for 1 to 3 robots")
        self.geo = Geometry(events)
        self.ev = events
        self.k = k
        self.slots = pair_slots(k)
        self.space = Space(events, k)

    # -- pair bits -------------------------------------------------------------------------
    def pair_bits(self, a: int, b: int, t: Fraction, s: Fraction) -> int:
        """Bit c set iff mover ``first`` (robot in a at t) lies after mover ``second`` (in b at s)."""
        bits = 0
        mv_a, mv_b = self.ev.movers[a], self.ev.movers[b]
        for c, comp in enumerate(self.geo.comps(a, b)):
            if mv_a[comp.first].map(t) > mv_b[comp.second].map(s):
                bits |= 1 << c
        return bits

    def key_of(self, intervals: Sequence[int], params: Sequence[Fraction]) -> Key:
        bits = tuple(self.pair_bits(intervals[i], intervals[j], params[i], params[j]) for i, j in self.slots)
        return (*intervals, *bits)

    # -- one walk ----------------------------------------------------------------------------
    def walk(self, m: int, fixed: dict[int, tuple[int, Fraction]]) -> None:
        """Move robot m once round the boundary with the others fixed; record arcs and moves."""
        ev, geo, k = self.ev, self.geo, self.k
        others = sorted(fixed)
        intervals = [0] * k
        params = [Fraction(0)] * k
        for o in others:
            intervals[o], params[o] = fixed[o]
        fixed_bits = {}
        for i, j in self.slots:
            if m not in (i, j):
                fixed_bits[(i, j)] = self.pair_bits(intervals[i], intervals[j], params[i], params[j])
        active = set()
        for o in others:
            active.update(geo.partners[intervals[o]])
        slot_index = {s: n for n, s in enumerate(self.slots)}
        space = self.space
        first_id = prev_id = -1
        cw, ccw = 2 * m, 2 * m + 1
        for a, iv in enumerate(ev.intervals):
            intervals[m] = a
            arcs: list[tuple[Fraction, list[int]]] = []
            if a not in active:
                bits_now = [0] * len(self.slots)
                for s, v in fixed_bits.items():
                    bits_now[slot_index[s]] = v
                arcs.append(((iv.lo + iv.hi) / 2, bits_now))
            else:
                bits_now = [0] * len(self.slots)
                for s, v in fixed_bits.items():
                    bits_now[slot_index[s]] = v
                cuts: list[tuple[Fraction, int, int]] = []
                for o in others:
                    b, s_o = fixed[o]
                    first = m < o
                    slot = slot_index[(m, o) if first else (o, m)]
                    comps = geo.comps(a, b) if first else geo.comps(b, a)
                    mv_a, mv_b = ev.movers[a], ev.movers[b]
                    for c, comp in enumerate(comps):
                        mine = mv_a[comp.first if first else comp.second]
                        other = mv_b[comp.second if first else comp.first]
                        h = other.map(s_o)
                        if h <= mine.lo:
                            after = True
                            tau = None
                        elif h >= mine.hi:
                            after = False
                            tau = None
                        else:
                            tau = mine.map.inverse()(h)
                            after = mine.map.slope_sign < 0  # mine after other just above iv.lo
                        bit_set = after if first else not after
                        if bit_set:
                            bits_now[slot] |= 1 << c
                        if tau is not None:
                            cuts.append((tau, slot, 1 << c))
                cuts.sort()
                points = [iv.lo] + [c[0] for c in cuts] + [iv.hi]
                arcs.append(((points[0] + points[1]) / 2, list(bits_now)))
                i = 0
                while i < len(cuts):
                    tau = cuts[i][0]
                    while i < len(cuts) and cuts[i][0] == tau:
                        bits_now[cuts[i][1]] ^= cuts[i][2]
                        i += 1
                    nxt = cuts[i][0] if i < len(cuts) else iv.hi
                    arcs.append(((tau + nxt) / 2, list(bits_now)))
            for t, bits in arcs:
                params[m] = t
                sid = space.add((*intervals, *bits), tuple(params))
                if prev_id >= 0:
                    space.src.append(prev_id); space.act.append(cw); space.dst.append(sid)
                    space.src.append(sid); space.act.append(ccw); space.dst.append(prev_id)
                else:
                    first_id = sid
                prev_id = sid
        if first_id != prev_id:
            space.src.append(prev_id); space.act.append(cw); space.dst.append(first_id)
            space.src.append(first_id); space.act.append(ccw); space.dst.append(prev_id)
        elif first_id >= 0 and len(ev.intervals) == 1:
            pass

    # -- samples of the other robots -----------------------------------------------------------
    def samples_1d(self, b: int) -> list[Fraction]:
        iv = self.ev.intervals[b]
        return samples_between(iv.lo, iv.hi, self.geo.constants(b))

    def samples_2d(self, b: int) -> Iterable[tuple[Fraction, int, Fraction]]:
        """(s_j, c, s_l): a sample of every cell of the second robots' arrangement, j in b."""
        geo, ev = self.geo, self.ev
        iv = ev.intervals[b]
        boxes = [(c, geo.curves(b, c)) for c in range(geo.m)]
        boxes = [(c, f) for c, f in boxes if f]
        crit: list[Quad] = list(geo.constants(b))
        lo_b, hi_b = Quad(iv.lo), Quad(iv.hi)
        for c, maps in boxes:
            ic = ev.intervals[c]
            ends = [Quad(ic.lo), Quad(ic.hi), *geo.constants(c)]
            for f in maps:
                inv = f.inverse()
                for v in ends:
                    if inv.b0 + inv.b1 * v.a != 0 or not v.is_rational:
                        try:
                            crit.append(inv.at_quad(v))
                        except ZeroDivisionError:
                            pass
            for x in range(len(maps)):
                for y in range(x + 1, len(maps)):
                    crit.extend(meeting_points(maps[x], maps[y]))
        crit = sorted_unique(q for q in crit if lo_b < q < hi_b)
        for s_j in samples_between(iv.lo, iv.hi, crit):
            on_curve = {c: [f(s_j) for f in maps if f.b0 + f.b1 * s_j != 0] for c, maps in boxes}
            for c, ic in enumerate(ev.intervals):
                cuts = list(geo.constants(c))
                values = on_curve.get(c)
                if values:
                    cuts.extend(Quad(v) for v in values if ic.lo < v < ic.hi)
                    cuts = sorted_unique(cuts)
                for s_l in samples_between(ic.lo, ic.hi, cuts):
                    yield s_j, c, s_l

    def run(self, movers: Sequence[int] | None = None, progress: Callable[[int], None] | None = None) -> Space:
        """Walk every robot in ``movers`` (all by default) from every cell of the others."""
        k = self.k
        for m in (range(k) if movers is None else movers):
            others = [o for o in range(k) if o != m]
            if k == 1:
                self.walk(m, {})
            elif k == 2:
                (j,) = others
                for b in range(self.geo.m):
                    for s in self.samples_1d(b):
                        self.walk(m, {j: (b, s)})
                    if progress:
                        progress(1)
            else:
                j, l = others
                for b in range(self.geo.m):
                    for s_j, c, s_l in self.samples_2d(b):
                        self.walk(m, {j: (b, s_j), l: (c, s_l)})
                    if progress:
                        progress(1)
        return self.space

