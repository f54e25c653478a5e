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

from lts2smv.abstraction.events import Events, Mover
from lts2smv.geometry.mobius import Mobius, meeting_points
from lts2smv.geometry.quadratic import Quad, rational_between

Key = tuple[int, ...]


def _unique_rows(rows: np.ndarray, n: int) -> np.ndarray:
    """Sorted distinct (src, act, dst) rows, via one integer code per row."""
    if not len(rows):
        return rows.reshape(0, 3)
    acts = int(rows[:, 1].max()) + 1
    code = (rows[:, 0] * acts + rows[:, 1]) * n + rows[:, 2]
    code = np.unique(code)
    dst = code % n
    rest = code // n
    return np.stack([rest // acts, rest % acts, dst], axis=1)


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

    extra: list = field(default_factory=list)

    def walked_rows(self) -> np.ndarray:
        if not len(self.src):
            return np.zeros((0, 3), np.int64)
        return np.stack([np.frombuffer(a, dtype=np.int64) for a in (self.src, self.act, self.dst)], axis=1)

    def transitions(self) -> np.ndarray:
        """All transitions, sorted, without repeats."""
        rows = np.concatenate([self.walked_rows(), *self.extra]) if self.extra else self.walked_rows()
        return _unique_rows(rows, len(self.keys))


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

    def restricted(self, allowed: Iterable[int]) -> "Geometry":
        """The same polygon with only the robots in ``allowed`` intervals present (shared caches)."""
        view = Geometry.__new__(Geometry)
        view.ev, view.m, view.comparisons = self.ev, self.m, self.comparisons
        allowed = frozenset(allowed)
        view.partners = [[c for c in p if c in allowed] if a in allowed else [] for a, p in enumerate(self.partners)]
        view.partner_sets = [frozenset(p) for p in view.partners]
        view._constants, view._curves = self._constants, self._curves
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


class Walker:
    """Enumerates states and transitions of k <= 3 robots on one polygon."""

    def __init__(self, events: Events, k: int, geometry: Geometry | None = None):
        if not 1 <= k <= 4:
            raise ValueError("exact enumeration is implemented for 1 to 4 robots")
        self.geo = geometry if geometry is not None else Geometry(events)
        self.ev = events
        self.k = k
        self.slots = pair_slots(k)
        self.slot_index = {s: n for n, s in enumerate(self.slots)}
        self.space = Space(events, k)
        self._thresholds: dict = {}
        self._walked: set = set()
        self._swapped: dict = {}
        self.recorder = None  # a certificates.Recorder when transitions are to be certified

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
    def thresholds(self, a: int, b: int, s_o, first: bool) -> tuple[int, list[tuple[object, int]]]:
        """Robot in a against a fixed robot in b at s_o: initial bits just above a's start, cuts.

        ``first`` tells whether the moving robot comes first in the pair (its movers are the
        comparisons' ``first``). Cuts are (parameter, bit) where that comparison flips.
        """
        key = (a, b, s_o, first)
        hit = self._thresholds.get(key)
        if hit is not None:
            return hit
        ev = self.ev
        comps = self.geo.comps(a, b) if first else self.geo.comps(b, a)
        mv_a, mv_b = ev.movers[a], ev.movers[b]
        bits = 0
        cuts = []
        for c, comp in enumerate(comps):
            mine = mv_a[comp.first if first else comp.second]
            other = mv_b[comp.second if first else comp.first]
            h = other.map(s_o)
            if h <= mine.lo:
                after = True
            elif h >= mine.hi:
                after = False
            else:
                after = mine.map.slope_sign < 0  # mine lies after other just above a's start
                f = mine.map
                cuts.append(((f.a0 - f.b0 * h) / (f.b1 * h - f.a1), 1 << c))
            if after == first:
                bits |= 1 << c
        hit = (bits, cuts)
        if len(self._thresholds) > 1_000_000:
            self._thresholds.clear()
        self._thresholds[key] = hit
        return hit

    def interval_arcs(self, m: int, a: int, fixed: dict[int, tuple[int, Fraction]], base: list[int]) -> list[tuple[Fraction, list[int]]]:
        """Robot m inside interval a, others fixed: (sample parameter, pair bits) per arc, in order."""
        iv = self.ev.intervals[a]
        bits_now = list(base)
        cuts: list[tuple[Fraction, int, int]] = []
        partners = self.geo.partner_sets[a]
        for o, (b, s_o) in fixed.items():
            if b not in partners:
                continue
            first = m < o
            slot = self.slot_index[(m, o) if first else (o, m)]
            bits, mine = self.thresholds(a, b, s_o, first)
            bits_now[slot] |= bits
            cuts.extend((tau, slot, bit) for tau, bit in mine)
        if not cuts:
            return [((iv.lo + iv.hi) / 2, bits_now)]
        cuts.sort()
        arcs = [((iv.lo + cuts[0][0]) / 2, list(bits_now))]
        i = 0
        while i < len(cuts):
            tau = cuts[i][0]
            while i < len(cuts) and cuts[i][0] == tau:
                bits_now[cuts[i][1]] ^= cuts[i][2]
                i += 1
            nxt = cuts[i][0] if i < len(cuts) else iv.hi
            arcs.append(((tau + nxt) / 2, list(bits_now)))
        return arcs

    def cut_points(self, m: int, a: int, fixed: dict[int, tuple[int, Fraction]]) -> list[Fraction]:
        """Sorted distinct parameters in interval a where robot m's sequence changes, others fixed."""
        partners = self.geo.partner_sets[a]
        cuts = set()
        for o, (b, s_o) in fixed.items():
            if b in partners:
                cuts.update(tau for tau, _ in self.thresholds(a, b, s_o, m < o)[1])
        return sorted(cuts)

    def fixed_bits(self, m: int, fixed: dict[int, tuple[int, Fraction]]) -> list[int]:
        """Pair bits among the fixed robots (zero for the pairs involving m)."""
        base = [0] * len(self.slots)
        for n, (i, j) in enumerate(self.slots):
            if m not in (i, j):
                (bi, si), (bj, sj) = fixed[i], fixed[j]
                base[n] = self.pair_bits(bi, bj, si, sj)
        return base

    def walk(self, m: int, fixed: dict[int, tuple[int, Fraction]]) -> None:
        """Move robot m once round the boundary with the others fixed; record arcs and moves.

        Intervals where m meets none of the others give one arc each and the same states for
        every sample of the others' state, so they are recorded once per such state.
        """
        k, ev, space = self.k, self.ev, self.space
        intervals = [0] * k
        params = [Fraction(0)] * k
        for o, (b, s_o) in fixed.items():
            intervals[o], params[o] = b, s_o
        base = self.fixed_bits(m, fixed)
        active = set()
        for b, _ in fixed.values():
            active.update(self.geo.partners[b])
        fixed_key = (m, *(intervals[o] for o in sorted(fixed)), *base)
        count = len(ev.intervals)
        cw, ccw = 2 * m, 2 * m + 1
        src, act, dst = space.src, space.act, space.dst

        def trivial_id(a: int) -> int:
            intervals[m] = a
            iv = ev.intervals[a]
            params[m] = (iv.lo + iv.hi) / 2
            return space.add((*intervals, *base), tuple(params))

        recorder = self.recorder

        def link(x: int, y: int, before=None, after=None, crossing=None) -> None:
            src.append(x); act.append(cw); dst.append(y)
            src.append(y); act.append(ccw); dst.append(x)
            if recorder is not None:
                recorder.link(m, intervals, params, x, y, before, after, crossing)

        def mid(a: int) -> tuple[int, Fraction]:
            iv = ev.intervals[a]
            return (a, (iv.lo + iv.hi) / 2)

        def end(a: int) -> tuple[int, Fraction]:
            iv = ev.intervals[a]
            return (iv.edge, iv.hi)

        if fixed_key not in self._walked:
            self._walked.add(fixed_key)
            ids = {}
            for a in range(count):
                if a not in active:
                    ids[a] = trivial_id(a)
            for a in range(count):
                nxt = (a + 1) % count
                if a in ids and nxt in ids and (a != nxt):
                    link(ids[a], ids[nxt], mid(a), mid(nxt), end(a))
        arcs_of: dict[int, list[int]] = {}
        samples_of: dict[int, list[Fraction]] = {}
        for a in sorted(active):
            intervals[m] = a
            ids = []
            ts = []
            for t, bits in self.interval_arcs(m, a, fixed, base):
                params[m] = t
                ids.append(space.add((*intervals, *bits), tuple(params)))
                ts.append(t)
            if recorder is not None:
                edge = ev.intervals[a].edge
                cuts = self.cut_points(m, a, fixed)
                for n, (x, y) in enumerate(zip(ids, ids[1:])):
                    link(x, y, (a, ts[n]), (a, ts[n + 1]), (edge, cuts[n]))
            else:
                for x, y in zip(ids, ids[1:]):
                    link(x, y)
            arcs_of[a] = ids
            samples_of[a] = ts
        for a, ids in arcs_of.items():
            nxt = (a + 1) % count
            following = arcs_of.get(nxt)
            last = (a, samples_of[a][-1])
            if following is not None:
                link(ids[-1], following[0], last, (nxt, samples_of[nxt][0]), end(a))
            else:
                link(ids[-1], trivial_id(nxt), last, mid(nxt), end(a))
            prev = (a - 1) % count
            if prev not in arcs_of:
                link(trivial_id(prev), ids[0], mid(prev), (a, samples_of[a][0]), end(prev))

    # -- samples of the other robots -----------------------------------------------------------
    def samples_1d(self, b: int) -> list[Fraction]:
        iv = self.ev.intervals[b]
        return samples_between(iv.lo, iv.hi, self.geo.constants(b))

    def samples_2d(self, b: int) -> Iterable[tuple[Fraction, int, Fraction]]:
        """(s_j, c, s_l): a sample of every cell of two other robots' arrangement, j in b."""
        geo, ev = self.geo, self.ev
        iv = ev.intervals[b]
        boxes = [(c, geo.curves(b, c)) for c in range(geo.m)]
        boxes = [(c, f) for c, f in boxes if f]
        crit: list[Quad] = list(geo.constants(b))
        lo_b, hi_b = Quad(iv.lo), Quad(iv.hi)
        for c, maps in boxes:
            ic = ev.intervals[c]
            crit.extend(coincidences(maps, [Quad(ic.lo), Quad(ic.hi), *geo.constants(c)]))
        crit = sorted_unique(q for q in crit if lo_b < q < hi_b)
        # Boxes without curves look the same for every s_j between two of b's own cut points
        # (no event of this robot can meet one of the other's there): sample them once per
        # such piece.
        coarse = geo.constants(b)
        curved = {c for c, _ in boxes}
        last_piece = -1
        for s_j in samples_between(iv.lo, iv.hi, crit):
            piece = sum(1 for q in coarse if q.sign_minus(Quad(s_j)) < 0)
            fresh = piece != last_piece
            last_piece = piece
            on_curve = {c: [f(s_j) for f in maps if f.b0 + f.b1 * s_j != 0] for c, maps in boxes}
            for c in (range(geo.m) if fresh else sorted(curved)):
                ic = ev.intervals[c]
                cuts = geo.constants(c)
                values = on_curve.get(c)
                if values:
                    cuts = sorted_unique([*cuts, *(Quad(v) for v in values if ic.lo < v < ic.hi)])
                for s_l in samples_between(ic.lo, ic.hi, cuts):
                    yield s_j, c, s_l

    def samples_3d(self, b1: int) -> Iterable[tuple[Fraction, int, Fraction, int, Fraction]]:
        """(s1, b2, s2, b3, s3): a sample of every cell of three other robots' arrangement, s1 in b1."""
        for b2 in range(self.geo.m):
            for b3 in range(self.geo.m):
                for s1, s2, s3 in self.box_samples_3d(b1, b2, b3):
                    yield s1, b2, s2, b3, s3

    def box_samples_2d(self, b: int, c: int) -> Iterable[tuple[Fraction, Fraction]]:
        """(s_b, s_c): a sample of every cell of two robots' arrangement in the box b x c."""
        geo, ev = self.geo, self.ev
        ib, ic = ev.intervals[b], ev.intervals[c]
        maps = geo.curves(b, c)
        crit = [*geo.constants(b), *coincidences(maps, [Quad(ic.lo), Quad(ic.hi), *geo.constants(c)])]
        crit = sorted_unique(q for q in crit if Quad(ib.lo) < q < Quad(ib.hi))
        base = geo.constants(c)
        for s_b in samples_between(ib.lo, ib.hi, crit):
            cuts = base
            if maps:
                values = [Quad(v) for v in (f(s_b) for f in maps if f.b0 + f.b1 * s_b != 0) if ic.lo < v < ic.hi]
                if values:
                    cuts = sorted_unique([*base, *values])
            for s_c in samples_between(ic.lo, ic.hi, cuts):
                yield s_b, s_c

    def box_samples_3d(self, b1: int, b2: int, b3: int) -> Iterable[tuple[Fraction, Fraction, Fraction]]:
        """(s1, s2, s3): a sample of every cell of three robots' arrangement in the box b1 x b2 x b3.

        Within a piece of s1 between the box's critical values (its curves, the lines the robot
        in b1 induces on it, their coincidences, b1's own cut points) the slice at s1 has the
        same cells, so one s1 per piece suffices.
        """
        geo, ev = self.geo, self.ev
        iv1 = ev.intervals[b1]
        lo1, hi1 = Quad(iv1.lo), Quad(iv1.hi)
        fixed2 = [Quad(ev.intervals[b2].lo), Quad(ev.intervals[b2].hi), *geo.constants(b2)]
        fixed3 = [Quad(ev.intervals[b3].lo), Quad(ev.intervals[b3].hi), *geo.constants(b3)]
        maps = geo.curves(b2, b3)
        dyn2, dyn3 = geo.curves(b1, b2), geo.curves(b1, b3)
        crit = list(geo.constants(b1))
        if dyn3:
            crit.extend(coincidences(dyn3, fixed3))
        box_fix = [*fixed2, *coincidences(maps, fixed3)]
        box_dyn = [*dyn2, *(g.inverse().after(h) for g in maps for h in dyn3)]
        if box_dyn:
            crit.extend(coincidences(box_dyn, box_fix))
        crit = sorted_unique(q for q in crit if lo1 < q < hi1)
        for s1 in samples_between(iv1.lo, iv1.hi, crit):
            for _, b2_, s2, b3_, s3 in self._box_slice(s1, b2, b3, maps, dyn2, dyn3):
                yield s1, s2, s3

    def _box_slice(self, s1, b2: int, b3: int, maps, dyn2, dyn3):
        """Samples of the (b2, b3) box's cells with the robot in b1 fixed at s1."""
        geo, ev = self.geo, self.ev
        i2, i3 = ev.intervals[b2], ev.intervals[b3]
        v2 = [Quad(f(s1)) for f in dyn2 if f.b0 + f.b1 * s1 != 0]
        v2 = [q for q in v2 if i2.lo < q.a < i2.hi]
        v3 = [Quad(f(s1)) for f in dyn3 if f.b0 + f.b1 * s1 != 0]
        v3 = [q for q in v3 if i3.lo < q.a < i3.hi]
        ends3 = [Quad(i3.lo), Quad(i3.hi), *geo.constants(b3), *v3]
        crit = [*geo.constants(b2), *v2, *coincidences(maps, ends3)]
        crit = sorted_unique(q for q in crit if Quad(i2.lo) < q < Quad(i2.hi))
        base3 = sorted_unique([*geo.constants(b3), *v3])
        for s2 in samples_between(i2.lo, i2.hi, crit):
            cuts = base3
            if maps:
                values = [f(s2) for f in maps if f.b0 + f.b1 * s2 != 0]
                values = [Quad(v) for v in values if i3.lo < v < i3.hi]
                if values:
                    cuts = sorted_unique([*base3, *values])
            for s3 in samples_between(i3.lo, i3.hi, cuts):
                yield s1, b2, s2, b3, s3

    def samples_of_others(self, b: int) -> Iterable[tuple[tuple[int, Fraction], ...]]:
        """Samples of every cell of the k-1 other robots' arrangement, the first of them in b."""
        if self.k == 2:
            for s in self.samples_1d(b):
                yield ((b, s),)
        elif self.k == 3:
            for s_j, c, s_l in self.samples_2d(b):
                yield ((b, s_j), (c, s_l))
        else:
            for s1, b2, s2, b3, s3 in self.samples_3d(b):
                yield ((b, s1), (b2, s2), (b3, s3))

    def swap_bits(self, a: int, b: int, bits: int) -> int:
        """Bits of the pair seen from the other robot: comparisons of (a, b) as those of (b, a)."""
        key = (a, b, bits)
        hit = self._swapped.get(key)
        if hit is None:
            back = {(c.first, c.second): n for n, c in enumerate(self.geo.comps(b, a))}
            hit = 0
            for n, c in enumerate(self.geo.comps(a, b)):
                if not (bits >> n) & 1:
                    hit |= 1 << back[(c.second, c.first)]
            self._swapped[key] = hit
        return hit

    def permute_key(self, key: Key, perm: Sequence[int]) -> Key:
        """The state with robot i's role given to robot perm[i]."""
        k = self.k
        old = key[:k]
        inv = [0] * k
        for i, p in enumerate(perm):
            inv[p] = i
        intervals = [old[inv[p]] for p in range(k)]
        bits = []
        for p, q in self.slots:
            i, j = inv[p], inv[q]
            if i < j:
                bits.append(key[k + self.slot_index[(i, j)]])
            else:
                bits.append(self.swap_bits(old[j], old[i], key[k + self.slot_index[(j, i)]]))
        return (*intervals, *bits)

    def run(self, movers: Sequence[int] | None = None, progress: Callable[[int], None] | None = None) -> Space:
        """Walk the robots in ``movers`` from every cell of the others.

        By default robot 0 walks and the other robots' moves are its moves with the robots'
        roles exchanged (all robots are alike), which the tests check against direct walks.
        """
        k = self.k
        for m in ([0] if movers is None else movers):
            others = [o for o in range(k) if o != m]
            if k == 1:
                self.walk(m, {})
                continue
            for b in range(self.geo.m):
                for sample in self.samples_of_others(b):
                    self.walk(m, dict(zip(others, sample)))
                if progress:
                    progress(1)
        if movers is None and k > 1:
            rows = _unique_rows(self.space.walked_rows(), len(self.space.keys))
            index = self.space.index
            for m in range(1, k):
                perm = list(range(k))
                perm[0], perm[m] = m, 0
                mapped = np.fromiter((index[self.permute_key(key, perm)] for key in self.space.keys), dtype=np.int64, count=len(self.space.keys))
                moved = np.stack([mapped[rows[:, 0]], rows[:, 1] + 2 * m, mapped[rows[:, 2]]], axis=1)
                self.space.extra.append(moved)
                if self.recorder is not None:
                    self.recorder.add_permuted(k, m, mapped)
        return self.space
