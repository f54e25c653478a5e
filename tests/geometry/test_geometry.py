"""Exact predicates, by hand and by hypothesis (shapely and decimal only as independent oracles).

Hand figures used below (all coordinates exact):

L-shape, clockwise:  p1=(0,0) p2=(0,2) p3=(3,2) p4=(3,4) p5=(6,4) p6=(6,0); p3 is reflex.
Spikes, clockwise:   (0,0) (0,5) (2,5) (3,2) (4,5) (5,5) (6,2) (7,5) (10,5) (10,0);
                     two downward spikes with reflex tips (3,2) and (6,2).
"""
from __future__ import annotations

import random
from decimal import Decimal, getcontext
from fractions import Fraction as F

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point as SPoint
from shapely.geometry import Polygon as SPolygon

from lts2smv.geometry.predicates import Location, Point, locate, orient, ray_exit, sees, segments_intersect, signed_area2
from lts2smv.geometry.mobius import Mobius, meeting_points
from lts2smv.geometry.quadratic import Quad, quadratic_roots, rational_between
from lts2smv.geometry.windows import reflex_vertices, window


def P(x, y) -> Point:
    return Point(F(x), F(y))


def poly(*pts) -> tuple[Point, ...]:
    return tuple(P(x, y) for x, y in pts)


LSHAPE = poly((0, 0), (0, 2), (3, 2), (3, 4), (6, 4), (6, 0))
SPIKES = poly((0, 0), (0, 5), (2, 5), (3, 2), (4, 5), (5, 5), (6, 2), (7, 5), (10, 5), (10, 0))
SQUARE = poly((0, 0), (0, 4), (4, 4), (4, 0))


# --- orientation --------------------------------------------------------------------------
def test_orient_by_hand():
    assert orient(P(0, 0), P(1, 0), P(0, 1)) == 1  # left turn
    assert orient(P(0, 0), P(0, 1), P(1, 0)) == -1  # right turn
    assert orient(P(0, 0), P(1, 1), P(3, 3)) == 0
    assert orient(P(0, 0), P(1, 1), P(-2, -2)) == 0  # collinear, outside the segment
    # a difference far below float resolution: (1, 1 + 10^-30) is just left of y = x
    assert orient(P(0, 0), P(2, 2), Point(F(1), F(1) + F(1, 10**30))) == 1
    assert orient(P(0, 0), P(2, 2), Point(F(1), F(1) - F(1, 10**30))) == -1


def test_signed_area_sign_is_orientation():
    assert signed_area2(SQUARE) == -32  # listed clockwise
    assert signed_area2(tuple(reversed(SQUARE))) == 32
    assert signed_area2(LSHAPE) == -2 * (12 + 6)


def test_segments_intersect_by_hand():
    assert segments_intersect(P(0, 0), P(2, 2), P(0, 2), P(2, 0))
    assert segments_intersect(P(0, 0), P(2, 0), P(2, 0), P(3, 5))  # shared end
    assert segments_intersect(P(0, 0), P(4, 0), P(2, 0), P(2, 3))  # T-touch
    assert not segments_intersect(P(0, 0), P(1, 0), P(2, 0), P(3, 0))  # collinear, apart
    assert segments_intersect(P(0, 0), P(2, 0), P(1, 0), P(3, 0))  # collinear overlap
    assert not segments_intersect(P(0, 0), P(1, 1), P(0, 1), P(F(1, 3), F(2, 3)))


