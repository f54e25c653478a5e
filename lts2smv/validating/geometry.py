"""Independent exact geometry for ``lts2smv validate``: boundary sequences and labels.

Nothing here shares the builder's event logic. Visibility, ray exits, windows, the boundary
sequence of a configuration and its labels are computed from scratch with exact rationals
(gmpy2 ``mpq``, several times faster than ``Fraction``),
using only the basic predicates ``cross``/``dot``/``orient``/``segments_intersect`` of
``geometry``. Boundary points are addressed by a *spot* ``(e, t)``: edge ``e`` (from vertex
``e`` to vertex ``e+1``, 0-based, clockwise) and parameter ``0 <= t < 1``; vertex ``i`` is
``(i, 0)``. Sorting spots sorts boundary points clockwise from p1.

Covering is decided exactly: P is uncovered iff some face of the arrangement of the robots'
windows lies in a pocket of every robot. Every such face borders a window on that window's
pocket side, so testing one certified point beside each window piece decides it.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import gcd
from typing import NamedTuple, Sequence

from gmpy2 import mpq

from lts2smv.geometry.boundary import point_at, spot_of
from lts2smv.geometry.predicates import Point, cross, dot, on_segment, orient, segments_intersect

Spot = tuple[int, Fraction]
ZERO = mpq(0)
ONE = mpq(1)


class NonGeneric(Exception):
    """The configuration is not generic: two points of the sequence coincide."""


class Chord(NamedTuple):
    """A robot window from its pivot ``a`` (a reflex vertex) to its end ``b``; ``normal`` points into the pocket."""

    robot: int
    pivot: int
    a: Point
    b: Point
    normal: Point


class Observation(NamedTuple):
    """What the geometry says about one configuration."""

    sequence: tuple[str, ...]
    labels: dict[str, bool]


def _hom(p: Point) -> tuple[int, int, int]:
    """Integer homogeneous coordinates (X, Y, W) with W > 0 of a rational point."""
    x, y = mpq(p.x), mpq(p.y)
    w = x.denominator * y.denominator // gcd(x.denominator, y.denominator)
    return x.numerator * (w // x.denominator), y.numerator * (w // y.denominator), w


def _line_signs(p: Point, q: Point, hom: Sequence[tuple[int, int, int]]) -> list[int]:
    """For every point of ``hom``: sign of orient(p, q, v), in exact integer arithmetic."""
    x1, y1, w1 = _hom(p)
    x2, y2, w2 = _hom(q)
    a, b, c = y1 * w2 - w1 * y2, w1 * x2 - x1 * w2, x1 * y2 - y1 * x2
    out = []
    for xv, yv, wv in hom:
        det = a * xv + b * yv + c * wv
        out.append((det > 0) - (det < 0))
    return out


def _ccw_open(u: Point, w: Point, d: Point) -> bool:
    """Whether direction d lies strictly inside the counterclockwise sweep from u to w."""
    c = cross(u, w)
    if c > 0:
        return cross(u, d) > 0 and cross(d, w) > 0
    if c < 0:
        return not (cross(w, d) >= 0 and cross(d, u) >= 0)
    return cross(u, d) > 0  # straight angle


@dataclass(frozen=True, slots=True)
class Boundary:
    """A clockwise simple polygon with the precomputed fixed points of the boundary sequence."""

    vertices: tuple[Point, ...]
    reflex: tuple[int, ...]
    fixed: dict  # spot -> token of the fixed points (vertices, vertex projections) there
    lengths: tuple[float, ...]
    hom: tuple[tuple[int, int, int], ...] = ()
    memo: dict = None  # type: ignore[assignment]
    lines: tuple[tuple[int, int, int], ...] = ()  # edge i: (a, b, c) with orient(v_i, v_i+1, X) = sign(a X + b Y + c W)

    @classmethod
    def of(cls, vertices: Sequence[Point]) -> "Boundary":
        vs = tuple(Point(mpq(p.x), mpq(p.y)) for p in vertices)
        n = len(vs)
        reflex = tuple(i for i in range(n) if orient(vs[i - 1], vs[i], vs[(i + 1) % n]) > 0)
        lengths = tuple(float(dot(vs[(i + 1) % n] - vs[i], vs[(i + 1) % n] - vs[i])) ** 0.5 for i in range(n))
        hom = tuple(_hom(v) for v in vs)
        lines = []
        for i in range(n):
            (x1, y1, w1), (x2, y2, w2) = hom[i], hom[(i + 1) % n]
            lines.append((y1 * w2 - w1 * y2, w1 * x2 - x1 * w2, x1 * y2 - y1 * x2))
        geo = cls(vs, reflex, {}, lengths, hom, {}, tuple(lines))
        groups: dict[Spot, list[str]] = {}
        for i in range(n):
            groups.setdefault((i, ZERO), []).append(f"p{i + 1}")
        for i in range(n):
            for j in reflex:
                end = geo.window_end(vs[i], (i, ZERO), j)
                if end is not None:
                    groups.setdefault(end[0], []).append(f"p{i + 1}>p{j + 1}")
        for spot, labels in groups.items():
            geo.fixed[spot] = merge_labels(labels)
        return geo

    @property
    def n(self) -> int:
        return len(self.vertices)

    def edge_side(self, i: int, h: tuple[int, int, int]) -> int:
        """orient(v_i, v_i+1, X) for X in homogeneous integer coordinates h."""
        a, b, c = self.lines[i]
        det = a * h[0] + b * h[1] + c * h[2]
        return (det > 0) - (det < 0)

    def on_boundary(self, p: Point) -> bool:
        h = _hom(p)
        vs, n = self.vertices, self.n
        for i in range(n):
            if self.edge_side(i, h) == 0:
                a, b = vs[i], vs[(i + 1) % n]
                if min(a.x, b.x) <= p.x <= max(a.x, b.x) and min(a.y, b.y) <= p.y <= max(a.y, b.y):
                    return True
        return False

    # --- boundary addressing -------------------------------------------------------------
    def point(self, spot: Spot) -> Point:
        return point_at(self.vertices, *spot)

    def spot_of(self, p: Point) -> Spot | None:
        """The spot of a boundary point, or None when p is not on the boundary."""
        return spot_of(p, self.vertices)

    # --- directions at boundary points ---------------------------------------------------
    def _sides(self, i: int) -> tuple[Point, Point]:
        v = self.vertices[i]
        return self.vertices[(i + 1) % self.n] - v, self.vertices[i - 1] - v

    def goes_out(self, spot: Spot, d: Point) -> bool:
        """Whether direction d from the boundary point at spot enters the exterior at once."""
        e, t = spot
        if t == 0:
            u, w = self._sides(e)
            return _ccw_open(u, w, d)
        a, b = self.vertices[e], self.vertices[(e + 1) % self.n]
        return cross(b - a, d) > 0  # clockwise polygon: the exterior is on the left

    def goes_in(self, spot: Spot, d: Point) -> bool:
        """Whether direction d from the boundary point at spot enters the interior at once."""
        e, t = spot
        if t == 0:
            u, w = self._sides(e)
            return _ccw_open(w, u, d)
        a, b = self.vertices[e], self.vertices[(e + 1) % self.n]
        return cross(b - a, d) < 0

    # --- visibility and rays -------------------------------------------------------------
    def visible(self, p: Point, spot: Spot | None, q: Point) -> bool:
        """Whether the closed segment pq has no exterior point; p is on the boundary at spot, or interior (None)."""
        if p == q:
            return True
        d = q - p
        if spot is not None and self.goes_out(spot, d):
            return False
        vs, n = self.vertices, self.n
        dd = dot(d, d)
        sides = _line_signs(p, q, self.hom)
        hp = hq = None
        for i in range(n):
            si, sj = sides[i], sides[(i + 1) % n]
            if (si > 0 and sj < 0) or (si < 0 and sj > 0):
                if hp is None:
                    hp, hq = _hom(p), _hom(q)
                if self.edge_side(i, hp) * self.edge_side(i, hq) < 0:
                    return False
            elif si == 0:
                along = dot(vs[i] - p, d)
                if 0 < along < dd and self.goes_out((i, ZERO), d):
                    return False
        return True

    def ray_end(self, origin: Point, through: int) -> tuple[Spot, Point] | None:
        """Where the ray from origin through vertex ``through`` first leaves P beyond it."""
        vs, n = self.vertices, self.n
        d = vs[through] - origin
        dd = dot(d, d)
        hits: list[tuple[Fraction, Spot]] = []
        sides = _line_signs(origin, vs[through], self.hom)
        for i in range(n):
            si, sj = sides[i], sides[(i + 1) % n]
            if si == 0:
                u = dot(vs[i] - origin, d) / dd
                if u > 1:
                    hits.append((u, (i, ZERO)))
            if (si > 0 and sj < 0) or (si < 0 and sj > 0):
                a, b = vs[i], vs[(i + 1) % n]
                e = b - a
                den = cross(d, e)
                w = a - origin
                u = cross(w, e) / den
                if u > 1:
                    hits.append((u, (i, cross(w, d) / den)))
        hits.sort(key=lambda h: h[0])
        for u, spot in hits:
            if self.goes_out(spot, d):
                return spot, Point(origin.x + d.x * u, origin.y + d.y * u)
        return None

    def window_end(self, x: Point, spot: Spot | None, j: int) -> tuple[Spot, Point] | None:
        """The far end of the window of boundary point x through reflex vertex j, or None."""
        v = self.vertices[j]
        if x == v:
            return None
        before, after = self.vertices[j - 1], self.vertices[(j + 1) % self.n]
        if orient(x, v, before) * orient(x, v, after) < 0:
            return None
        d = v - x
        if not self.goes_in((j, ZERO), d):
            return None
        if not self.visible(x, spot, v):
            return None
        return self.ray_end(x, j)

    # --- one configuration ---------------------------------------------------------------
    def projections(self, s: Spot) -> list[tuple[int, Spot, Point, int, bool]]:
        """Windows of the boundary point at spot s: (pivot, end spot, end, pocket side, structural).

        Memoised (walks move one robot; the others keep their spots)."""
        found = self.memo.get(s)
        if found is not None:
            return found
        vs, n = self.vertices, self.n
        p = self.point(s)
        ea, eb = vs[s[0]], vs[(s[0] + 1) % n]
        found = []
        for j in self.reflex:
            end = self.window_end(p, s, j)
            if end is None:
                continue
            v = vs[j]
            side = orient(p, v, vs[j - 1]) or orient(p, v, vs[(j + 1) % n])
            found.append((j, end[0], end[1], side, orient(ea, eb, v) == 0))
        if len(self.memo) > 20000:
            self.memo.clear()
        self.memo[s] = found
        return found

    def observe(self, robots: Sequence[Spot], names: Sequence[str], covering: bool = True, full: bool = True) -> Observation:
        """Sequence and (when ``full``) labels of robots at the given spots; raises NonGeneric."""
        vs = self.vertices
        points = [self.point(s) for s in robots]
        taken: dict[Spot, str] = {}
        for s, name in zip(robots, names):
            if s in self.fixed or s in taken:
                raise NonGeneric(f"{name} stands on {self.fixed.get(s) or taken[s]}")
            taken[s] = name
        chords: list[Chord] = []
        for r, (s, p, name) in enumerate(zip(robots, points, names)):
            for j, spot, q, side, structural in self.projections(s):
                v = vs[j]
                dvec = q - v
                chords.append(Chord(r, j, v, q, Point(-dvec.y * side, dvec.x * side)))
                label = f"{name}>p{j + 1}"
                if spot in self.fixed:
                    if structural:
                        continue  # r's edge lies on a line through the pivot
                    raise NonGeneric(f"{label} falls on {self.fixed[spot]}")
                if spot in taken:
                    raise NonGeneric(f"{label} falls on {taken[spot]}")
                taken[spot] = label
        merged = dict(self.fixed)
        merged.update(taken)
        sequence = tuple(merged[s] for s in sorted(merged))
        if not full:
            return Observation(sequence, {})
        labels: dict[str, bool] = {}
        k = len(robots)
        parent = list(range(k))

        def root(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for a in range(k):
            for b in range(a + 1, k):
                seen = self.visible(points[a], robots[a], points[b])
                labels[f"see_{names[a]}_{names[b]}"] = seen
                if seen:
                    parent[root(a)] = root(b)
        labels["connectivity"] = len({root(i) for i in range(k)}) == 1
        if covering:
            labels["covering"] = self.covered(robots, points, chords)
        return Observation(sequence, labels)

    def covered(self, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> bool:
        """Exact: whether the union of the robots' visibility polygons is all of P."""
        return self.uncovered_point(robots, points, chords) is None

    def uncovered_point(self, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> Point | None:
        """An interior point no robot sees, or None when the robots cover P.

        Windows are cut into pieces at their crossings with other robots' windows and at their
        boundary contacts; pieces on the boundary bound no face and are skipped. The midpoint m
        of an interior piece lies on no other robot's window, so every other robot sees either a whole
        neighbourhood of m or none of it; the face beside the piece on the pocket side is
        uncovered iff no other robot sees m. Returns a point of that face.
        """
        vs = self.vertices
        k = len(points)
        for ci, c in enumerate(chords):
            d = c.b - c.a
            params = {ZERO, ONE}
            same_line: list[Chord] = []
            for o in chords:
                if o.robot == c.robot:
                    continue
                e = o.b - o.a
                den = cross(d, e)
                w = o.a - c.a
                if den == 0:
                    if cross(d, w) == 0:
                        same_line.append(o)
                    continue
                t = cross(w, e) / den
                s = cross(w, d) / den
                if 0 < t < 1 and 0 < s < 1:
                    params.add(t)
            # Boundary contacts: the window lies in closed P and leaves it only at its end, so it
            # meets the boundary in between only at vertices (grazed, or ends of edges it runs
            # along). Split there: a piece is then wholly on the boundary or wholly interior.
            dd = dot(d, d)
            for i, side in enumerate(_line_signs(c.a, c.b, self.hom)):
                if side == 0:
                    t = dot(vs[i] - c.a, d) / dd
                    if 0 < t < 1:
                        params.add(t)
            ts = sorted(params)
            for t0, t1 in zip(ts, ts[1:]):
                tm = (t0 + t1) / 2
                m = Point(c.a.x + d.x * tm, c.a.y + d.y * tm)
                if self.on_boundary(m):
                    continue  # this piece runs along the boundary: it bounds no face
                blind = {o.robot for o in same_line if on_segment(m, o.a, o.b) and dot(o.normal, c.normal) > 0}
                if any(self.visible(points[r], robots[r], m) for r in range(k) if r != c.robot and r not in blind):
                    continue
                return self._beside(m, c, chords, ci, t1 - t0)
        return None

    def _beside(self, m: Point, c: Chord, chords: Sequence[Chord], ci: int, width: Fraction) -> Point:
        """A point of the face beside m on c's pocket side (certified: the way there crosses nothing)."""
        vs, n = self.vertices, self.n
        h = width / 4
        for _ in range(400):
            x = Point(m.x + c.normal.x * h, m.y + c.normal.y * h)
            d = c.b - c.a
            hit = any(segments_intersect(m, x, vs[i], vs[(i + 1) % n]) for i in range(n)) or any(
                segments_intersect(m, x, o.a, o.b)
                for j, o in enumerate(chords)
                if j != ci and not (cross(d, o.b - o.a) == 0 and cross(d, o.a - c.a) == 0)
            )
            if not hit:
                return x
            h /= 2
        raise RuntimeError(f"no free point beside window {c} at {m}")

    def chords(self, robots: Sequence[Spot]) -> list[Chord]:
        """The robots' windows (including those whose end coincides with a fixed point)."""
        out = []
        for r, s in enumerate(robots):
            p = self.point(s)
            for j in self.reflex:
                end = self.window_end(p, s, j)
                if end is not None:
                    v = self.vertices[j]
                    side = orient(p, v, self.vertices[j - 1]) or orient(p, v, self.vertices[(j + 1) % self.n])
                    dvec = end[1] - v
                    out.append(Chord(r, j, v, end[1], Point(-dvec.y * side, dvec.x * side)))
        return out


def merge_labels(labels: Sequence[str]) -> str:
    """One token for coincident points: vertices first, then the rest sorted as strings."""
    vertices = sorted((l for l in labels if ">" not in l), key=lambda s: int(s[1:]))
    rest = sorted(l for l in labels if ">" in l)
    return "=".join(vertices + rest)
