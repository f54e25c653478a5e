"""Atomic propositions of a configuration, from the pockets its robots cannot see.

Each window of a robot cuts P along a chord; the side away from the robot is a pocket, and
the robot sees exactly P minus its pockets. Two robots see each other iff neither stands on
the other's pocket arcs; P is covered iff no choice of one pocket per robot has a common
interior point. Chord sides in a simple polygon behave like half-planes (two chords cross at
most once), so a common point exists iff every pair and every triple of the chosen pockets
meet (Helly); a pair meets iff their boundary arcs overlap, a triple of pairwise crossing
chords meets unless their small triangle lies outside all three pockets.
"""
from __future__ import annotations

from fractions import Fraction
from itertools import product
from typing import NamedTuple, Sequence

from gmpy2 import mpq

from lts2smv.abstraction.events import Events
from lts2smv.geometry.predicates import Point

Arc = tuple[Fraction, Fraction]  # clockwise from start to end, boundary coordinate edge + t


class Chord(NamedTuple):
    arc: Arc
    ends: tuple[Point, Point]  # the points at arc[0] and arc[1]


def _inside(x: Fraction, arc: Arc) -> bool:
    s, e = arc
    return s < x < e if s < e else (x > s or x < e)


def _linear_pieces(arc: Arc, total: Fraction) -> list[Arc]:
    s, e = arc
    return [(s, e)] if s < e else [(s, total), (0, e)]


def _overlap(p: Arc, q: Arc) -> bool:
    return p[0] == q[0] or _inside(p[0], q) or _inside(q[0], p)


def _common(arcs: Sequence[Arc], total: Fraction) -> bool:
    pieces = _linear_pieces(arcs[0], total)
    for arc in arcs[1:]:
        other = _linear_pieces(arc, total)
        pieces = [(max(a, c), min(b, d)) for a, b in pieces for c, d in other if max(a, c) < min(b, d)]
        if not pieces:
            return False
    return True


def robot_chords(ev: Events, interval: int, t: Fraction) -> list[Chord]:
    """The pockets of a robot at parameter t of ``interval``, as chords with boundary arcs."""
    iv = ev.intervals[interval]
    here = iv.edge + t
    out = []
    movers = ev.movers[interval]
    for pocket in ev.pockets[interval]:
        start = Fraction(pocket.pivot)
        p_start = ev.vertices[pocket.pivot]
        if pocket.mover >= 0:
            mv = movers[pocket.mover]
            u = mv.map(t)
            end = mv.edge + u
            p_end = ev.point_at(mv.edge, u)
        else:
            e, u = pocket.fixed
            end = e + u
            p_end = ev.point_at(e, u)
        if _inside(here, (start, end)):
            out.append(Chord((end, start), (p_end, p_start)))
        else:
            out.append(Chord((start, end), (p_start, p_end)))
    return out


def sees_robot(chords_of_i: Sequence[Chord], position_j: Fraction) -> bool:
    return not any(_inside(position_j, c.arc) for c in chords_of_i)


def _triangle_inside(a: Chord, b: Chord, c: Chord) -> int:
    """Pairwise crossing chords: in how many of the three pockets their small triangle lies.

    0: the pockets share no point; 3: they share the triangle. Either flips when the three
    lines pass through one point. 1 or 2: they share a point whatever the triangle does.

    The corner on chord u (its crossing with v) lies in w's pocket iff it is on the pocket's side of
    u's crossing with w: before it along u if u starts inside w's arc, else after it. Both are
    parameters along u, ``cross(v.p - u.p, dv) / cross(du, dv)``; the six numerators and three
    denominators are shared and compared by cross-multiplying, with no division (the labels' innermost step).
    """
    (apx, apy), (aex, aey) = a.ends
    (bpx, bpy), (bex, bey) = b.ends
    (cpx, cpy), (cex, cey) = c.ends
    adx, ady, bdx, bdy, cdx, cdy = aex - apx, aey - apy, bex - bpx, bey - bpy, cex - cpx, cey - cpy
    d_ab, d_bc, d_ca = adx * bdy - ady * bdx, bdx * cdy - bdy * cdx, cdx * ady - cdy * adx
    abx, aby, bcx, bcy, cax, cay = bpx - apx, bpy - apy, cpx - bpx, cpy - bpy, apx - cpx, apy - cpy
    # corner on a (crossing b) against a's crossing with c; on b (c) against b's with a; on c (a) against c's with b
    return (_beyond(abx * bdy - aby * bdx, d_ab, cax * cdy - cay * cdx, d_ca, _inside(a.arc[0], c.arc))
            + _beyond(bcx * cdy - bcy * cdx, d_bc, abx * ady - aby * adx, d_ab, _inside(b.arc[0], a.arc))
            + _beyond(cax * ady - cay * adx, d_ca, bcx * bdy - bcy * bdx, d_bc, _inside(c.arc[0], b.arc)))


