"""The refined cell sampler: every sign condition that a dense exact grid meets is met by a sample,
and no sample lies on a curve (so each sample is inside an open cell)."""
from __future__ import annotations

import random
from fractions import Fraction as F

from flint import fmpq

from lts2smv.abstraction.refined_cells import CTX2, cell_samples

S, U = CTX2.gens()


def _sign(p, s, u) -> int:
    v = p.subs({"s": fmpq(int(s.numerator), int(s.denominator))}).subs({"u": fmpq(int(u.numerator), int(u.denominator))})
    c = v.to_dict().get((0, 0), 0) if not v.is_zero() else 0
    return (c > 0) - (c < 0)


def _random_curve(rng: random.Random):
    """A polynomial of degree <= 2 in each variable, like the refined arrangement's curves."""
    p = S * 0
    for i in range(3):
        for j in range(3):
            if rng.random() < 0.6:
                p += fmpq(rng.randint(-9, 9), rng.randint(1, 4)) * S ** i * U ** j
    return p


def _check(curves, grid: int):
    samples = list(cell_samples(curves, 0, 1, 0, 1))
    got = set()
    for s, u in samples:
        assert 0 < s < 1 and 0 < u < 1
        signs = tuple(_sign(p, F(int(s.numerator), int(s.denominator)), F(int(u.numerator), int(u.denominator))) for p in curves)
        assert 0 not in signs  # inside an open cell
        got.add(signs)
    for i in range(1, grid):
        for j in range(1, grid):
            signs = tuple(_sign(p, F(i, grid), F(j, grid)) for p in curves)
            if 0 not in signs:
                assert signs in got, (i, j)
    return samples


def test_random_arrangements_against_a_dense_grid():
    rng = random.Random(11)
    for _ in range(6):
        curves = [c for c in (_random_curve(rng) for _ in range(4)) if not c.is_constant()]
        _check(curves, 41)


def test_a_thin_cell_between_a_parabola_and_a_line():
    # u = (s - 1/2)^2 + 1/4 and u = 1/4 + 10^-4: a sliver only a few grid columns wide,
    # bounded by the irrational critical values 1/2 -+ 1/100
    curves = [U - (S - fmpq(1, 2)) ** 2 - fmpq(1, 4), U - fmpq(1, 4) - fmpq(1, 10000)]
    samples = _check(curves, 101)
    sliver = [(s, u) for s, u in samples if (s - F(1, 2)) ** 2 + F(1, 4) < u < F(1, 4) + F(1, 10000)]
    assert sliver and all(abs(s - F(1, 2)) < F(1, 100) for s, _ in sliver)


def test_a_cubic_critical_value():
    # u (s + 1) = s^3 + 1/3 meets u = 1/2 where s^3 - s/2 - 1/6 = 0: an irrational cubic root
    curves = [U * (S + 1) - S ** 3 - fmpq(1, 3), U - fmpq(1, 2), U * 2 - S]
    _check(curves, 61)
