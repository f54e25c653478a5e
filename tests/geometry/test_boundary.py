"""Boundary addressing: hand-computed spots on a clockwise square, vertices and edges."""
from fractions import Fraction as F

import pytest
from gmpy2 import mpq

from lts2smv.geometry.boundary import locate, point_at, position, spot_of
from lts2smv.geometry.predicates import Point

SQUARE = (Point(F(0), F(0)), Point(F(0), F(2)), Point(F(2), F(2)), Point(F(2), F(0)))  # clockwise


def test_vertices_start_their_edge():
    assert [spot_of(v, SQUARE) for v in SQUARE] == [(0, 0), (1, 0), (2, 0), (3, 0)]


def test_points_on_edges():
    assert spot_of(Point(F(0), F(1, 2)), SQUARE) == (0, F(1, 4))
    assert spot_of(Point(F(2), F(1, 2)), SQUARE) == (2, F(3, 4))  # edge p3 -> p4 runs downwards
    assert position(Point(F(1), F(0)), SQUARE) == F(7, 2)


def test_off_the_boundary():
    assert spot_of(Point(F(1), F(1)), SQUARE) is None
    with pytest.raises(ValueError):
        locate(Point(F(3), F(0)), SQUARE)


def test_round_trip_and_exact_types():
    for e in range(4):
        for t in (F(0), F(1, 3), F(5, 7)):
            assert spot_of(point_at(SQUARE, e, t), SQUARE) == (e, t)
    mq = tuple(Point(mpq(p.x), mpq(p.y)) for p in SQUARE)
    e, t = spot_of(Point(mpq(0), mpq(1, 3)), mq)
    assert (e, t) == (0, mpq(1, 6)) and isinstance(t, type(mpq(1)))
