"""One robot's whole loop around the boundary with the others fixed: candidate cuts and piece states.

While robot ri moves with the others fixed, its sequence can change only where ri lies on a
line through a reflex vertex (a pivot) and a point the pivot sees — a vertex, a fixed point of
the sequence, another robot or one of its window ends, or (refined states) the crossing of two
other robots' windows — or stands on such a point. Those lines cut the boundary at rational
*candidates*; between two consecutive candidates (a *piece*) the observation of ri is constant
(same sequence with the same refinement tokens, or non-generic throughout). ``Loop`` computes
the candidates of the whole boundary once and the observation of each piece lazily, at its
midpoint, so that all certificates of one mover and one placement of the others share them.
"""
from __future__ import annotations

from bisect import bisect_right
from typing import Sequence

from gmpy2 import mpq

from lts2smv.geometry.predicates import Point, cross
from lts2smv.validating.context import Context
from lts2smv.validating.geometry import ZERO, NonGeneric, Spot
from lts2smv.validating.refined import bracket
from lts2smv.validating.visibility import chord

SeenMemo = dict  # (pivot, point key) -> whether the pivot sees the point


class Statics:
    """Per-polygon facts shared by every loop of one replay: the edge cuts of fixed lines, visibility memo."""

    def __init__(self, ctx: Context) -> None:
        self.ctx = ctx
        geo = ctx.geo
        self.seen: SeenMemo = {}
        self.cut_memo: dict = {}  # (pivot, point key) -> line_cuts(pivot, [point], True)
        # (edge, pivot) -> (a - p, b - a): the vectors of the line-edge intersection
        self.vectors = {(e, j): (geo.vertices[e] - geo.vertices[j], geo.vertices[(e + 1) % geo.n] - geo.vertices[e])
                        for e in range(geo.n) for j in geo.reflex}
        self.fixed_cuts = self._fixed_cuts()

    def sees(self, pivot: int, q: Point, key) -> bool:
        """Whether reflex vertex ``pivot`` sees q (closed segment); memoised by ``key``."""
        hit = self.seen.get((pivot, key))
        if hit is None:
            geo = self.ctx.geo
            hit = geo.visible(geo.vertices[pivot], (pivot, ZERO), q)
            if len(self.seen) > 200_000:
                self.seen.clear()
            self.seen[(pivot, key)] = hit
        return hit

    def line_cuts(self, pivot: int, points: Sequence[Point], beyond_only: bool) -> list:
        """Boundary coordinates e + t (0 <= t < 1) on a line (pivot, q), q in ``points``.

        ``beyond_only`` keeps only boundary points on the far side of the pivot from q (where a
        window through the pivot can end at q). Edges parallel to a line are skipped: along
        them nothing changes.
        """
        geo = self.ctx.geo
        p = geo.vertices[pivot]
        out = []
        for q in points:
            if q == p:
                continue
            dx, dy = q.x - p.x, q.y - p.y
            for e in range(geo.n):
                ap, ab = self.vectors[(e, pivot)]
                den = dx * ab.y - dy * ab.x
                if den == 0:
                    continue
                t = -(dx * ap.y - dy * ap.x) / den
                if 0 <= t < 1:
                    if beyond_only and (ap.x + ab.x * t) * dx + (ap.y + ab.y * t) * dy >= 0:
                        continue
                    out.append(e + t)
        return out

    def beyond_cuts(self, pivot: int, q: Point, key) -> list:
        """``line_cuts(pivot, [q], True)`` when the pivot sees q, else []; memoised by ``key``
        (the other robots stand at the same few places in many certificates)."""
        hit = self.cut_memo.get((pivot, key))
        if hit is None:
            hit = self.line_cuts(pivot, [q], True) if self.sees(pivot, q, key) else []
            if len(self.cut_memo) > 200_000:
                self.cut_memo.clear()
            self.cut_memo[(pivot, key)] = hit
        return hit

    def _fixed_cuts(self) -> list:
        """Candidates that depend on the polygon only: its fixed points and lines to seen vertices/fixed points."""
        geo = self.ctx.geo
        cuts = {s[0] + mpq(s[1]) for s in geo.fixed}
        fixed = [(s, geo.point(s)) for s in geo.fixed if s[1] != 0]
        for j in geo.reflex:
            verts = [v for i, v in enumerate(geo.vertices) if self.sees(j, v, ("v", i))]
            cuts.update(self.line_cuts(j, verts, False))
            cuts.update(self.line_cuts(j, [q for s, q in fixed if self.sees(j, q, s)], True))
        return sorted(cuts)


def window_crossings(geo, chords: Sequence, robot: int) -> list[Point]:
    """Crossing points (strictly inside both) of the windows of two distinct robots other than ``robot``."""
    chords = [c for c in chords if c.robot != robot]
    out = []
    for i, c in enumerate(chords):
        for d in chords[i + 1:]:
            if d.robot == c.robot:
                continue
            r, t = c.b - c.a, d.b - d.a
            den = cross(r, t)
            if den == 0:
                continue
            u = cross(d.a - c.a, t) / den
            v = cross(d.a - c.a, r) / den
            if 0 < u < 1 and 0 < v < 1:
                out.append(Point(c.a.x + r.x * u, c.a.y + r.y * u))
    return out