def _beyond(n, d, m, e, below: bool) -> bool:
    """n/d < m/e if ``below``, else n/d > m/e (d, e nonzero): the sign of n e - m d, times d e's."""
    v = n * e - m * d
    if (d > 0) != (e > 0):
        v = -v
    return v < 0 if below else v > 0


def _triple_meets(a: Chord, b: Chord, c: Chord) -> bool:
    """Pairwise crossing chords: do their three pockets share an interior point?"""
    return _triangle_inside(a, b, c) > 0


def covered(chords: Sequence[Sequence[Chord]], total: Fraction) -> bool:
    """Whether the robots with these pockets see all of P together."""
    if any(not cs for cs in chords):
        return True
    k = len(chords)
    for choice in product(*chords):
        if not all(_overlap(choice[i].arc, choice[j].arc) for i in range(k) for j in range(i + 1, k)):
            continue
        if k <= 2:
            return False
        ok = True
        for i in range(k):
            for j in range(i + 1, k):
                for l in range(j + 1, k):
                    trio = (choice[i], choice[j], choice[l])
                    if not _common([c.arc for c in trio], total) and not _triple_meets(*trio):
                        ok = False
        if ok:
            return False
    return True


def see_graph_connected(k: int, see: dict[tuple[int, int], bool]) -> bool:
    reached = {0}
    frontier = [0]
    while frontier:
        i = frontier.pop()
        for j in range(k):
            if j not in reached and see[(min(i, j), max(i, j))]:
                reached.add(j)
                frontier.append(j)
    return len(reached) == k


class Labels(NamedTuple):
    see: dict[tuple[int, int], bool]
    connectivity: bool
    covering: bool
    unsure: tuple = ()  # windows (robot, pivot) of triples that can turn concurrent in this state


def _window_line(ev: Events, interval: int, pocket_index: int, t) -> tuple:
    """Homogeneous coefficients of the line through a robot (at t) and a pocket's pivot."""
    iv = ev.intervals[interval]
    r = ev.point_at(iv.edge, t)
    p = ev.vertices[ev.pockets[interval][pocket_index].pivot]
    return (p.y - r.y, r.x - p.x, p.x * r.y - p.y * r.x)


def _det3(l1, l2, l3):
    return (
        l1[0] * (l2[1] * l3[2] - l2[2] * l3[1])
        - l1[1] * (l2[0] * l3[2] - l2[2] * l3[0])
        + l1[2] * (l2[0] * l3[1] - l2[1] * l3[0])
    )


def configuration_labels(ev: Events, intervals: Sequence[int], params: Sequence[Fraction]) -> Labels:
    k = len(intervals)
    chords = [robot_chords(ev, a, t) for a, t in zip(intervals, params)]
    where = [ev.intervals[a].edge + t for a, t in zip(intervals, params)]
    see = {(i, j): sees_robot(chords[i], where[j]) for i in range(k) for j in range(i + 1, k)}
    return Labels(see, see_graph_connected(k, see), covered(chords, Fraction(ev.n)))


def _chord_points(ev: Events, interval: int, t: Fraction, pocket_index: int, arc: Arc) -> tuple[Point, Point]:
    """End points of a pocket's chord, in the order of its arc."""
    pocket = ev.pockets[interval][pocket_index]
    p_start = ev.vertices[pocket.pivot]
    if pocket.mover >= 0:
        mv = ev.movers[interval][pocket.mover]
        p_end = ev.point_at(mv.edge, mv.map(t))
    else:
        p_end = ev.point_at(*pocket.fixed)
    return (p_start, p_end) if arc[0] == pocket.pivot else (p_end, p_start)


