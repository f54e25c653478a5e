"""Reflex vertices, windows and projections of single boundary points (exact)."""
from __future__ import annotations

from fractions import Fraction
from typing import NamedTuple, Sequence

from gmpy2 import mpq

from lts2smv.geometry.predicates import Point, orient, ray_exit, sees


class Window(NamedTuple):
    """The window w(p, p'): from reflex vertex ``pivot`` (index) to the projection ``end``."""

    pivot: int
    end: Point


def reflex_vertices(vertices: Sequence[Point]) -> tuple[int, ...]:
    """Indices of vertices with interior angle above 180 degrees (clockwise polygon: left turns)."""
    n = len(vertices)
    return tuple(i for i in range(n) if orient(vertices[i - 1], vertices[i], vertices[(i + 1) % n]) > 0)


def is_tangent(p: Point, pivot: int, vertices: Sequence[Point]) -> bool:
    """Both edges at the pivot lie on one closed side of the line through p and the pivot."""
    n = len(vertices)
    v = vertices[pivot]
    a = orient(p, v, vertices[pivot - 1])
    b = orient(p, v, vertices[(pivot + 1) % n])
    return a * b >= 0


def window(p: Point, pivot: int, vertices: Sequence[Point]) -> Window | None:
    """The window of p through reflex vertex ``pivot``, or None when there is none."""
    v = vertices[pivot]
    if p == v or not is_tangent(p, pivot, vertices) or not sees(p, v, vertices):
        return None
    end = ray_exit(p, v, vertices)
    return None if end is None else Window(pivot, end)


def windows(p: Point, vertices: Sequence[Point], reflex: Sequence[int] | None = None) -> tuple[Window, ...]:
    """All windows of boundary point p, by pivot index.

    The visibility and ray tests run on gmpy2 rationals (the same exact values, several times
    faster than Fractions); the window ends come back as Fractions.
    """
    reflex = reflex_vertices(vertices) if reflex is None else reflex
    if not reflex:
        return ()
    fast = _fast_polygon(vertices)
    found = (window(_mpq_point(p), r, fast) for r in reflex)
    return tuple(Window(w.pivot, Point(*(Fraction(int(c.numerator), int(c.denominator)) for c in w.end))) for w in found if w is not None)


_LAST: list = [None, None]  # the last polygon converted and its gmpy2 form (one polygon per run)


def _fast_polygon(vertices: Sequence[Point]) -> tuple[Point, ...]:
    """``vertices`` on gmpy2 rationals, converted once per polygon object, not once per call."""
    if not isinstance(vertices, tuple):  # only an immutable polygon may be remembered
        return tuple(map(_mpq_point, vertices))
    if _LAST[0] is not vertices:
        _LAST[1] = tuple(map(_mpq_point, vertices))
        _LAST[0] = vertices
    return _LAST[1]


def _mpq_point(p: Point) -> Point:
    return Point(*(mpq(int(c.numerator), int(c.denominator)) for c in p))
