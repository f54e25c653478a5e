"""Walking one robot once round the boundary with the others fixed: its arcs and its moves.

Along the walk the robot's state changes where one of its movers passes one of a fixed robot's
movers (a threshold) or where it crosses into the next interval; consecutive arcs are moves.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.space import Key, Space, pair_slots
from lts2smv.system import MAX_ROBOTS

Fixed = dict[int, tuple[int, Fraction]]


@dataclass
class _Frame:
    """One walk's scratch: robot m walking, the full configuration it is part of, the fixed bits."""

    m: int
    intervals: list[int]
    params: list[Fraction]
    base: list[int]


class RobotWalk:
    """Pair bits of configurations and the walks of one robot, recorded into ``space``."""

    def __init__(self, events: Events, k: int, geometry: Geometry | None = None):
        if not 1 <= k <= MAX_ROBOTS:
            raise ValueError(f"exact enumeration is implemented for 1 to {MAX_ROBOTS} robots")
        self.geo = geometry if geometry is not None else Geometry(events)
        self.ev = events
        self.k = k
        self.slots = pair_slots(k)
        self.slot_index = {s: n for n, s in enumerate(self.slots)}
        self.space = Space(events, k)
        self._thresholds: dict = {}
        self._walked: dict = {}  # (mover, fixed intervals, fixed bits) -> the ids of its quiet states, once walked
        self._arcs: dict = {}  # (mover, fixed intervals and bits, interval, its partners' parameters) -> (ids, samples) of its arcs
        self._arc_ids: dict = {}  # the same keys -> the ids only, for walks without a recorder
        self._joined: dict = {}  # mover -> (x, y) of its moves across interval ends recorded by walks without a recorder
        self._mids = [(iv.lo + iv.hi) / 2 for iv in events.intervals]  # each interval's quiet sample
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

    def fixed_bits(self, m: int, fixed: Fixed) -> list[int]:
        """Pair bits among the fixed robots (zero for the pairs involving m)."""
        base = [0] * len(self.slots)
        for n, (i, j) in enumerate(self.slots):
            if m not in (i, j):
                (bi, si), (bj, sj) = fixed[i], fixed[j]
                base[n] = self.pair_bits(bi, bj, si, sj)
        return base

    # -- thresholds and arcs -----------------------------------------------------------------
    def thresholds(self, a: int, b: int, s_o, first: bool, slot: int) -> tuple[int, list[tuple[object, int, int]]]:
        """Robot in a against a fixed robot in b at s_o: initial bits just above a's start, cuts.

        ``first`` tells whether the moving robot comes first in the pair (its movers are the
        comparisons' ``first``). Cuts are (parameter, slot, bit) where that comparison flips, the
        pair's ``slot`` carried along so that a walk sorts every partner's cuts at once.
        """
        key = (a, b, s_o, first, slot)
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
                cuts.append(((f.a0 - f.b0 * h) / (f.b1 * h - f.a1), slot, 1 << c))
            if after == first:
                bits |= 1 << c
        hit = (bits, cuts)
        if len(self._thresholds) > 1_000_000:
            self._thresholds.clear()
        self._thresholds[key] = hit
        return hit

    def interval_arcs(self, m: int, a: int, fixed: Fixed, base: list[int]) -> list[tuple[Fraction, list[int]]]:
        """Robot m inside interval a, others fixed: (sample parameter, pair bits) per arc, in order."""
        partners = self.geo.partner_sets[a]
        ends, bits = self._arc_bits(a, [placed for placed in self._placed(m, fixed) if placed[0] in partners], base)
        return [((ends[i] + ends[i + 1]) / 2, arc) for i, arc in enumerate(bits)]

    def _placed(self, m: int, fixed: Fixed) -> list[tuple[int, object, int, bool]]:
        """The fixed robots as (interval, parameter, slot of the pair with m, whether m comes first)."""
        return [(b, s_o, self.slot_index[(m, o) if m < o else (o, m)], m < o) for o, (b, s_o) in fixed.items()]

    def _arc_bits(self, a: int, partners: list[tuple[int, object, int, bool]], base: list[int]) -> tuple[list, list[list[int]]]:
        """The arcs of a as their ends (a's start, the distinct cuts, a's end) and each arc's pair bits:
        arc i lies between ends i and i + 1, and its sample is their middle."""
        iv = self.ev.intervals[a]
        bits_now = list(base)
        cuts: list[tuple[Fraction, int, int]] = []
        for b, s_o, slot, first in partners:
            bits, mine = self.thresholds(a, b, s_o, first, slot)
            bits_now[slot] |= bits
            cuts += mine
        if not cuts:
            return [iv.lo, iv.hi], [bits_now]
        cuts.sort()
        bounds, arcs = [iv.lo], [list(bits_now)]
        i, n = 0, len(cuts)
        while i < n:
            tau = cuts[i][0]
            while i < n and cuts[i][0] == tau:
                bits_now[cuts[i][1]] ^= cuts[i][2]
                i += 1
            bounds.append(tau)
            arcs.append(list(bits_now))
        bounds.append(iv.hi)
        return bounds, arcs

    def cut_points(self, m: int, a: int, fixed: Fixed) -> list[Fraction]:
        """Sorted distinct parameters in interval a where robot m's sequence changes, others fixed."""
        partners = self.geo.partner_sets[a]
        return sorted({cut[0] for b, s_o, slot, first in self._placed(m, fixed) if b in partners
                       for cut in self.thresholds(a, b, s_o, first, slot)[1]})

    # -- one walk ----------------------------------------------------------------------------
    def walk(self, m: int, fixed: Fixed, only: set[int] | None = None, within: frozenset[int] | None = None) -> None:
        """Move robot m once round the boundary with the others fixed; record arcs and moves.

        Intervals where m meets none of the others give one arc each and the same states for
        every sample of the others' state, so they are recorded once per such state.
        ``only`` (a set of intervals) walks just those: their arcs, the moves inside them and across
        their ends, and the states just beyond those ends (``_walk_near``).
        ``within`` (a set of intervals) keeps the full walk's states in those intervals and the moves
        between two of them, recorded in the full walk's order, memos included: a recorder that
        wants only the moves with an end in a set F misses nothing when ``within`` holds F and
        F's neighbours (each other move has no end in F).
        """
        intervals = [0] * self.k
        params = [Fraction(0)] * self.k
        for o, (b, s_o) in fixed.items():
            intervals[o], params[o] = b, s_o
        frame = _Frame(m, intervals, params, self.fixed_bits(m, fixed))
        active = set()
        for b, _ in fixed.values():
            active.update(self.geo.partners[b])
        if only is not None:
            self._walk_near(frame, active, fixed, only)
            return
        core = (m, *(intervals[o] for o in sorted(fixed)), *frame.base)
        quiet = self._walked.get((core, within))
        if quiet is None:
            quiet = self._walked[(core, within)] = self._walk_quiet(frame, active, within)
        if self.recorder is None:
            self._walk_plain(frame, fixed, quiet, core)
            return
        arcs_of, samples_of = self._walk_active(frame, active if within is None else active & within, fixed, core)
        self._join(frame, arcs_of, samples_of, quiet)

    def _link(self, frame: _Frame, x: int, y: int, before=None, after=None, crossing=None) -> None:
        """Record the clockwise move x -> y of robot m and its counter-clockwise reverse."""
        space, m = self.space, frame.m
        space.src.append(x); space.act.append(2 * m); space.dst.append(y)
        space.src.append(y); space.act.append(2 * m + 1); space.dst.append(x)
        if self.recorder is not None:
            self.recorder.link(m, frame.intervals, frame.params, x, y, before, after, crossing)

    def _at_quiet(self, frame: _Frame, a: int, quiet: list[int]) -> int:
        """The state with robot m at the middle of interval a, where it meets none of the others: made by
        this fixed configuration's quiet walk, so looked up, not added."""
        frame.intervals[frame.m] = a
        frame.params[frame.m] = self._mids[a]
        return quiet[a]

    def _mid(self, a: int) -> tuple[int, Fraction]:
        return (a, self._mids[a])

    def _end(self, a: int) -> tuple[int, Fraction]:
        iv = self.ev.intervals[a]
        return (iv.edge, iv.hi)

    def _walk_quiet(self, frame: _Frame, active: set, within: frozenset[int] | None = None) -> list[int]:
        """States and moves between consecutive intervals where m meets none of the others (of ``within``
        if given); their ids, -1 elsewhere."""
        count, m = len(self.ev.intervals), frame.m
        free = [a for a in range(count) if a not in active and (within is None or a in within)]
        mids = [self._mids[a] for a in free]
        ids = [-1] * count
        for a, sid in zip(free, self.space.add_along([*frame.intervals, *frame.base], frame.params, m, free, mids)):
            ids[a] = sid
        if free:  # the frame as the last quiet state left it
            frame.intervals[m], frame.params[m] = free[-1], mids[-1]
        if self._records([i for i in ids if i >= 0]):
            for a in range(count):
                nxt = (a + 1) % count
                if ids[a] >= 0 and ids[nxt] >= 0 and a != nxt:
                    self._link(frame, ids[a], ids[nxt], self._mid(a), self._mid(nxt), self._end(a))
            return ids
        self._rows(frame.m, ((ids[a], ids[(a + 1) % count]) for a in range(count if count > 1 else 0)))
        return ids

    def _records(self, ids: list[int]) -> bool:
        """Whether the recorder wants the moves between these states (a hook may ignore them: ``ignores``)."""
        recorder = self.recorder
        return recorder is not None and not (hasattr(recorder, "ignores") and recorder.ignores(ids))

    def _rows(self, m: int, pairs) -> None:
        """The rows ``_link`` records for the moves x -> y of ``pairs`` (ids < 0 skipped), without the recorder."""
        space, cw, ccw = self.space, 2 * m, 2 * m + 1
        src, act, dst = space.src.append, space.act.append, space.dst.append
        for x, y in pairs:
            if x >= 0 and y >= 0:
                src(x); act(cw); dst(y)
                src(y); act(ccw); dst(x)

    def _walk_active(self, frame: _Frame, active: set, fixed: Fixed, core: tuple) -> tuple[dict, dict]:
        """Arcs and moves inside the intervals where m meets a fixed robot: ids and samples per interval."""
        m = frame.m
        arcs_of: dict[int, list[int]] = {}
        samples_of: dict[int, list[Fraction]] = {}
        recorder = self.recorder
        memo = self._arcs if hasattr(recorder, "ignores") else None
        for a in sorted(active):
            frame.intervals[m] = a
            if memo is not None:
                # The arcs of a depend on the fixed robots' intervals and bits and on the parameters of
                # a's partners only; met before, its states exist and its moves are recorded already.
                # A recorder that ignores the moves between those states (``ignores``) misses nothing.
                partners = self.geo.partner_sets[a]
                seen = (core, a, *[s for b, s in fixed.values() if b in partners])
                hit = memo.get(seen)
                if hit is not None and recorder.ignores(hit[0]):
                    arcs_of[a], samples_of[a] = hit
                    continue
            ids, ts = self._arc_states(frame, a, fixed)
            self._link_inside(frame, a, fixed, ids, ts)
            arcs_of[a] = ids
            samples_of[a] = ts
            if memo is not None:
                if len(memo) > 1_000_000:
                    memo.clear()
                memo[seen] = (ids, ts)
        return arcs_of, samples_of

    def _walk_plain(self, frame: _Frame, fixed: Fixed, quiet: list[int], core: tuple) -> None:
        """``_walk_active`` and ``_join`` without a recorder: the same states added in the same order and
        the same moves, as rows only (their order is not kept: rows are made distinct by sorting)."""
        m, count = frame.m, len(self.ev.intervals)
        memo, partners_of, space = self._arc_ids, self.geo.partners, self.space
        intervals, base = frame.intervals, frame.base
        before, after = tuple(frame.params[:m]), tuple(frame.params[m + 1:])
        near: dict[int, tuple[list, list]] = {}  # active interval -> its partners' parameters, and the partners
        for placed in self._placed(m, fixed):
            for a in partners_of[placed[0]]:
                hit = near.get(a)
                if hit is None:
                    near[a] = ([placed[1]], [placed])
                else:
                    hit[0].append(placed[1])
                    hit[1].append(placed)
        arcs_of: dict[int, list[int]] = {}
        xs: list[int] = []
        ys: list[int] = []
        for a in sorted(near):
            params, partners = near[a]
            # The arcs of a depend on the fixed robots' intervals and bits and on the parameters of a's
            # partners only; met before, its states exist and its moves are recorded already.
            seen = (core, a, *params)
            hit = memo.get(seen)
            if hit is None:
                intervals[m] = a
                ids = space.add_arcs(intervals, before, after, *self._arc_bits(a, partners, base))
                xs += ids[:-1]
                ys += ids[1:]
                if len(memo) > 1_000_000:
                    memo.clear()
                hit = memo[seen] = ids
            arcs_of[a] = hit
        # A move across an interval end is made again by most walks of the same fixed intervals (shard 24 of
        # (d) with four robots: 37.9 M rows for 2.3 M distinct), so each is recorded once per mover.
        joined = self._joined.setdefault(m, set())
        if len(joined) > 4_000_000:
            joined.clear()
        for a, ids in arcs_of.items():
            nxt = a + 1 if a + 1 < count else 0
            following = arcs_of.get(nxt)
            y = following[0] if following is not None else quiet[nxt]
            if y >= 0:
                pair = (ids[-1], y)
                if pair not in joined:
                    joined.add(pair)
                    xs.append(ids[-1])
                    ys.append(y)
            prev = a - 1 if a else count - 1
            if prev not in arcs_of and quiet[prev] >= 0:
                pair = (quiet[prev], ids[0])
                if pair not in joined:
                    joined.add(pair)
                    xs.append(quiet[prev])
                    ys.append(ids[0])
        n = len(xs)
        space.src.extend(xs); space.src.extend(ys)
        space.act.extend([2 * m] * n); space.act.extend([2 * m + 1] * n)
        space.dst.extend(ys); space.dst.extend(xs)

    def _join(self, frame: _Frame, arcs_of: dict, samples_of: dict, quiet: list[int]) -> None:
        """Moves across the ends of the active intervals, to the next arc or quiet interval (``quiet``: their
        ids); a neighbour that is neither (outside the walk's ``within``) is not joined."""
        count = len(self.ev.intervals)
        for a, ids in arcs_of.items():
            nxt = (a + 1) % count
            following = arcs_of.get(nxt)
            last = (a, samples_of[a][-1])
            if following is not None:
                self._link(frame, ids[-1], following[0], last, (nxt, samples_of[nxt][0]), self._end(a))
            elif quiet[nxt] >= 0:
                self._link(frame, ids[-1], self._at_quiet(frame, nxt, quiet), last, self._mid(nxt), self._end(a))
            prev = (a - 1) % count
            if prev not in arcs_of and quiet[prev] >= 0:
                self._link(frame, self._at_quiet(frame, prev, quiet), ids[0], self._mid(prev), (a, samples_of[a][0]), self._end(prev))

    def _walk_near(self, frame: _Frame, active: set, fixed: Fixed, only: set[int]) -> None:
        """The part of a walk at the intervals ``only``: arcs and moves inside them, the moves across
        their two ends (as ``_join`` and ``_walk_quiet`` record them) and the states beyond those ends.

        The neighbours' own moves are not recorded and nothing is memoised (``_walked``, ``_arcs``):
        a later full walk still records everything.
        """
        count, m, space = len(self.ev.intervals), frame.m, self.space
        ends = sorted({e for a in only for e in ((a - 1) % count, a)})  # the end of e leads into e + 1
        near = sorted({b for e in ends for b in (e, (e + 1) % count)})
        free = [b for b in near if b not in active]
        quiet = dict(zip(free, space.add_along([*frame.intervals, *frame.base], frame.params, m, free,
                                               [self._mids[b] for b in free])))
        arcs: dict[int, tuple[list[int], list[Fraction]]] = {}
        for a in near:
            if a not in active:
                continue
            frame.intervals[m] = a
            arcs[a] = ids, ts = self._arc_states(frame, a, fixed)
            if a in only:
                self._link_inside(frame, a, fixed, ids, ts)

        def at(b: int, last: bool) -> tuple[int, tuple[int, Fraction]]:
            if b not in arcs:
                return quiet[b], self._mid(b)
            ids, ts = arcs[b]
            return (ids[-1], (b, ts[-1])) if last else (ids[0], (b, ts[0]))

        for e in ends:
            nxt = (e + 1) % count
            if nxt == e and e not in arcs:
                continue  # one quiet interval: no move
            (x, before), (y, after) = at(e, True), at(nxt, False)
            self._link(frame, x, y, before, after, self._end(e))

    def _arc_states(self, frame: _Frame, a: int, fixed: Fixed) -> tuple[list[int], list[Fraction]]:
        """The ids and samples of m's arcs in the active interval a (``frame.intervals[m]`` is a)."""
        ids, ts = [], []
        for t, bits in self.interval_arcs(frame.m, a, fixed, frame.base):
            frame.params[frame.m] = t
            ids.append(self.space.add((*frame.intervals, *bits), tuple(frame.params)))
            ts.append(t)
        return ids, ts

    def _link_inside(self, frame: _Frame, a: int, fixed: Fixed, ids: list[int], ts: list[Fraction]) -> None:
        """The moves between consecutive arcs of interval a."""
        if self._records(ids):
            edge = self.ev.intervals[a].edge
            cuts = self.cut_points(frame.m, a, fixed)
            for n, (x, y) in enumerate(zip(ids, ids[1:])):
                self._link(frame, x, y, (a, ts[n]), (a, ts[n + 1]), (edge, cuts[n]))
        else:
            self._rows(frame.m, zip(ids, ids[1:]))
