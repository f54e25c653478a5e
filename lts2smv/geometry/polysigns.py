"""Exact signs of many polynomials at many rational points: floats with a certified error bound first,
exact rational evaluation only where the bound cannot decide.

Every monomial of the polynomials is evaluated once per point (repeated products of the coordinates),
so a point costs one small matrix product, not one exact evaluation per polynomial.
"""
from __future__ import annotations

from itertools import chain
from typing import Sequence

import numpy as np

from lts2smv.geometry.algebraic import to_fmpq

_U = 2.0 ** -53  # unit roundoff of float64
_TINY = 2.0 ** -1000  # absolute allowance per term, for products that fall into the subnormal range


def signs_at(polys: Sequence, points: Sequence[Sequence]) -> np.ndarray:
    """int8 matrix: sign of ``polys[j]`` (flint fmpq_mpoly / fmpz_mpoly, one context) at ``points[i]``
    (rationals: Fraction, gmpy2 mpq, flint fmpq or int), exactly."""
    out = np.zeros((len(points), len(polys)), np.int8)
    if not polys or not points:
        return out
    terms = [p.to_dict() for p in polys]
    monomials = sorted({e for t in terms for e in t})
    index = {e: n for n, e in enumerate(monomials)}
    coef = np.zeros((len(monomials), len(polys)))
    for j, t in enumerate(terms):
        for e, c in t.items():
            coef[index[e], j] = float(c)
    exps = np.array(monomials, np.int64).reshape(len(monomials), -1)
    width = len(points[0])
    x = np.fromiter(chain.from_iterable(points), float, width * len(points)).reshape(len(points), width)
    degree = int(exps.sum(axis=1).max(initial=0))
    mono = np.ones((len(points), len(monomials)))
    for var in range(exps.shape[1]):
        power = np.ones(len(points))
        for e in range(1, int(exps[:, var].max(initial=0)) + 1):
            power = power * x[:, var]
            mono[:, exps[:, var] == e] *= power[:, None]
    with np.errstate(over="ignore", invalid="ignore"):
        value = mono @ coef
        size = np.abs(mono) @ np.abs(coef)
    # Each coordinate and coefficient carries a relative error of at most 2u (the conversion, rounded or
    # truncated), each product u more: a term is off by at most (3 degree + variables + 3) u of its
    # size, and the sum of T terms adds (T - 1) u of the sum of sizes. Four times that, plus a
    # subnormal allowance per term, bounds the error with a margin.
    n_ops = 3 * degree + exps.shape[1] + 3 + len(monomials)
    bound = 4.0 * n_ops * _U * size + len(monomials) * _TINY
    sure = np.isfinite(value) & np.isfinite(size) & (np.abs(value) > bound)
    out[sure] = np.sign(value[sure]).astype(np.int8)
    for i in np.flatnonzero(~sure.all(axis=1)).tolist():
        at = [to_fmpq(v) for v in points[i]]
        for j in np.flatnonzero(~sure[i]).tolist():
            v = polys[j](*at)
            out[i, j] = (v > 0) - (v < 0)
    return out

