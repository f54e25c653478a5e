"""Certified real root isolation: samples fall strictly between hand-known roots, one per piece."""
from __future__ import annotations

import random
from fractions import Fraction as F

from flint import fmpq_poly, fmpz_poly
from gmpy2 import isqrt, mpq

from lts2smv.geometry.algebraic import real_root_balls, real_roots_in, samples_between_roots, simplest_between


def _poly_with_roots(rational=(), squares=(), cubes=()):
    """(x - r) for rationals, (x^2 - d) for squares, (x^3 - d) for cubes; and the known real roots as floats."""
    p = fmpq_poly([1])
    roots = []
    for r in rational:
        p *= fmpq_poly([-r.numerator, r.denominator])
        roots.append(float(r))
    for d in squares:
        p *= fmpq_poly([-d, 0, 1])
        roots += [d ** 0.5, -(d ** 0.5)]
    for d in cubes:
        p *= fmpq_poly([-d, 0, 0, 1])
        roots.append(d ** (1 / 3))
    return p, roots


def _value(p: fmpq_poly, x: mpq) -> F:
    return sum(F(int(c.p), int(c.q)) * F(int(x.numerator), int(x.denominator)) ** i for i, c in enumerate(p.coeffs()))


def test_samples_separate_known_roots():
    # roots in (0, 3): 3/7, 2^(1/3) ~ 1.26, sqrt 2 ~ 1.414, 5^(1/3) ~ 1.71, sqrt 5 ~ 2.236; and -sqrt 2, -sqrt 5 outside
    p, roots = _poly_with_roots(rational=[F(3, 7), F(7, 2)], squares=[2, 5], cubes=[2, 5])
    inside = sorted(r for r in roots if 0 < r < 3)
    samples = samples_between_roots([p], 0, 3)
    assert len(samples) == len(inside) + 1
    bounds = [0.0, *inside, 3.0]
    for s, lo, hi in zip(samples, bounds, bounds[1:]):
        assert lo < float(s) < hi
        assert _value(p, s) != 0
    # the sign alternates between pieces: every root is simple and isolated
    signs = [_value(p, s) > 0 for s in samples]
    assert all(a != b for a, b in zip(signs, signs[1:]))


def test_roots_at_the_ends_and_close_pairs():
    # 1 is a root at the end (left out); 1 + 10^-30 and 1 + 2*10^-30 are two nearly equal roots
    e = F(1, 10 ** 30)
    p, _ = _poly_with_roots(rational=[F(1), 1 + e, 1 + 2 * e], cubes=[3])
    boxes = real_roots_in([p], 1, 2)
    assert len(boxes) == 3  # 1 + e, 1 + 2e, 3^(1/3) ~ 1.442
    assert boxes[0] == (1 + e, 1 + e) and boxes[1] == (1 + 2 * e, 1 + 2 * e)
    samples = samples_between_roots([p], 1, 2)
    assert len(samples) == 4 and 1 < samples[0] < 1 + e < samples[1] < 1 + 2 * e < samples[2]


def test_several_polynomials_share_roots_once():
    a, _ = _poly_with_roots(squares=[2], cubes=[2])
    b, _ = _poly_with_roots(squares=[2, 3], cubes=[7])
    samples = samples_between_roots([a, b, a * b], 0, 2)
    # distinct roots in (0, 2): 2^(1/3), sqrt 2, sqrt 3, 7^(1/3) ~ 1.913
    assert len(samples) == 5


def test_simplest_between_is_strict_and_small():
    rng = random.Random(3)
    for _ in range(500):
        x = F(rng.randint(-1000, 1000), rng.randint(1, 97))
        y = x + F(rng.randint(1, 50), rng.randint(1, 10 ** 6))
        q = simplest_between(x, y)
        assert x < q < y
        den = int(q.denominator)
        # no rational with a smaller denominator lies strictly between
        for d in range(1, min(den, 200)):
            n = (x * d).__floor__() + 1
            assert not (F(n, d) < y), (x, y, q)


def _simplest_by_search(x: F, y: F) -> F:
    """The rational strictly between x < y with the smallest denominator, then the smallest |numerator|."""
    d = 1
    while True:
        inside = [F(n, d) for n in range((x * d).__floor__() + 1, (y * d).__ceil__()) if x < F(n, d) < y]
        if inside:
            return min(inside, key=abs)
        d += 1


def test_simplest_rational_is_the_searched_one():
    """Against a search over denominators: integer and negative ends, intervals holding integers or 0."""
    rng = random.Random(11)
    for _ in range(3000):
        kind = rng.randrange(4)
        if kind == 0:  # an integer end
            x = F(rng.randint(-6, 6))
            y = x + F(rng.randint(1, 40), rng.randint(1, 400))
        elif kind == 1:
            y = F(rng.randint(-6, 6))
            x = y - F(rng.randint(1, 40), rng.randint(1, 400))
        else:
            x = F(rng.randint(-3000, 3000), rng.randint(1, 300))
            y = x + F(rng.randint(1, 3000), rng.randint(1, 3000 if kind == 2 else 40))
        assert simplest_between(x, y) == _simplest_by_search(x, y), (x, y)


def _exact_side(c: tuple[int, int, int], q) -> int:
    """The sign of c2 x^2 + c1 x + c0 at the rational q, exactly."""
    x = F(int(q.numerator), int(q.denominator))
    v = c[2] * x * x + c[1] * x + c[0]
    return (v > 0) - (v < 0)


def test_quadratic_balls_isolate_each_root():
    # Integer square roots, not the complex root finder: each interval holds exactly one sign change of
    # the polynomial (exact evaluation at its ends), the two are disjoint and ordered, and a rational
    # root (a square discriminant) is given exactly.
    rng = random.Random(11)
    checked = 0
    for _ in range(3000):
        c = (rng.randint(-10 ** 6, 10 ** 6), rng.randint(-10 ** 6, 10 ** 6), rng.choice([-1, 1]) * rng.randint(1, 10 ** 6))
        d = c[1] ** 2 - 4 * c[0] * c[2]
        if d == 0:
            continue
        balls = real_root_balls(fmpz_poly(list(c)), 64)
        assert len(balls) == (2 if d > 0 else 0)
        if d < 0:
            continue
        checked += 1
        (l1, u1), (l2, u2) = balls
        assert l1 <= u1 < l2 <= u2
        for l, u in balls:
            if l == u:
                assert _exact_side(c, l) == 0 and isqrt(d) ** 2 == d
            else:
                assert _exact_side(c, l) * _exact_side(c, u) == -1
                assert u - l < mpq(1, 2 ** 64)
    assert checked > 1000


def test_quadratic_balls_by_hand():
    # 2x^2 - 3x + 1 = (2x - 1)(x - 1): exact roots 1/2 and 1; -x^2 + 2: -sqrt 2 and sqrt 2
    assert real_root_balls(fmpz_poly([1, -3, 2]), 64) == [(mpq(1, 2), mpq(1, 2)), (mpq(1), mpq(1))]
    (l1, u1), (l2, u2) = real_root_balls(fmpz_poly([2, 0, -1]), 8)
    assert l2 < mpq(1414213, 10 ** 6) < u2 and -u2 == l1 and -l2 == u1
    assert u2 - l2 == mpq(1, 2 ** 9)
    assert real_root_balls(fmpz_poly([1, 0, 1]), 64) == []
