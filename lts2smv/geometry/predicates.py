"""Exact planar predicates on rational points: orientation, location, visibility, ray exits."""
from __future__ import annotations

from enum import Enum
from fractions import Fraction
from typing import NamedTuple, Sequence


class Point(NamedTuple):
    """A point with exact rational coordinates."""

    x: Fraction
    y: Fraction

    def __sub__(self, other: "Point") -> "Point":  # type: ignore[override]
        return Point(self.x - other.x, self.y - other.y)

    def __add__(self, other: "Point") -> "Point":  # type: ignore[override]
        return Point(self.x + other.x, self.y + other.y)

    def scale(self, factor: Fraction) -> "Point":
        return Point(self.x * factor, self.y * factor)


class Location(Enum):
    INTERIOR = "interior"
    BOUNDARY = "boundary"
    EXTERIOR = "exterior"


def cross(u: Point, v: Point) -> Fraction:
    return u.x * v.y - u.y * v.x


def dot(u: Point, v: Point) -> Fraction:
    return u.x * v.x + u.y * v.y


def orient(a: Point, b: Point, c: Point) -> int:
    """+1 if a, b, c turn left (counterclockwise), -1 if right, 0 if collinear."""
    d = cross(b - a, c - a)
    return (d > 0) - (d < 0)


def lerp(a: Point, b: Point, t: Fraction) -> Point:
    return Point(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)


def signed_area2(vertices: Sequence[Point]) -> Fraction:
    """Twice the signed area (positive for counterclockwise vertex order)."""
    n = len(vertices)
    return sum((cross(vertices[i], vertices[(i + 1) % n]) for i in range(n)), Fraction(0))


def on_segment(p: Point, a: Point, b: Point) -> bool:
    """Whether p lies on the closed segment ab."""
    if not (min(a.x, b.x) <= p.x <= max(a.x, b.x) and min(a.y, b.y) <= p.y <= max(a.y, b.y)):
        return False  # the cheap box test first: most edges are rejected without a product
    return orient(a, b, p) == 0


def segment_parameter(p: Point, a: Point, b: Point) -> Fraction:
    """The t with p = a + t (b - a), for p on the line ab."""
    d = b - a
    return dot(p - a, d) / dot(d, d)


def segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether the closed segments ab and cd share a point."""
    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4 and 0 not in (o1, o2, o3, o4):
        return True
    return (
        (o1 == 0 and on_segment(c, a, b))
        or (o2 == 0 and on_segment(d, a, b))
        or (o3 == 0 and on_segment(a, c, d))
        or (o4 == 0 and on_segment(b, c, d))
    )


def locate(p: Point, vertices: Sequence[Point]) -> Location:
    """Where p lies with respect to the closed simple polygon (exact crossing number)."""
    n = len(vertices)
    inside = False
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        if on_segment(p, a, b):
            return Location.BOUNDARY
        if (a.y > p.y) != (b.y > p.y):
            # x of the edge at height p.y compared with p.x, without division
            lhs = (p.x - a.x) * (b.y - a.y)
            rhs = (b.x - a.x) * (p.y - a.y)
            if (b.y - a.y > 0 and lhs < rhs) or (b.y - a.y < 0 and lhs > rhs):
                inside = not inside
    return Location.INTERIOR if inside else Location.EXTERIOR


def _line_hits(origin: Point, direction: Point, vertices: Sequence[Point]) -> list[Fraction]:
    """Parameters u where origin + u*direction meets the boundary (all overlap ends included)."""
    hits: list[Fraction] = []
    n = len(vertices)
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        e = b - a
        den = cross(direction, e)
        if den != 0:
            w = a - origin
            u = cross(w, e) / den
            s = cross(w, direction) / den
            if 0 <= s <= 1:
                hits.append(u)
        elif cross(a - origin, direction) == 0:
            dd = dot(direction, direction)
            hits.append(dot(a - origin, direction) / dd)
            hits.append(dot(b - origin, direction) / dd)
    return hits


def sees(p: Point, q: Point, vertices: Sequence[Point]) -> bool:
    """Whether the closed segment pq has no point in the exterior (grazing is visible)."""
    if p == q:
        return locate(p, vertices) != Location.EXTERIOR
    d = q - p
    params = sorted({u for u in _line_hits(p, d, vertices) if 0 < u < 1} | {Fraction(0), Fraction(1)})
    for lo, hi in zip(params, params[1:]):
        if locate(lerp(p, q, (lo + hi) / 2), vertices) == Location.EXTERIOR:
            return False
    return locate(p, vertices) != Location.EXTERIOR and locate(q, vertices) != Location.EXTERIOR


def ray_exit(origin: Point, through: Point, vertices: Sequence[Point]) -> Point | None:
    """Where the ray from ``origin`` through ``through`` leaves the polygon beyond ``through``.

    Returns None when the ray does not enter the interior right after ``through`` (it runs
    along an edge or leaves at once). Touching the boundary and staying inside does not end it.
    """
    d = through - origin
    params = sorted({u for u in _line_hits(origin, d, vertices) if u > 1})
    if not params:
        return None
    previous = Fraction(1)
    first = True
    for u in params:
        mid = lerp(origin, through, (previous + u) / 2)
        where = locate(mid, vertices)
        if first and where != Location.INTERIOR:
            return None
        first = False
        if where == Location.EXTERIOR:
            return lerp(origin, through, previous)
        previous = u
    return lerp(origin, through, previous)


def ray_shadow_end(origin: Point, through: Point, vertices: Sequence[Point]) -> Point | None:
    """Where the shadow behind ``through`` stops: the first boundary point after which the ray
    is no longer in the interior (it leaves P or runs along an edge). Equal to ``ray_exit``
    unless the ray later runs along the boundary."""
    d = through - origin
    params = sorted({u for u in _line_hits(origin, d, vertices) if u > 1})
    previous = Fraction(1)
    for u in params:
        if locate(lerp(origin, through, (previous + u) / 2), vertices) != Location.INTERIOR:
            return None if previous == 1 else lerp(origin, through, previous)
        previous = u
    return None if previous == 1 else lerp(origin, through, previous)