# --- locate -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "pt, where",
    [
        ((1, 1), Location.INTERIOR),
        ((4, 3), Location.INTERIOR),
        ((F(1, 2), F(1, 2)), Location.INTERIOR),
        ((1, 3), Location.EXTERIOR),  # in the notch
        ((2, 4), Location.EXTERIOR),  # level with the top edge, left of it
        ((-1, 2), Location.EXTERIOR),  # level with the vertices p2, p3
        ((-1, 4), Location.EXTERIOR),  # level with the horizontal top edge
        ((7, 2), Location.EXTERIOR),
        ((3, 5), Location.EXTERIOR),
        ((3, 3), Location.BOUNDARY),  # on edge p3-p4
        ((3, 2), Location.BOUNDARY),  # the reflex vertex
        ((0, 0), Location.BOUNDARY),
        ((6, F(5, 2)), Location.BOUNDARY),
        ((F(3, 2), 2), Location.BOUNDARY),
        ((5, 4), Location.BOUNDARY),
        ((F(1, 10**20), 1), Location.INTERIOR),
        ((-F(1, 10**20), 1), Location.EXTERIOR),
    ],
)
def test_locate_lshape_by_hand(pt, where):
    assert locate(P(*pt), LSHAPE) == where
    assert locate(P(*pt), tuple(reversed(LSHAPE))) == where  # orientation does not matter


def test_locate_spike_tips():
    assert locate(P(3, 2), SPIKES) == Location.BOUNDARY
    assert locate(P(3, 3), SPIKES) == Location.EXTERIOR  # inside the spike
    assert locate(P(1, 2), SPIKES) == Location.INTERIOR  # level with both tips
    assert locate(P(F(9, 2), 2), SPIKES) == Location.INTERIOR
    assert locate(P(11, 2), SPIKES) == Location.EXTERIOR


# --- visibility ---------------------------------------------------------------------------
def test_grazing_the_reflex_vertex_is_visible():
    # (0,0), (3,2), (6,4) are collinear: the segment touches the reflex vertex p3 only
    assert sees(P(0, 0), P(6, 4), LSHAPE)
    assert sees(P(6, 4), P(0, 0), LSHAPE)


def test_segment_through_exterior_is_not_visible():
    assert not sees(P(0, 2), P(3, 4), LSHAPE)  # cuts the notch
    assert not sees(P(1, 2), P(3, 3), LSHAPE)  # both ends on the boundary, middle outside
    # passing just above p3: at x = 3 the segment is at y = 2 + 1/20
    assert not sees(P(0, F(1, 10)), P(6, 4), LSHAPE)
    # passing just below p3 (at x = 3, y = 4 * 29/59 < 2): visible
    assert sees(P(F(1, 10), 0), P(6, 4), LSHAPE)


def test_visibility_along_edges_and_through_two_tips():
    assert sees(P(0, 2), P(3, 2), LSHAPE)  # along an edge
    assert sees(P(0, 2), P(6, 2), LSHAPE)  # along an edge, then through the interior
    assert sees(P(0, 2), P(10, 2), SPIKES)  # grazes both spike tips
    assert sees(P(3, 2), P(6, 2), SPIKES)
    assert not sees(P(0, F(21, 10)), P(10, F(21, 10)), SPIKES)  # crosses both spikes
    assert sees(P(1, 0), P(6, F(5, 2)), LSHAPE)
    assert sees(P(2, 2), P(2, 2), LSHAPE)  # a boundary point sees itself
    assert not sees(P(1, 3), P(1, 3), LSHAPE)


# --- ray exits and windows -----------------------------------------------------------------
@pytest.mark.parametrize(
    "origin, through, exit_",
    [
        ((0, 0), (3, 2), (6, 4)),  # leaves exactly at the corner p5
        ((0, 1), (3, 2), (6, 3)),  # (3,2) + u(3,1) meets x = 6 at u = 1
        ((1, 0), (3, 2), (5, 4)),  # (3,2) + u(2,2) meets y = 4 at u = 1
        ((3, 4), (3, 2), (3, 0)),  # vertex p4 projects through p3 to (3,0)
        ((0, 2), (3, 2), (6, 2)),  # vertex p2 projects through p3 to (6,2)
        ((5, 4), (3, 2), (1, 0)),  # (3,2) + u(-2,-2) meets y = 0 at u = 1
        ((6, 3), (3, 2), (0, 1)),
    ],
)
def test_ray_exit_lshape_by_hand(origin, through, exit_):
    assert ray_exit(P(*origin), P(*through), LSHAPE) == P(*exit_)


