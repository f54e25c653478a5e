"""Boundary addressing: a point of the boundary of a clockwise polygon as (edge, parameter).

A *spot* ``(e, t)`` with ``0 <= t < 1`` is the point ``v_e + t (v_{e+1} - v_e)`` (edges 0-based,
clockwise); vertex ``v_i`` is ``(i, 0)``, so sorting spots sorts boundary points clockwise from
p1, and ``e + t`` is the clockwise position along the boundary. Exact for any rational type
(Fraction, gmpy2 mpq): the parameter has the coordinates' type.
"""
from __future__ import annotations

from typing import Sequence

from lts2smv.geometry.predicates import Point, lerp, on_segment, segment_parameter

Spot = tuple[int, object]


def spot_of(p: Point, vertices: Sequence[Point]) -> Spot | None:
    """The spot of boundary point p, or None when p is not on the boundary."""
    n = len(vertices)
    for e in range(n):
        a, b = vertices[e], vertices[(e + 1) % n]
        if p != b and on_segment(p, a, b):
            return (e, segment_parameter(p, a, b))
    return None


def locate(p: Point, vertices: Sequence[Point]) -> Spot:
    """The spot of p; ValueError when p is not on the boundary."""
    spot = spot_of(p, vertices)
    if spot is None:
        raise ValueError(f"{p} is not on the boundary")
    return spot


def point_at(vertices: Sequence[Point], e: int, t) -> Point:
    """The boundary point at spot (e, t)."""
    return lerp(vertices[e], vertices[(e + 1) % len(vertices)], t)


def position(p: Point, vertices: Sequence[Point]):
    """Clockwise position e + t of boundary point p (in [0, n))."""
    e, t = locate(p, vertices)
    return e + t
