"""One-robot event points I, the open intervals between them, and what a robot moves there.

Fixed points F = vertices and their projections; I = F plus projections of projections
(Lemma 2's proof). Inside one interval of I a robot's windows are the same, each of its
projections stays inside one gap of F, and its position there is a Mobius map of the
robot's edge parameter. That is all the later enumeration needs: it works on indices.
"""
from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import NamedTuple, Sequence

from gmpy2 import mpq

from lts2smv.geometry.predicates import Point, cross, lerp, orient, ray_shadow_end
from lts2smv.geometry.boundary import locate
from lts2smv.geometry.mobius import IDENTITY, Mobius
from lts2smv.system import RobotSystem
from lts2smv.geometry.windows import reflex_vertices, windows

Pos = tuple[int, Fraction]


class FixedPoint(NamedTuple):
    pos: Pos
    point: Point
    token: str


class Interval(NamedTuple):
    """Open interval number ``index`` of I: edge parameters (lo, hi) on ``edge``."""

    index: int
    edge: int
    lo: Fraction
    hi: Fraction
    gap: int


class Mover(NamedTuple):
    """A point that moves with the robot inside one interval: itself or a projection."""

    suffix: str  # "" for the robot itself, ">p{j}" for its projection through p_j
    pivot: int  # -1 for the robot itself
    gap: int
    edge: int
    map: Mobius  # robot edge parameter -> parameter on ``edge``
    lo: Fraction  # range of the map over the interval, lo < hi
    hi: Fraction


class Pocket(NamedTuple):
    """A window of a robot in an interval: pivot vertex, and its far end (a mover or a fixed point)."""

    pivot: int
    mover: int  # index into the interval's movers, or -1 when the end is the fixed point ``fixed``
    fixed: Pos | None  # where the shadow ends (before any run of the ray along an edge)


class Comparison(NamedTuple):
    """Order of mover ``first`` of one robot against mover ``second`` of another, same gap."""

    first: int
    second: int


def _token(labels: list[str]) -> str:
    vertices = sorted((l for l in labels if ">" not in l), key=lambda l: int(l[1:]))
    return "=".join(vertices + sorted(set(l for l in labels if ">" in l)))


@dataclass(frozen=True)
class Events:
    """The one-robot event structure of a polygon."""

    vertices: tuple[Point, ...]
    reflex: tuple[int, ...]
    fixed: tuple[FixedPoint, ...]
    events: tuple[Pos, ...]
    intervals: tuple[Interval, ...]
    movers: tuple[tuple[Mover, ...], ...]
    pockets: tuple[tuple[Pocket, ...], ...]

    @property
    def n(self) -> int:
        return len(self.vertices)

    def point_at(self, edge: int, t: Fraction) -> Point:
        return lerp(self.vertices[edge], self.vertices[(edge + 1) % self.n], t)

    def interval_of(self, pos: Pos) -> int | None:
        """Index of the open interval containing pos, None if pos is an event point."""
        i = bisect_right(self.events, pos)
        if i > 0 and self.events[i - 1] == pos:
            return None
        return (i - 1) % len(self.events)

    def event_name(self, pos: Pos) -> str:
        for f in self.fixed:
            if f.pos == pos:
                return f.token
        e, t = pos
        return f"a projection of a projection at edge p{e + 1}-p{(e + 1) % self.n + 1}, parameter {t}"

    @cached_property
    def comparisons(self) -> dict[tuple[int, int], tuple[Comparison, ...]]:
        """For intervals (a, b): the mover pairs whose order can change (same gap, ranges overlap)."""
        by_gap: dict[int, list[tuple[int, int]]] = {}
        for a, movers in enumerate(self.movers):
            for m, mv in enumerate(movers):
                by_gap.setdefault(mv.gap, []).append((a, m))
        out: dict[tuple[int, int], list[Comparison]] = {}
        for members in by_gap.values():
            for a, m in members:
                A = self.movers[a][m]
                for b, q in members:
                    B = self.movers[b][q]
                    if max(A.lo, B.lo) < min(A.hi, B.hi):
                        out.setdefault((a, b), []).append(Comparison(m, q))
        return {key: tuple(sorted(v)) for key, v in out.items()}


def _projection_map(vertices: Sequence[Point], edge: int, pivot: int, target: int) -> Mobius:
    n = len(vertices)
    a, b = vertices[edge], vertices[(edge + 1) % n]
    c, d = vertices[target], vertices[(target + 1) % n]
    p = vertices[pivot]
    return Mobius(cross(p - c, p - a), -cross(p - c, b - a), cross(d - c, p - a), -cross(d - c, b - a))


