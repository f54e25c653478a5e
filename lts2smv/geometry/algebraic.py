"""Exact real roots of univariate rational polynomials: certified isolation and rational samples.

Critical values of the refined cell arrangement (docs/refinement.md) are roots of resultants and
discriminants of degree above 2. python-flint isolates them: its complex root finder returns
disjoint balls, each certified to hold exactly one root, real roots with an exact zero imaginary
part; the balls are refined (more precision) until every one is separated from its neighbours and
from the ends of the range. Quadratics are isolated by integer square roots instead (exact bounds of
sqrt(d)), and ``samples_between_roots`` of factors of degree <= 2 takes the quadratic fast path
(exact a + b sqrt(d)).
"""
from __future__ import annotations

from fractions import Fraction
from math import floor
from typing import Iterable, Sequence

import flint
from flint import fmpq, fmpq_poly, fmpz_poly
from gmpy2 import isqrt, mpq, mpz

from lts2smv.geometry.quadratic import Quad, quadratic_roots, rational_between

Rational = Fraction | mpq


def to_fmpq(x) -> fmpq:
    """An exact rational (int, Fraction, mpq or fmpq) as fmpq."""
    if isinstance(x, fmpq):
        return x
    x = mpq(x)
    return fmpq(int(x.numerator), int(x.denominator))


def to_mpq(x: fmpq) -> mpq:
    return mpq(int(x.p), int(x.q))


def irreducible_factors(polys: Iterable[fmpq_poly]) -> list[fmpz_poly]:
    """The distinct irreducible factors of positive degree (primitive, positive leading coefficient)."""
    seen: dict[tuple, fmpz_poly] = {}
    for p in polys:
        if p.is_zero():
            raise ValueError("the zero polynomial has no isolated roots")
        if p.degree() < 1:
            continue
        num = fmpz_poly(p.numer())
        for f, _ in num.factor()[1]:
            if f.leading_coefficient() < 0:
                f = -f
            seen.setdefault(tuple(int(c) for c in f.coeffs()), f)
    return [seen[key] for key in sorted(seen)]


def simplest_rational(x: mpq, y: mpq) -> mpq:
    """The rational with the smallest denominator strictly between x < y (continued fractions)."""
    if x < 0 < y:
        return mpq(0)
    if y <= 0:
        return -simplest_rational(-y, -x)
    # x = a/b, y = c/d. Peel the common partial quotients n of x and y (x, y <- 1/(y - n), 1/(x - n))
    # until an integer lies strictly between them; the result is n0 + 1/(n1 + ... + 1/last).
    # With n = floor(x), r = a - n b and t = c - n d: n + 1 < y iff d < t, and x = n iff r = 0.
    a, b, c, d = x.numerator, x.denominator, y.numerator, y.denominator  # gmpy2 integers: faster than ints here
    terms = []
    while True:
        n, r = divmod(a, b)
        t = c - n * d
        if d < t:
            last = (n + 1, 1)
            break
        if not r:  # x = n: n + 1/m with m = floor(1/(y - n)) + 1
            m = d // t + 1
            last = (n * m + 1, m)
            break
        terms.append(n)
        a, b, c, d = d, t, b, r
    p, q = last
    for n in reversed(terms):
        p, q = n * p + q, p
    return mpq(p, q)


def simplest_between(x: Rational, y: Rational) -> mpq:
    """A rational strictly between x < y with a small denominator."""
    x, y = mpq(x), mpq(y)
    if not x < y:
        raise ValueError("empty interval")
    q = simplest_rational(x, y)
    assert x < q < y
    return mpq(q)


def _pow2(m, e) -> mpq:
    m, e = int(m), int(e)
    return mpq(m << e) if e >= 0 else mpq(m, 1 << -e)


def _ball(z) -> tuple[mpq, mpq]:
    """Exact rational bounds of a real arb ball."""
    mid, rad = _pow2(*z.mid().man_exp()), _pow2(*z.rad().man_exp())
    return mid - rad, mid + rad