def three_choices(m01, m02, m12) -> list[tuple[int, int, int]]:
    """Pocket triples (x, y, z) of three robots whose pockets meet pairwise, in a fixed order."""
    return [(x, y, z) for x, y in m01 for (y2, z) in m12 if y2 == y and (x, z) in m02]


class StateLabeler:
    """Labels of many states: pair facts are cached per pair cell (intervals and pair bits).

    Whether two robots see each other and which of their pockets meet depends only on the
    order of their points, i.e. on the pair cell; only triples of pairwise crossing chords
    need the state's own witness geometry.
    """

    def __init__(self, ev: Events, k: int):
        self.ev = ev
        self.k = k
        self.total = mpq(ev.n)  # gmpy2 rationals: the arcs are mpq, so comparisons stay in C
        self.slots = [(i, j) for i in range(k) for j in range(i + 1, k)]
        self._pairs: dict = {}
        self._has_pockets = [bool(p) for p in ev.pockets]
        self._concurrency: dict = {}
        self._arc_cache: dict = {}

    def _pair(self, a: int, b: int, bits: int, t: Fraction, s: Fraction) -> tuple[bool, frozenset]:
        key = (a, b, bits)
        hit = self._pairs.get(key)
        if hit is None:
            ai, aj = self._arcs(a, t), self._arcs(b, s)
            where_j = self.ev.intervals[b].edge + s
            see = not any(_inside(where_j, arc) for arc in ai)
            meet = frozenset((x, y) for x, p in enumerate(ai) for y, q in enumerate(aj) if _overlap(p, q))
            hit = (see, meet)
            self._pairs[key] = hit
        return hit

    def labels(self, intervals: Sequence[int], params: Sequence[Fraction], bits: Sequence[int]) -> Labels:
        k = self.k
        see = {}
        meets = {}
        for n, (i, j) in enumerate(self.slots):
            see[(i, j)], meets[(i, j)] = self._pair(intervals[i], intervals[j], bits[n], params[i], params[j])
        covering, unsure = self._covering(intervals, params, meets)
        return Labels(see, see_graph_connected(k, see), covering, unsure)

    def concurrency_can_change(self, intervals: Sequence[int], pockets: Sequence[int]) -> bool:
        """Whether three robots' windows can become concurrent while each stays in its interval.

        The concurrency determinant of three lines, each through a fixed pivot and a robot
        moving linearly along its edge, is multilinear in the robots' edge parameters, so its
        extremes over the box of intervals are at the box's corners: equal strict signs at all
        eight corners prove the triple's triangle keeps its orientation in the whole box.
        """
        key = (tuple(intervals), tuple(pockets))
        hit = self._concurrency.get(key)
        if hit is None:
            ends = [(self.ev.intervals[a].lo, self.ev.intervals[a].hi) for a in intervals]
            signs = set()
            for t0 in ends[0]:
                l0 = _window_line(self.ev, intervals[0], pockets[0], t0)
                for t1 in ends[1]:
                    l1 = _window_line(self.ev, intervals[1], pockets[1], t1)
                    for t2 in ends[2]:
                        d = _det3(l0, l1, _window_line(self.ev, intervals[2], pockets[2], t2))
                        signs.add((d > 0) - (d < 0))
            hit = len(signs) != 1 or 0 in signs
            self._concurrency[key] = hit
        return hit

    def _arcs(self, a: int, t: Fraction) -> list[Arc]:
        """Pocket arcs of a robot in interval a at parameter t (no points computed), cached."""
        hit = self._arc_cache.get((a, t))
        if hit is None:
            if len(self._arc_cache) > 300_000:
                self._arc_cache.clear()
            hit = self._arc_cache[(a, t)] = self._arcs_at(a, t)
        return hit

    def _arcs_at(self, a: int, t: Fraction) -> list[Arc]:
        iv = self.ev.intervals[a]
        here = iv.edge + t
        movers = self.ev.movers[a]
        out = []
        for pocket in self.ev.pockets[a]:
            start = pocket.pivot
            if pocket.mover >= 0:
                mv = movers[pocket.mover]
                end = mv.edge + mv.map(t)
            else:
                end = mpq(pocket.fixed[0] + pocket.fixed[1])
            out.append((end, start) if _inside(here, (start, end)) else (start, end))
        return out

    def _covering(self, intervals, params, meets, choices=None) -> tuple[bool, tuple]:
        """Covering, and the window triples whose concurrency could change it in this state.

        ``choices`` (three robots): the pairwise meeting pocket triples, if already known from ``meets``.
        """
        if not all(self._has_pockets[a] for a in intervals):
            return True, ()
        k = self.k
        if k == 1:
            return False, ()
        if k == 2:
            return not meets[(0, 1)], ()
        if k > 3:
            return self._covering_many(intervals, params, meets)
        if choices is None:
            choices = three_choices(meets[(0, 1)], meets[(0, 2)], meets[(1, 2)])
        if not choices:
            return True, ()
        arcs = [self._arcs(a, t) for a, t in zip(intervals, params)]
        unsure = []
        for x, y, z in choices:
            trio_arcs = (arcs[0][x], arcs[1][y], arcs[2][z])
            if _common(trio_arcs, self.total):
                return False, ()
            trio = tuple(
                Chord(arc, _chord_points(self.ev, intervals[r], params[r], idx, arc))
                for r, (idx, arc) in enumerate(zip((x, y, z), trio_arcs))
            )
            inside = _triangle_inside(*trio)
            if inside in (1, 2):
                return False, ()
            if self.concurrency_can_change(intervals, (x, y, z)):
                unsure.append(tuple((r, self.ev.pockets[intervals[r]][idx].pivot) for r, idx in enumerate((x, y, z))))
            elif inside == 3:
                return False, ()
        if unsure:
            return True, tuple(unsure)
        return True, ()

    def _triple(self, robots, pockets, intervals, params, arcs) -> str:
        """Whether three chosen pockets share a point: "meet", "no", or "unsure" (can turn)."""
        trio_arcs = tuple(arcs[r][x] for r, x in zip(robots, pockets))
        if _common(trio_arcs, self.total):
            return "meet"
        trio = tuple(
            Chord(arc, _chord_points(self.ev, intervals[r], params[r], x, arc))
            for r, x, arc in zip(robots, pockets, trio_arcs)
        )
        inside = _triangle_inside(*trio)
        if inside in (1, 2):
            return "meet"
        if self.concurrency_can_change([intervals[r] for r in robots], pockets):
            return "unsure"
        return "meet" if inside == 3 else "no"

    def _covering_many(self, intervals, params, meets) -> tuple[bool, tuple]:
        """Covering of four or more robots: a choice of pairwise meeting pockets, one per robot,
        shares a point iff every three of them do (Helly, as in ``covered``)."""
        k = self.k
        arcs = [self._arcs(a, t) for a, t in zip(intervals, params)]
        triples = [(i, j, l) for i in range(k) for j in range(i + 1, k) for l in range(j + 1, k)]
        status: dict = {}
        unsure: dict = {}  # undecided triples of the choices no decided triple rules out, in order found

        def verdict(choice) -> bool:
            """True when this choice's pockets share a point; records undecided triples."""
            open_triples = []
            for rs in triples:
                key = (rs, tuple(choice[r] for r in rs))
                hit = status.get(key)
                if hit is None:
                    hit = status[key] = self._triple(rs, key[1], intervals, params, arcs)
                if hit == "no":
                    return False
                if hit == "unsure":
                    open_triples.append(key)
            if not open_triples:
                return True
            for rs, pockets in open_triples:  # every one: the choice meets iff all of them do
                unsure.setdefault(tuple((r, self.ev.pockets[intervals[r]][x].pivot) for r, x in zip(rs, pockets)))
            return False

        def search(choice: tuple) -> bool:
            r = len(choice)
            if r == k:
                return verdict(choice)
            for x in range(len(arcs[r])):
                if all((choice[i], x) in meets[(i, r)] for i in range(r)) and search(choice + (x,)):
                    return True
            return False

        try:
            met = search(())
        finally:
            del search  # it calls itself: a cycle (with this labeler in it) that only the collector frees
        if met:
            return False, ()
        return True, tuple(unsure)  # the dict's keys
