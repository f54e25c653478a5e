"""Fractional-linear maps t -> (a0 + a1 t) / (b0 + b1 t) with rational coefficients.

Central projection through a fixed vertex maps one edge's parameter to another's by such a
map, so every event between two robots is a graph of one of them.
"""
from __future__ import annotations

from fractions import Fraction
from typing import NamedTuple

from lts2smv.geometry.quadratic import Quad, quadratic_roots

ZERO, ONE = Fraction(0), Fraction(1)


class Mobius(NamedTuple):
    a0: Fraction
    a1: Fraction
    b0: Fraction
    b1: Fraction

    def __call__(self, t: Fraction) -> Fraction:
        return (self.a0 + self.a1 * t) / (self.b0 + self.b1 * t)

    def at_quad(self, t: Quad) -> Quad:
        """The image of an exact quadratic number (stays in the same field)."""
        if t.is_rational:
            return Quad(self(t.a))
        p, q = self.a0 + self.a1 * t.a, self.a1 * t.b
        r, s = self.b0 + self.b1 * t.a, self.b1 * t.b
        den = r * r - s * s * t.d
        return Quad((p * r - q * s * t.d) / den, (q * r - p * s) / den, t.d)

    def inverse(self) -> "Mobius":
        return Mobius(self.a0, -self.b0, -self.a1, self.b1)

    def after(self, inner: "Mobius") -> "Mobius":
        """self o inner."""
        return Mobius(
            self.a0 * inner.b0 + self.a1 * inner.a0,
            self.a0 * inner.b1 + self.a1 * inner.a1,
            self.b0 * inner.b0 + self.b1 * inner.a0,
            self.b0 * inner.b1 + self.b1 * inner.a1,
        )

    @property
    def slope_sign(self) -> int:
        """+1 increasing, -1 decreasing, 0 constant (on any interval without a pole)."""
        d = self.a1 * self.b0 - self.a0 * self.b1
        return (d > 0) - (d < 0)

    def normalized(self) -> "Mobius":
        """Coefficients scaled so equal maps compare equal."""
        for c in self:
            if c != 0:
                return Mobius(*(x / c for x in self))
        return self


IDENTITY = Mobius(ZERO, ONE, ONE, ZERO)


def meeting_points(f: Mobius, g: Mobius) -> list[Quad]:
    """All real t with f(t) = g(t) (none when f and g are the same map)."""
    a = f.a1 * g.b1 - g.a1 * f.b1
    b = f.a0 * g.b1 + f.a1 * g.b0 - g.a0 * f.b1 - g.a1 * f.b0
    c = f.a0 * g.b0 - g.a0 * f.b0
    if a == 0 and b == 0:
        return []
    return quadratic_roots(a, b, c)