class Loop:
    """Robot ``robot`` anywhere on the boundary, the others at ``spots`` (the mover's entry is ignored).

    ``cuts`` are the sorted candidates in [0, n); piece i is the open interval from cuts[i] to
    the next one (cyclically). ``state(i)`` is the observed sequence of piece i (None: not generic).
    """

    def __init__(self, statics: Statics, spots: Sequence[Spot], points: Sequence[Point], robot: int) -> None:
        ctx = statics.ctx
        geo = ctx.geo
        self.ctx, self.robot, self.n = ctx, robot, geo.n
        self.spots = list(spots)
        names = ctx.names
        # The others' part of the sequence, as in observation.sequence_of (order-independent).
        taken: dict[Spot, str] = {}
        chords = []
        others: list[tuple[object, Point]] = []
        self.broken = False
        for r, s in enumerate(spots):
            if r == robot:
                continue
            others.append((s, points[r]))
            if s in geo.fixed or s in taken:
                self.broken = True
            taken[s] = names[r]
            for j, spot, q, side, structural in geo.projections(s):
                chords.append(chord(r, j, geo.vertices[j], q, side))
                others.append((spot, q))
                if spot in geo.fixed:
                    if not structural:
                        self.broken = True
                    continue
                if spot in taken:
                    self.broken = True
                taken[spot] = f"{names[r]}>p{j + 1}"
        merged = dict(geo.fixed)
        merged.update(taken)
        self.keys = sorted(merged)
        self.tokens = [merged[s] for s in self.keys]
        self.taken = merged
        self.chords = chords
        if ctx.refined:
            others.extend(("x", x) for x in window_crossings(geo, chords, robot))
        cuts = set(statics.fixed_cuts)
        cuts.update(s[0] + mpq(s[1]) for s, _ in others if isinstance(s, tuple))
        for j in geo.reflex:
            for s, q in others:
                cuts.update(statics.beyond_cuts(j, q, s if isinstance(s, tuple) else ("x", q.x, q.y)))
        self.cuts = sorted(cuts)
        self.pieces: dict[int, int] = {}

    def observe(self, u) -> tuple[str, ...] | None:
        """The sequence with the mover at boundary coordinate u (None when not generic)."""
        if self.broken:
            return None
        geo, n = self.ctx.geo, self.n
        u %= n
        e = int(u)
        s = (e, u - e)
        if s in self.taken:
            return None
        name = self.ctx.names[self.robot]
        mine = {s: name}
        windows = geo.projections(s)
        for j, spot, q, side, structural in windows:
            if spot in geo.fixed:
                if structural:
                    continue
                return None
            if spot in self.taken or spot in mine:
                return None
            mine[spot] = f"{name}>p{j + 1}"
        keys, tokens = list(self.keys), list(self.tokens)
        for spot in sorted(mine, reverse=True):
            i = bisect_right(keys, spot)
            keys.insert(i, spot)
            tokens.insert(i, mine[spot])
        sequence = tuple(tokens)
        triples = self.ctx.refined.get(sequence) if self.ctx.refined else None
        if triples:
            spots = list(self.spots)
            spots[self.robot] = s
            every = self.chords + [chord(self.robot, j, geo.vertices[j], q, side) for j, _, q, side, _ in windows]
            try:
                sequence = (*sequence, *(bracket(geo, spots, self.ctx.names, w, every) for w in triples))
            except NonGeneric:
                return None
        return sequence

    def index(self, u) -> tuple[int, bool]:
        """The piece starting at or containing coordinate u, and whether u is a candidate itself."""
        i = bisect_right(self.cuts, u) - 1
        return i, self.cuts[i] == u

    def state(self, i: int) -> int:
        """The state id of piece i, observed at its midpoint (memoised): -1 for a sequence that is
        no state of the LTS, -2 when the piece is not generic."""
        i %= len(self.cuts)
        hit = self.pieces.get(i)
        if hit is None:
            hit = self.pieces[i] = self.state_at(self.midpoint(i))
        return hit

    def state_at(self, u) -> int:
        """The state id with the mover at coordinate u (-1: no state, -2: not generic)."""
        seen = self.observe(u)
        return -2 if seen is None else self.ctx.states.get(seen, -1)

    def midpoint(self, i: int):
        i %= len(self.cuts)
        cuts = self.cuts
        lo = cuts[i]
        hi = cuts[i + 1] if i + 1 < len(cuts) else cuts[0] + self.n
        return (lo + hi) / 2

    def length(self, i: int):
        """The length of piece i (in edge units)."""
        i %= len(self.cuts)
        cuts = self.cuts
        return (cuts[i + 1] if i + 1 < len(cuts) else cuts[0] + self.n) - cuts[i]
