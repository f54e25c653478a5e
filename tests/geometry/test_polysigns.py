"""Signs of polynomials at rational points (``geometry.polysigns``) against one exact evaluation each."""
from __future__ import annotations

import random
from fractions import Fraction as F

import numpy as np
from flint import fmpq, fmpq_mpoly_ctx, fmpz_mpoly_ctx
from gmpy2 import mpq

from lts2smv.geometry import polysigns
from lts2smv.geometry.polysigns import signs_at

CTX = fmpq_mpoly_ctx.get(("x", "y", "z"))


def _exact(polys, point) -> list[int]:
    at = [fmpq(int(F(v).numerator), int(F(v).denominator)) for v in point]
    return [int((v > 0) - (v < 0)) for v in (p(*at) for p in polys)]


def _random_poly(rnd: random.Random):
    x, y, z = CTX.gens()
    p = CTX.from_dict({(0, 0, 0): 0})
    for _ in range(rnd.randint(1, 8)):
        e = [rnd.randint(0, 2) for _ in range(3)]
        c = fmpq(rnd.randint(-10**6, 10**6), rnd.randint(1, 10**6))
        p += c * x ** e[0] * y ** e[1] * z ** e[2]
    return p


def test_random_polynomials_at_random_points():
    rnd = random.Random(7)
    polys = [_random_poly(rnd) for _ in range(30)]
    points = [tuple(F(rnd.randint(-10**9, 10**9), rnd.randint(1, 10**9)) for _ in range(3)) for _ in range(200)]
    got = signs_at(polys, points)
    assert got.dtype == np.int8 and got.shape == (200, 30)
    assert got.tolist() == [_exact(polys, p) for p in points]


def test_zeros_and_near_zeros_are_exact():
    """Points on a zero set give 0 and points a hair off it the exact side, where floats cannot tell."""
    x, y, z = CTX.gens()
    third, hair = F(1, 3), F(1, 10**30)
    polys = [x - fmpq(1, 3), (x - fmpq(1, 3)) * (y - fmpq(2, 7)) - z * z, x * y - fmpq(2, 21), x * 0 + 1]
    points = [(third, F(2, 7), F(0)), (third + hair, F(2, 7) + hair, hair), (third - hair, F(2, 7), F(0)),
              (third, F(2, 7) + hair, F(1, 10**20))]
    got = signs_at(polys, points)
    want = [_exact(polys, p) for p in points]
    assert got.tolist() == want
    assert want[0][:3] == [0, 0, 0] and want[1][0] == 1 and want[2][0] == -1 and want[3][1] == -1


def test_an_uncertified_bound_would_be_wrong(monkeypatch):
    """Points exactly on x y = 2/21: the bound sends them to the exact evaluation (0). Without it the
    rounded products decide, and some come out nonzero."""
    x, y, z = CTX.gens()
    polys = [x * y - fmpq(2, 21)]
    points = [(F(n, 97), F(2, 21) / F(n, 97), F(0)) for n in range(1, 97)]
    assert signs_at(polys, points).tolist() == [_exact(polys, p) for p in points] == [[0]] * 96
    monkeypatch.setattr(polysigns, "_U", 0.0)
    monkeypatch.setattr(polysigns, "_TINY", 0.0)
    assert signs_at(polys, points).any()


def test_point_and_coefficient_kinds():
    """Coordinates as Fraction, mpq, fmpq or int; integer polynomials too; empty inputs."""
    x, y = fmpz_mpoly_ctx.get(("a", "b")).gens()
    polys = [x * x - 2 * y, x - y + 1]
    points = [(F(3, 2), mpq(1, 1)), (fmpq(1, 5), 2), (1, 1)]
    assert signs_at(polys, points).tolist() == [[1, 1], [-1, -1], [-1, 1]]
    assert signs_at(polys, []).shape == (0, 2) and signs_at([], points).shape == (3, 0)
