"""The precomputed exact facts of a clockwise simple polygon, for validate's own geometry.

Vertices as ``mpq``, reflex vertices, edge lengths (floats, for sampling only), integer homogeneous
coordinates and edge lines; plus the local predicates at boundary points (on the boundary, which way
a direction goes). Boundary points are addressed by a spot ``(e, t)`` (see ``geometry``).
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import gcd
from typing import Sequence

from gmpy2 import mpq

from lts2smv.geometry.boundary import point_at, spot_of
from lts2smv.geometry.predicates import Point, cross, dot, orient

Spot = tuple[int, Fraction]
ZERO = mpq(0)
ONE = mpq(1)
Hom = tuple[int, int, int]


def hom_of(p: Point) -> Hom:
    """Integer homogeneous coordinates (X, Y, W) with W > 0 of a rational point."""
    x, y = mpq(p.x), mpq(p.y)
    w = x.denominator * y.denominator // gcd(x.denominator, y.denominator)
    return x.numerator * (w // x.denominator), y.numerator * (w // y.denominator), w


def line_through(h1: Hom, h2: Hom) -> Hom:
    """(a, b, c) with orient(p1, p2, X) = sign(a X + b Y + c W) for p1, p2 in homogeneous coordinates."""
    (x1, y1, w1), (x2, y2, w2) = h1, h2
    return y1 * w2 - w1 * y2, w1 * x2 - x1 * w2, x1 * y2 - y1 * x2


def line_signs(p: Point, q: Point, hom: Sequence[Hom]) -> list[int]:
    """For every point of ``hom``: sign of orient(p, q, v), in exact integer arithmetic."""
    a, b, c = line_through(hom_of(p), hom_of(q))
    out = []
    for xv, yv, wv in hom:
        det = a * xv + b * yv + c * wv
        out.append((det > 0) - (det < 0))
    return out


def ccw_open(u: Point, w: Point, d: Point) -> bool:
    """Whether direction d lies strictly inside the counterclockwise sweep from u to w."""
    c = cross(u, w)
    if c > 0:
        return cross(u, d) > 0 and cross(d, w) > 0
    if c < 0:
        return not (cross(w, d) >= 0 and cross(d, u) >= 0)
    return cross(u, d) > 0  # straight angle


@dataclass(frozen=True, slots=True)
class Polygon:
    """A clockwise simple polygon with its precomputed exact facts (immutable)."""

    vertices: tuple[Point, ...]
    reflex: tuple[int, ...]
    lengths: tuple[float, ...]
    hom: tuple[Hom, ...]
    lines: tuple[Hom, ...]  # edge i: (a, b, c) with orient(v_i, v_i+1, X) = sign(a X + b Y + c W)

    @classmethod
    def of(cls, vertices: Sequence[Point]) -> "Polygon":
        return cls(**polygon_facts(vertices))

    @property
    def n(self) -> int:
        return len(self.vertices)

    def edge_side(self, i: int, h: Hom) -> int:
        """orient(v_i, v_i+1, X) for X in homogeneous integer coordinates h."""
        a, b, c = self.lines[i]
        det = a * h[0] + b * h[1] + c * h[2]
        return (det > 0) - (det < 0)

    def on_boundary(self, p: Point) -> bool:
        h = hom_of(p)
        vs, n = self.vertices, self.n
        for i in range(n):
            if self.edge_side(i, h) == 0:
                a, b = vs[i], vs[(i + 1) % n]
                if min(a.x, b.x) <= p.x <= max(a.x, b.x) and min(a.y, b.y) <= p.y <= max(a.y, b.y):
                    return True
        return False

    def point(self, spot: Spot) -> Point:
        return point_at(self.vertices, *spot)

    def spot_of(self, p: Point) -> Spot | None:
        """The spot of a boundary point, or None when p is not on the boundary."""
        return spot_of(p, self.vertices)

    def _sides(self, i: int) -> tuple[Point, Point]:
        v = self.vertices[i]
        return self.vertices[(i + 1) % self.n] - v, self.vertices[i - 1] - v

    def goes_out(self, spot: Spot, d: Point) -> bool:
        """Whether direction d from the boundary point at spot enters the exterior at once."""
        e, t = spot
        if t == 0:
            u, w = self._sides(e)
            return ccw_open(u, w, d)
        a, b = self.vertices[e], self.vertices[(e + 1) % self.n]
        return cross(b - a, d) > 0  # clockwise polygon: the exterior is on the left

    def goes_in(self, spot: Spot, d: Point) -> bool:
        """Whether direction d from the boundary point at spot enters the interior at once."""
        e, t = spot
        if t == 0:
            u, w = self._sides(e)
            return ccw_open(w, u, d)
        a, b = self.vertices[e], self.vertices[(e + 1) % self.n]
        return cross(b - a, d) < 0


def polygon_facts(vertices: Sequence[Point]) -> dict:
    """The fields of ``Polygon`` for the given clockwise vertices (coordinates made ``mpq``)."""
    vs = tuple(Point(mpq(p.x), mpq(p.y)) for p in vertices)
    n = len(vs)
    hom = tuple(hom_of(v) for v in vs)
    return dict(
        vertices=vs,
        reflex=tuple(i for i in range(n) if orient(vs[i - 1], vs[i], vs[(i + 1) % n]) > 0),
        lengths=tuple(float(dot(vs[(i + 1) % n] - vs[i], vs[(i + 1) % n] - vs[i])) ** 0.5 for i in range(n)),
        hom=hom,
        lines=tuple(line_through(hom[i], hom[(i + 1) % n]) for i in range(n)),
    )