def real_root_balls(f: fmpz_poly, prec: int) -> list[tuple[mpq, mpq]]:
    """Isolating rational intervals [l, u] of the real roots of the squarefree f at precision prec
    (degree 1, and rational roots of degree 2: the exact root, l == u; degree 2: ``_quadratic_balls``;
    above: certified by flint's complex root finder)."""
    if f.degree() == 1:
        c0, c1 = (int(c) for c in f.coeffs())
        r = mpq(-c0, c1)
        return [(r, r)]
    if f.degree() == 2:
        return _quadratic_balls(*(mpz(int(c)) for c in f.coeffs()), prec)
    old = flint.ctx.prec
    flint.ctx.prec = prec
    try:
        roots = f.complex_roots()
    finally:
        flint.ctx.prec = old
    out = []
    for z, mult in roots:
        if mult != 1:
            raise AssertionError("a squarefree polynomial has a multiple root")
        if z.imag.is_zero():
            out.append(_ball(z.real))
    return out


def _quadratic_balls(c0: mpz, c1: mpz, c2: mpz, prec: int) -> list[tuple[mpq, mpq]]:
    """``real_root_balls`` of c2 x^2 + c1 x + c0 by integer square roots: exact, and about eight times
    faster than the complex root finder; in increasing order.

    With D = c1^2 - 4 c0 c2 not a square and S = isqrt(D 4^prec), sqrt(D) lies strictly between
    S / 2^prec and (S + 1) / 2^prec, so each root (-c1 -+ sqrt(D)) / (2 c2) lies strictly inside the
    interval those bounds give; c2 > 0 after a change of sign, so the first root is the smaller.
    """
    if c2 < 0:
        c0, c1, c2 = -c0, -c1, -c2
    d = c1 * c1 - 4 * c0 * c2
    if d < 0:
        return []
    if d == 0:
        raise AssertionError("a squarefree polynomial has a multiple root")
    s = isqrt(d)
    if s * s == d:
        return [(r, r) for r in (mpq(-c1 - s, 2 * c2), mpq(-c1 + s, 2 * c2))]
    s = isqrt(d << (2 * prec))
    base, den = -c1 << prec, (2 * c2) << prec
    return [(mpq(base - s - 1, den), mpq(base - s, den)), (mpq(base + s, den), mpq(base + s + 1, den))]


def _fraction(q: mpq) -> Fraction:
    return Fraction(int(q.numerator), int(q.denominator))


def real_roots_in(polys: Sequence[fmpq_poly], lo: Rational, hi: Rational) -> list[tuple[Fraction, Fraction]]:
    """Disjoint sorted isolating intervals (l, u), lo < l <= u < hi, one per distinct real root in (lo, hi).

    l == u means the root is that rational. Roots equal to lo or hi are left out.
    """
    lo_f, hi_f = Fraction(int(mpq(lo).numerator), int(mpq(lo).denominator)), Fraction(int(mpq(hi).numerator), int(mpq(hi).denominator))
    factors = irreducible_factors(polys)
    prec = 64
    while True:
        boxes = []
        ok = True
        for f in factors:
            for l, u in real_root_balls(f, prec):
                if u < lo_f or l > hi_f or (l == u and (l == lo_f or l == hi_f)):
                    continue
                if l > lo_f and u < hi_f:
                    boxes.append((l, u))
                else:
                    ok = False  # the ball touches an end: refine
        boxes.sort()
        if ok and all(x[1] < y[0] for x, y in zip(boxes, boxes[1:])):
            return [(_fraction(l), _fraction(u)) for l, u in boxes]
        prec *= 2


def samples_between_roots(polys: Sequence[fmpq_poly], lo: Rational, hi: Rational) -> list[mpq]:
    """One rational inside each open piece of (lo, hi) cut at the polynomials' real roots, in order.

    Degree <= 2 factors only: the exact quadratic fast path; otherwise certified isolation.
    """
    factors = irreducible_factors(polys)
    if all(f.degree() <= 2 for f in factors):
        roots = []
        for f in factors:
            c = [Fraction(int(x)) for x in f.coeffs()] + [Fraction(0)] * 2
            roots.extend(q for q in quadratic_roots(c[2], c[1], c[0]) if Quad(mpq(lo)) < q < Quad(mpq(hi)))
        roots.sort()
        bounds = [Quad(mpq(lo)), *roots, Quad(mpq(hi))]
        return [mpq(rational_between(x, y)) for x, y in zip(bounds, bounds[1:])]
    boxes = real_roots_in(polys, lo, hi)
    ends = [mpq(lo), *(v for l, u in boxes for v in (l, u)), mpq(hi)]
    out = []
    for i in range(0, len(ends), 2):
        out.append(simplest_between(ends[i], ends[i + 1]))
    return out
