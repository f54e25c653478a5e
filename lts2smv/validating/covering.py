"""Exact covering: whether the robots' visibility polygons together are all of P.

P is uncovered iff some face of the arrangement of the robots' windows lies in a pocket of every
robot. Every such face borders a window on that window's pocket side, so testing one certified
point beside each window piece decides it.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Sequence

from lts2smv.geometry.predicates import Point, cross, dot, on_segment, segments_intersect
from lts2smv.validating.polygon import ONE, ZERO, Polygon, Spot, line_signs
from lts2smv.validating.visibility import Chord, chord, pocket_side, visible, window_end


def chords_of(poly: Polygon, robots: Sequence[Spot]) -> list[Chord]:
    """The robots' windows (including those whose end coincides with a fixed point)."""
    out = []
    for r, s in enumerate(robots):
        p = poly.point(s)
        for j in poly.reflex:
            end = window_end(poly, p, s, j)
            if end is not None:
                out.append(chord(r, j, poly.vertices[j], end[1], pocket_side(poly, p, j)))
    return out


def covered(poly: Polygon, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> bool:
    """Exact: whether the union of the robots' visibility polygons is all of P (no witness point is made)."""
    return _unseen_piece(poly, robots, points, chords) is None


def uncovered_point(poly: Polygon, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> Point | None:
    """An interior point no robot sees, or None when the robots cover P.

    Windows are cut into pieces at their crossings with other robots' windows and at their
    boundary contacts; pieces on the boundary bound no face and are skipped. The midpoint m
    of an interior piece lies on no other robot's window, so every other robot sees either a whole
    neighbourhood of m or none of it; the face beside the piece on the pocket side is
    uncovered iff no other robot sees m. Returns a point of that face.
    """
    found = _unseen_piece(poly, robots, points, chords)
    if found is None:
        return None
    m, ci, width = found
    return _beside(poly, m, chords[ci], chords, ci, width)


def _unseen_piece(poly: Polygon, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> tuple[Point, int, Fraction] | None:
    """(midpoint, window index, piece width) of an interior window piece no other robot sees, or None."""
    k = len(points)
    for ci, c in enumerate(chords):
        d = c.b - c.a
        ts, same_line = _cuts(poly, c, chords)
        for t0, t1 in zip(ts, ts[1:]):
            tm = (t0 + t1) / 2
            m = Point(c.a.x + d.x * tm, c.a.y + d.y * tm)
            if poly.on_boundary(m):
                continue  # this piece runs along the boundary: it bounds no face
            blind = {o.robot for o in same_line if on_segment(m, o.a, o.b) and dot(o.normal, c.normal) > 0}
            if any(visible(poly, points[r], robots[r], m) for r in range(k) if r != c.robot and r not in blind):
                continue
            return m, ci, t1 - t0
    return None


def _cuts(poly: Polygon, c: Chord, chords: Sequence[Chord]) -> tuple[list[Fraction], list[Chord]]:
    """Sorted parameters cutting window c into pieces, and the other robots' windows on c's line."""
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
    for i, side in enumerate(line_signs(c.a, c.b, poly.hom)):
        if side == 0:
            t = dot(poly.vertices[i] - c.a, d) / dd
            if 0 < t < 1:
                params.add(t)
    return sorted(params), same_line


def _beside(poly: Polygon, m: Point, c: Chord, chords: Sequence[Chord], ci: int, width: Fraction) -> Point:
    """A point of the face beside m on c's pocket side (certified: the way there crosses nothing)."""
    vs, n = poly.vertices, poly.n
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
