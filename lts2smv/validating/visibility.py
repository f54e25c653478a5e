"""Exact visibility inside a polygon: segments, ray exits and the windows through reflex vertices."""
from __future__ import annotations

from fractions import Fraction
from typing import NamedTuple

from lts2smv.geometry.predicates import Point, cross, dot, orient
from lts2smv.validating.polygon import ZERO, Polygon, Spot, hom_of, line_signs, line_through


class Chord(NamedTuple):
    """A robot window from its pivot ``a`` (a reflex vertex) to its end ``b``; ``normal`` points into the pocket."""

    robot: int
    pivot: int
    a: Point
    b: Point
    normal: Point


def visible(poly: Polygon, p: Point, spot: Spot | None, q: Point) -> bool:
    """Whether the closed segment pq has no exterior point; p is on the boundary at spot, or interior (None)."""
    if p == q:
        return True
    d = Point(q.x - p.x, q.y - p.y)
    if spot is not None and poly.goes_out(spot, d):
        return False
    vs = poly.vertices
    dd = d.x * d.x + d.y * d.y
    hp, hq = hom_of(p), hom_of(q)
    a, b, c = line_through(hp, hq)
    sides = [(det > 0) - (det < 0) for det in [a * xv + b * yv + c * wv for xv, yv, wv in poly.hom]]
    for i, (si, sj) in enumerate(zip(sides, sides[1:] + sides[:1])):
        if si * sj < 0:  # the edge's ends are strictly on both sides of the line pq
            if poly.edge_side(i, hp) * poly.edge_side(i, hq) < 0:
                return False
        elif si == 0:
            v = vs[i]
            along = (v.x - p.x) * d.x + (v.y - p.y) * d.y
            if 0 < along < dd and poly.goes_out((i, ZERO), d):
                return False
    return True


def ray_end(poly: Polygon, origin: Point, through: int) -> tuple[Spot, Point] | None:
    """Where the ray from origin through vertex ``through`` first leaves P beyond it."""
    vs, n = poly.vertices, poly.n
    d = vs[through] - origin
    dd = dot(d, d)
    hits: list[tuple[Fraction, Spot]] = []
    sides = line_signs(origin, vs[through], poly.hom)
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
        if poly.goes_out(spot, d):
            return spot, Point(origin.x + d.x * u, origin.y + d.y * u)
    return None


def window_end(poly: Polygon, x: Point, spot: Spot | None, j: int) -> tuple[Spot, Point] | None:
    """The far end of the window of boundary point x through reflex vertex j, or None."""
    v = poly.vertices[j]
    if x == v:
        return None
    before, after = poly.vertices[j - 1], poly.vertices[(j + 1) % poly.n]
    if orient(x, v, before) * orient(x, v, after) < 0:
        return None
    d = v - x
    if not poly.goes_in((j, ZERO), d):
        return None
    if not visible(poly, x, spot, v):
        return None
    return ray_end(poly, x, j)


def pocket_side(poly: Polygon, p: Point, j: int) -> int:
    """Which side (orient sign) of the line from p through reflex vertex j the pocket lies on."""
    vs, v = poly.vertices, poly.vertices[j]
    return orient(p, v, vs[j - 1]) or orient(p, v, vs[(j + 1) % poly.n])


def chord(robot: int, pivot: int, v: Point, end: Point, side: int) -> Chord:
    """The window of ``robot`` from pivot vertex v to end, its normal pointing to the pocket side."""
    dvec = end - v
    return Chord(robot, pivot, v, end, Point(-dvec.y * side, dvec.x * side))