def test_ray_along_an_edge_is_not_a_window():
    # from (6,2) through p3 the ray runs along the edge p3-p2; from (3,0) along p3-p4
    assert ray_exit(P(6, 2), P(3, 2), LSHAPE) is None
    assert ray_exit(P(3, 0), P(3, 2), LSHAPE) is None
    assert window(P(6, 2), 2, LSHAPE) is None
    assert window(P(3, 0), 2, LSHAPE) is None
    # (6,0) sees p3 but the line is not tangent there (p2 and p4 on opposite sides)
    assert window(P(6, 0), 2, LSHAPE) is None
    assert window(P(0, 0), 2, LSHAPE).end == P(6, 4)
    assert window(P(0, 2), 2, LSHAPE).end == P(6, 2)


def test_ray_touching_a_vertex_and_staying_inside_continues():
    # from (0,2) through tip (3,2) the ray touches tip (6,2) and goes on to the wall x = 10
    assert ray_exit(P(0, 2), P(3, 2), SPIKES) == P(10, 2)
    assert window(P(0, 2), 3, SPIKES).end == P(10, 2)
    # from (0,0) through (3,2): (3+3u, 2+2u) meets the second spike's left edge
    # x = 6 - (y - 2)/3 at u = 9/11, i.e. at (60/11, 40/11)
    assert ray_exit(P(0, 0), P(3, 2), SPIKES) == P(F(60, 11), F(40, 11))


def test_reflex_vertices_by_hand():
    assert reflex_vertices(LSHAPE) == (2,)
    assert reflex_vertices(SPIKES) == (3, 6)
    assert reflex_vertices(SQUARE) == ()
    # a collinear vertex is never reflex
    assert reflex_vertices(poly((0, 0), (0, 2), (0, 4), (4, 4), (4, 0))) == ()


def test_points_are_immutable():
    p = P(1, 2)
    with pytest.raises(AttributeError):
        p.x = F(3)  # type: ignore[misc]


# --- hypothesis: orientation ---------------------------------------------------------------
small = st.fractions(min_value=-20, max_value=20, max_denominator=50)
points = st.builds(Point, small, small)


@given(points, points, points)
def test_orient_antisymmetric_and_cyclic(a, b, c):
    o = orient(a, b, c)
    assert orient(b, a, c) == -o
    assert orient(a, c, b) == -o
    assert orient(b, c, a) == o
    assert orient(c, a, b) == o
    # translation invariance
    t = Point(F(7, 3), F(-5, 11))
    assert orient(a + t, b + t, c + t) == o


# --- hypothesis: locate against shapely ----------------------------------------------------
def _star_polygon(rng: random.Random, n: int) -> tuple[Point, ...] | None:
    """A simple polygon: random grid points sorted by angle around the origin."""
    import math

    pts = set()
    while len(pts) < n:
        pts.add((rng.randint(-9, 9), rng.randint(-9, 9)))
        pts.discard((0, 0))
    ordered = sorted(pts, key=lambda p: (math.atan2(p[1], p[0]), p[0] ** 2 + p[1] ** 2))
    shape = SPolygon(ordered)
    if not shape.is_valid or shape.area == 0:
        return None
    return poly(*ordered)