def compute_events(system: RobotSystem) -> Events:
    """Exact I, its intervals and each interval's movers for the system's polygon."""
    vertices = system.vertices
    reflex = reflex_vertices(vertices)
    fixed, events, event_set = _event_points(vertices, reflex)
    fixed_pos = [f.pos for f in fixed]
    intervals = []
    movers = []
    pockets = []
    m = len(events)
    for idx in range(m):
        e, lo = events[idx]
        ne, nt = events[(idx + 1) % m]
        hi = nt if ne == e else Fraction(1)
        gap = _gap_of(fixed_pos, (e, (lo + hi) / 2))
        intervals.append(Interval(idx, e, mpq(lo), mpq(hi), gap))
        here, mine = _interval_movers(vertices, reflex, fixed_pos, event_set, e, lo, hi, gap)
        movers.append(here)
        pockets.append(mine)
    return Events(tuple(vertices), reflex, fixed, events, tuple(intervals), tuple(movers), tuple(pockets))


def _event_points(vertices: Sequence[Point], reflex) -> tuple[tuple[FixedPoint, ...], tuple[Pos, ...], set[Pos]]:
    """The fixed points (vertices and their projections, with their tokens) and the sorted event points I."""
    labels: dict[Pos, list[str]] = {}
    points: dict[Pos, Point] = {}

    vertex_pos = {v: (i, Fraction(0)) for i, v in enumerate(vertices)}

    def add(p: Point, label: str) -> Pos:
        pos = vertex_pos.get(p) or locate(p, vertices)  # vertices by lookup: O(1), not a scan
        labels.setdefault(pos, []).append(label)
        points[pos] = p
        return pos

    for i, v in enumerate(vertices):
        add(v, f"p{i + 1}")
    vertex_projections: list[Point] = []
    for i, v in enumerate(vertices):
        for w in windows(v, vertices, reflex):
            add(w.end, f"p{i + 1}>p{w.pivot + 1}")
            vertex_projections.append(w.end)
    fixed = tuple(sorted(FixedPoint(pos, points[pos], _token(lbl)) for pos, lbl in labels.items()))
    event_set = {f.pos for f in fixed}
    for x in vertex_projections:
        if x in vertices:
            continue
        for w in windows(x, vertices, reflex):
            event_set.add(locate(w.end, vertices))
    return fixed, tuple(sorted(event_set)), event_set


def _gap_of(fixed_pos: Sequence[Pos], pos: Pos) -> int:
    """Index of the gap between fixed points that contains the non-fixed position ``pos``."""
    i = bisect_right(fixed_pos, pos)
    if fixed_pos[i - 1] == pos:
        raise AssertionError(f"{pos} is a fixed point, expected a gap")
    return i - 1


def _interval_movers(vertices: Sequence[Point], reflex, fixed_pos, event_set: set[Pos], e: int, lo: Fraction, hi: Fraction,
                     gap: int) -> tuple[tuple[Mover, ...], tuple[Pocket, ...]]:
    """The movers (the robot, its projections) and pockets of a robot in the interval (lo, hi) of edge e."""
    n = len(vertices)
    mid = (lo + hi) / 2
    here = [Mover("", -1, gap, e, Mobius(*map(mpq, IDENTITY)), mpq(lo), mpq(hi))]
    r = lerp(vertices[e], vertices[(e + 1) % n], mid)
    a, b = vertices[e], vertices[(e + 1) % n]
    mine = []
    for w in windows(r, vertices, reflex):
        end_pos = locate(w.end, vertices)
        if orient(a, b, vertices[w.pivot]) == 0:
            if end_pos not in event_set:
                raise AssertionError(f"structural projection {end_pos} is not a fixed point")
            shadow = ray_shadow_end(r, vertices[w.pivot], vertices)
            mine.append(Pocket(w.pivot, -1, locate(shadow, vertices)))
            continue
        mine.append(Pocket(w.pivot, len(here), None))
        target = end_pos[0]
        f = _projection_map(vertices, e, w.pivot, target)
        assert f(mid) == end_pos[1]
        u_lo, u_hi = f(lo), f(hi)
        if u_lo > u_hi:
            u_lo, u_hi = u_hi, u_lo
        here.append(Mover(f">p{w.pivot + 1}", w.pivot, _gap_of(fixed_pos, end_pos), target, Mobius(*map(mpq, f)), mpq(u_lo), mpq(u_hi)))
    return tuple(here), tuple(mine)
