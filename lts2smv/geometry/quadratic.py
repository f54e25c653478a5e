"""Exact real numbers a + b*sqrt(d) with rational a, b, d: comparisons and rational separation.

Meeting points of two moving events solve quadratics, so their positions are such numbers;
they are ordered exactly with rational arithmetic, never by sampling.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import isqrt

from gmpy2 import mpq


def _sign(x: Fraction) -> int:
    return (x > 0) - (x < 0)


def _sign_p_q_sqrt(p: Fraction, q: Fraction, c: Fraction) -> int:
    """Sign of p + q*sqrt(c), c >= 0."""
    sp, sq = _sign(p), _sign(q) if c else 0
    if sq == 0:
        return sp
    if sp == 0 or sp == sq:
        return sq
    return sp * _sign(p * p - q * q * c)


@dataclass(frozen=True, slots=True)
class Quad:
    """The real number a + b*sqrt(d) (d >= 0; b = 0 for rationals)."""

    a: Fraction
    b: Fraction | int = 0  # the int 0 for rationals: tested without a Fraction's Python-level methods
    d: Fraction | int = 0

    @staticmethod
    def of(x: Fraction | int) -> "Quad":
        return Quad(Fraction(x))

    @property
    def is_rational(self) -> bool:
        return self.b == 0 or self.d == 0

    def sign_minus(self, other: "Quad") -> int:
        """Sign of self - other, exactly."""
        p = self.a - other.a
        if (not self.b or not self.d) and (not other.b or not other.d):
            return (p > 0) - (p < 0)
        q1, c1 = (self.b, self.d) if not self.is_rational else (Fraction(0), Fraction(0))
        q2, c2 = (-other.b, other.d) if not other.is_rational else (Fraction(0), Fraction(0))
        if c1 == 0 or q1 == 0:
            return _sign_p_q_sqrt(p, q2, c2)
        if c2 == 0 or q2 == 0 or c1 == c2:
            return _sign_p_q_sqrt(p, q1 + (q2 if c1 == c2 else 0), c1)
        # sign(p + w), w = q1 sqrt(c1) + q2 sqrt(c2)
        sw1, sw2 = _sign(q1), _sign(q2)
        if sw1 == sw2:
            sw = sw1
        else:
            sw = sw1 * _sign(q1 * q1 * c1 - q2 * q2 * c2)
        sp = _sign(p)
        if sw == 0:
            return sp
        if sp == 0 or sp == sw:
            return sw
        # |p| vs |w|: p^2 - w^2 = (p^2 - q1^2 c1 - q2^2 c2) - 2 q1 q2 sqrt(c1 c2)
        return sp * _sign_p_q_sqrt(p * p - q1 * q1 * c1 - q2 * q2 * c2, -2 * q1 * q2, c1 * c2)

    def __lt__(self, other: "Quad") -> bool:
        return self.sign_minus(other) < 0

    def __le__(self, other: "Quad") -> bool:
        return self.sign_minus(other) <= 0

    def __gt__(self, other: "Quad") -> bool:
        return self.sign_minus(other) > 0

    def __ge__(self, other: "Quad") -> bool:
        return self.sign_minus(other) >= 0

    def same(self, other: "Quad") -> bool:
        return self.sign_minus(other) == 0

    def bounds(self, bits: int) -> tuple[Fraction, Fraction]:
        """Rationals lo <= self <= hi with hi - lo about 2**-bits * |b|."""
        if self.is_rational:
            return self.a, self.a
        scale = 1 << bits
        num = self.d.numerator * self.d.denominator
        root = isqrt(num * scale * scale)
        lo = mpq(root, scale * self.d.denominator)
        hi = mpq(root + 1, scale * self.d.denominator)
        if self.b > 0:
            return self.a + self.b * lo, self.a + self.b * hi
        return self.a + self.b * hi, self.a + self.b * lo

def rational_between(lo: Quad, hi: Quad) -> Fraction:
    """A rational strictly between lo < hi, with a small denominator where possible."""
    if lo.is_rational and hi.is_rational:
        return (lo.a + hi.a) / 2
    bits = 8
    while True:
        _, lo_up = lo.bounds(bits)
        hi_down, _ = hi.bounds(bits)
        if lo_up < hi_down:
            return (lo_up + hi_down) / 2
        bits *= 2


def quadratic_roots(a: Fraction, b: Fraction, c: Fraction) -> list[Quad]:
    """Real roots of a t^2 + b t + c = 0 (a, b not both zero), each once."""
    if a == 0:
        return [] if b == 0 else [Quad(-c / b)]
    a, b, c = mpq(a), mpq(b), mpq(c)
    disc = b * b - 4 * a * c
    if disc < 0:
        return []
    if disc == 0:
        return [Quad(-b / (2 * a))]
    num, den = disc.numerator, disc.denominator
    rn, rd = isqrt(num), isqrt(den)
    if rn * rn == num and rd * rd == den:
        r = mpq(rn, rd)
        return [Quad((-b - r) / (2 * a)), Quad((-b + r) / (2 * a))]
    half = 1 / (2 * a)
    return [Quad(-b * half, -abs(half), disc), Quad(-b * half, abs(half), disc)]