FIXED_SHAPES = [LSHAPE, SPIKES, SQUARE, tuple(reversed(SPIKES))]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.fractions(-11, 11, max_denominator=97), st.fractions(-11, 11, max_denominator=97))
def test_locate_agrees_with_shapely(seed, x, y):
    rng = random.Random(seed)
    shape = FIXED_SHAPES[seed % 4] if seed % 3 else _star_polygon(rng, rng.randint(3, 9))
    assume(shape is not None)
    sp = SPolygon([(float(p.x), float(p.y)) for p in shape])
    q = SPoint(float(x), float(y))
    assume(sp.exterior.distance(q) > 1e-6)
    expected = Location.INTERIOR if sp.contains(q) else Location.EXTERIOR
    assert locate(Point(x, y), shape) == expected


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 10**6), st.fractions(0, 1, max_denominator=97))
def test_points_on_edges_are_boundary(seed, t):
    shape = FIXED_SHAPES[seed % 4]
    e = seed % len(shape)
    a, b = shape[e], shape[(e + 1) % len(shape)]
    q = Point(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)
    assert locate(q, shape) == Location.BOUNDARY


# --- hypothesis: quadratic numbers ---------------------------------------------------------
getcontext().prec = 120
rat = st.fractions(min_value=-50, max_value=50, max_denominator=1000)
pos = st.fractions(min_value=F(1, 1000), max_value=200, max_denominator=1000)
quads = st.builds(Quad, rat, rat, pos) | st.builds(Quad, rat)


def exact(x) -> F:
    """An exact rational (Fraction, or any exact type with integer numerator/denominator)."""
    assert not isinstance(x, float)
    return F(int(x.numerator), int(x.denominator))


def dec(x) -> Decimal:
    x = exact(x)
    return Decimal(x.numerator) / Decimal(x.denominator)


def value(q: Quad) -> Decimal:
    if q.b == 0 or q.d == 0:
        return dec(q.a)
    return dec(q.a) + dec(q.b) * dec(q.d).sqrt()


@settings(max_examples=200, deadline=None)
@given(quads, quads)
def test_quad_comparisons_agree_with_decimal(p, q):
    diff = value(p) - value(q)
    assume(abs(diff) > Decimal("1e-30"))
    s = 1 if diff > 0 else -1
    assert p.sign_minus(q) == s
    assert q.sign_minus(p) == -s
    assert (p < q) == (s < 0) and (p > q) == (s > 0)
    assert (p <= q) == (s < 0) and (p >= q) == (s > 0)
    assert not p.same(q)


@given(quads)
def test_quad_equals_itself(p):
    assert p.same(p) and p <= p and p >= p and not p < p
    # the same number written differently: a + b sqrt(d) = a + (b/2) sqrt(4d)
    assert p.same(Quad(p.a, p.b / 2, p.d * 4))


def test_quad_close_but_different():
    # sqrt(2) and 1.41421356237309504880168872420969807856967187537694 differ by ~1e-51
    r = F("1.41421356237309504880168872420969807856967187537695")
    assert Quad(F(0), F(1), F(2)) < Quad(r)
    assert Quad(F(0), F(1), F(2)) > Quad(r - F(1, 10**50))
    # sqrt(2) - (-sqrt(3)) > 0, and 1 + sqrt(2) vs 2.414213562373095048801688724209698 (above by ~1e-34)
    assert Quad(F(0), F(1), F(2)).sign_minus(Quad(F(0), F(-1), F(3))) == 1
    assert Quad(F(1), F(1), F(2)) < Quad(F("2.414213562373095048801688724209699"))
    assert Quad(F(1), F(1), F(2)) > Quad(F("2.414213562373095048801688724209698"))


@settings(max_examples=120, deadline=None)
@given(quads, quads)
def test_rational_between_is_strictly_between(p, q):
    assume(not p.same(q))
    lo, hi = (p, q) if p < q else (q, p)
    r = exact(rational_between(lo, hi))
    assert lo < Quad(r) < hi
    assert value(lo) < dec(r) < value(hi)


@settings(max_examples=200, deadline=None)
@given(rat, rat, rat)
def test_quadratic_roots_are_roots(a, b, c):
    assume(a != 0 or b != 0)
    roots = quadratic_roots(a, b, c)
    for r in roots:
        assert _eval_poly_quad(a, b, c, r) == (F(0), F(0))
    for x, y in zip(roots, roots[1:]):
        assert not x.same(y)  # each root once (the order is not promised)
    disc = b * b - 4 * a * c
    expected = 1 if a == 0 else (0 if disc < 0 else 1 if disc == 0 else 2)
    assert len(roots) == expected


# exact arithmetic in Q(sqrt d), written here independently of the package
def _mul(x: tuple[F, F], y: tuple[F, F], d: F) -> tuple[F, F]:
    return (x[0] * y[0] + x[1] * y[1] * d, x[0] * y[1] + x[1] * y[0])


def _eval_poly_quad(a: F, b: F, c: F, r: Quad) -> tuple[F, F]:
    x = (r.a, r.b if r.d else F(0))
    d = r.d
    sq = _mul(x, x, d)
    return (a * sq[0] + b * x[0] + c, a * sq[1] + b * x[1])


# --- hypothesis: Mobius maps ---------------------------------------------------------------
coef = st.fractions(min_value=-9, max_value=9, max_denominator=7)
maps = st.builds(Mobius, coef, coef, coef, coef).filter(lambda f: f.a1 * f.b0 - f.a0 * f.b1 != 0)


@settings(max_examples=120, deadline=None)
@given(maps, rat)
def test_mobius_inverse(f, t):
    assume(f.b0 + f.b1 * t != 0)
    u = f(t)
    g = f.inverse()
    assume(g.b0 + g.b1 * u != 0)
    assert g(u) == t
    assert f.inverse().inverse().normalized() == f.normalized()


@settings(max_examples=120, deadline=None)
@given(maps, maps, rat)
def test_mobius_after_is_composition(f, g, t):
    assume(g.b0 + g.b1 * t != 0)
    inner = g(t)
    assume(f.b0 + f.b1 * inner != 0)
    h = f.after(g)
    assert h.b0 + h.b1 * t != 0
    assert h(t) == f(inner)


@settings(max_examples=120, deadline=None)
@given(maps, rat, st.fractions(min_value=F(1, 100), max_value=50, max_denominator=100), st.fractions(-5, 5, max_denominator=30))
def test_mobius_at_quad_is_exact(f, a, d, b):
    assume(b != 0)
    t = Quad(a, b, d)
    x = (a, b)
    den = (f.b0 + f.b1 * a, f.b1 * b)
    assume(den != (F(0), F(0)))
    assume(den[0] ** 2 - den[1] ** 2 * d != 0)
    img = f.at_quad(t)
    assert img.d == d or img.b == 0 or img.d == 0  # stays in Q(sqrt d)
    y = (img.a, img.b if img.d else F(0))
    # f(t) * (b0 + b1 t) == a0 + a1 t, in Q(sqrt d)
    assert _mul(y, den, d) == (f.a0 + f.a1 * a, f.a1 * b)
    assert abs(value(img) - _dec_map(f, value(t))) < Decimal("1e-60")


def _dec_map(f: Mobius, t: Decimal) -> Decimal:
    return (dec(f.a0) + dec(f.a1) * t) / (dec(f.b0) + dec(f.b1) * t)


@settings(max_examples=120, deadline=None)
@given(maps, maps)
def test_meeting_points_are_fixed_points_of_both(f, g):
    assume(f.normalized() != g.normalized())
    for t in meeting_points(f, g):
        x = (t.a, t.b if t.d else F(0))
        d = t.d
        fden = (f.b0 + f.b1 * x[0], f.b1 * x[1])
        gden = (g.b0 + g.b1 * x[0], g.b1 * x[1])
        fnum = (f.a0 + f.a1 * x[0], f.a1 * x[1])
        gnum = (g.a0 + g.a1 * x[0], g.a1 * x[1])
        # fnum/fden == gnum/gden  <=>  fnum*gden == gnum*fden (cross-multiplied in Q(sqrt d))
        assert _mul(fnum, gden, d) == _mul(gnum, fden, d)
