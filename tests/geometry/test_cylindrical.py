"""The open-CAD sampler meets every open cell: checked against dense exact grids and hand-made regions.

Polynomials are written here as {exponents: integer coefficient} and evaluated with Fraction arithmetic,
independently of flint and of the module; flint only builds the input.
"""
from __future__ import annotations

from fractions import Fraction as F
from itertools import product
from functools import lru_cache
from math import gcd

import pytest
from flint import fmpq, fmpq_mpoly_ctx, fmpz_mpoly_ctx
from hypothesis import given, settings, strategies as st

from lts2smv.geometry import cylindrical
from lts2smv.geometry.cylindrical import open_cell_samples

NAMES = ("x", "y", "z")


def ctx_of(n: int):
    return fmpq_mpoly_ctx.get(NAMES[:n])


def to_flint(poly: dict, n: int):
    return ctx_of(n).from_dict({e: fmpq(int(c.numerator), int(c.denominator)) for e, c in poly.items()})


def value(poly: dict, point) -> F:
    total = F(0)
    for e, c in poly.items():
        term = F(c)
        for v, k in zip(point, e):
            term *= v ** k
        total += term
    return total


def sign(v: F) -> int:
    return (v > 0) - (v < 0)


def integer_form(poly: dict, den: int):
    """poly(p / den) * den^deg * (lcm of coefficient denominators), as [(integer coefficient, exponents)]."""
    deg, terms = _scaled(tuple(sorted(poly.items())))
    return [(c * den ** (deg - d), e) for c, e, d in terms]


@lru_cache(maxsize=None)
def _scaled(items):
    deg = max(sum(e) for e, _ in items)
    scale = 1
    for _, c in items:
        scale = scale * F(c).denominator // gcd(scale, F(c).denominator)
    return deg, [(int(F(c) * scale), e, sum(e)) for e, c in items]


def integer_sign(form, ints) -> int:
    total = 0
    for c, e in form:
        term = c
        for v, k in zip(ints, e):
            term *= v ** k
        total += term
    return (total > 0) - (total < 0)


def pattern(polys, point) -> tuple[int, ...]:
    """The signs of the polynomials at a rational point, in integer arithmetic (same signs as value())."""
    den = 1
    for v in point:
        den = den * v.denominator // gcd(den, v.denominator)
    ints = [int(v * den) for v in point]
    return tuple(integer_sign(integer_form(p, den), ints) for p in polys)


def test_integer_signs_agree_with_fraction_values():
    poly = {(2, 0): F(1, 3), (0, 1): -2, (0, 0): F(5, 7), (1, 1): 4}
    for point in product([F(-3, 2), F(0), F(2, 5), F(7, 3)], repeat=2):
        assert pattern([poly], point) == (sign(value(poly, point)),)


def samples_of(polys: list[dict], box, n: int):
    return open_cell_samples([to_flint(p, n) for p in polys], box)


def check_basic(polys, box, samples):
    """Strictly inside the box, off every zero set, sorted, no duplicates."""
    assert samples, "an open box always has a cell"
    assert samples == sorted(samples) and len(set(samples)) == len(samples)
    for point in samples:
        assert all(isinstance(v, F) for v in point)
        assert all(lo < v < hi for v, (lo, hi) in zip(point, box)), point
        assert 0 not in pattern(polys, point), point


def grid(box, m: int):
    """m interior points per side, at irregular offsets (not the sampler's simple rationals)."""
    axes = [[lo + (hi - lo) * F(2 * i + 1, 2 * m) + (hi - lo) * F(1, 7919 * m) for i in range(m)] for lo, hi in box]
    return product(*axes)


def check_grid(polys, box, samples, m: int):
    """Every sign pattern without zeros at a point of the m^n grid is met by a sample."""
    found = {pattern(polys, p) for p in samples}
    points = list(grid(box, m))
    den = 1
    for v in {v for p in points for v in p}:
        den = den * v.denominator // gcd(den, v.denominator)
    forms = [integer_form(p, den) for p in polys]
    for point in points:
        pat = tuple(integer_sign(form, [int(v * den) for v in point]) for form in forms)
        if 0 not in pat:
            assert pat in found, (pat, point)


# --- random polynomial sets ------------------------------------------------------------------------

def poly_strategy(n: int, max_deg: int):
    exps = st.tuples(*[st.integers(0, max_deg)] * n)
    return st.dictionaries(exps, st.integers(-3, 3).filter(bool), min_size=1, max_size=5).filter(
        lambda p: any(any(e) for e in p))


def box_strategy(n: int):
    side = st.tuples(st.integers(-6, 2), st.integers(1, 6)).map(lambda t: (F(t[0], 2), F(t[0] + t[1], 2)))
    return st.tuples(*[side] * n)


GRID = {1: 300, 2: 36, 3: 13}
DEG = {1: 4, 2: 3, 3: 2}


@pytest.mark.parametrize("n", [1, 2, 3])
def test_random_sets_meet_every_grid_sign_pattern(n):
    @settings(max_examples={1: 60, 2: 40, 3: 25}[n])
    @given(st.lists(poly_strategy(n, DEG[n]), min_size=1, max_size=3), box_strategy(n))
    def run(polys, box):
        samples = samples_of(polys, box, n)
        check_basic(polys, box, samples)
        check_grid(polys, box, samples, GRID[n])

    run()


def trilinear(coeffs):
    """A multilinear form in x, y, z (like a concurrency determinant D) from 8 coefficients."""
    return {e: F(c) for e, c in zip(product((0, 1), repeat=3), coeffs) if c}


@settings(max_examples=12)
@given(st.lists(st.lists(st.integers(-4, 4), min_size=8, max_size=8), min_size=4, max_size=4))
def test_trilinear_forms_and_their_meeting_curves(rows):
    """D-like polynomials: two roots t = -B/A of multilinear D = A t + B meet where B1 A2 - B2 A1 = 0."""
    forms = [trilinear(r) for r in rows]
    if any(not any(any(e) for e in f) for f in forms):
        return
    a1, b1, a2, b2 = (to_flint(f, 3) for f in forms)
    meet = b1 * a2 - b2 * a1
    if meet.is_constant():
        return
    polys = forms + [{tuple(map(int, e)): F(int(c.p), int(c.q)) for e, c in meet.to_dict().items()}]
    box = ((F(0), F(1)), (F(-1, 2), F(1, 2)), (F(1, 3), F(2)))
    samples = samples_of(polys, box, 3)
    check_basic(polys, box, samples)
    check_grid(polys, box, samples, 12)


# --- hand cases --------------------------------------------------------------------------------------

def region_hits(samples, predicate) -> int:
    return sum(1 for p in samples if predicate(*p))


CIRCLE = {(2, 0): 1, (0, 2): 1, (0, 0): -1}


def test_circle_and_line_four_regions():
    line = {(1, 0): 1, (0, 1): -1}  # y = x cuts the disc and the outside in two each
    box = ((F(-2), F(2)), (F(-2), F(2)))
    samples = samples_of([CIRCLE, line], box, 2)
    check_basic([CIRCLE, line], box, samples)
    inside = lambda x, y: x * x + y * y < 1
    for pred in (lambda x, y: inside(x, y) and y > x, lambda x, y: inside(x, y) and y < x,
                 lambda x, y: not inside(x, y) and y > x, lambda x, y: not inside(x, y) and y < x):
        assert region_hits(samples, pred) >= 1
    # the cylindrical cells: x critical at -1, -1/sqrt2, 1/sqrt2, 1 -> 5 columns with 2, 4, 4, 4, 2 cells
    assert len(samples) == 16
    xs = sorted({p[0] for p in samples})
    assert len(xs) == 5 and -2 < xs[0] < -1 < xs[1] < -F(7072, 10000) and F(7071, 10000) < xs[3] < 1 < xs[4]


def test_same_sign_pattern_in_several_regions():
    cross = {(2, 0): 1, (0, 2): -1}  # x^2 - y^2: four regions, two of each sign
    box = ((F(-1), F(1)), (F(-1), F(1)))
    samples = samples_of([cross], box, 2)
    check_basic([cross], box, samples)
    for pred in (lambda x, y: x > abs(y), lambda x, y: -x > abs(y), lambda x, y: y > abs(x), lambda x, y: -y > abs(x)):
        assert region_hits(samples, pred) >= 1


def test_sphere_and_plane():
    sphere = {(2, 0, 0): 1, (0, 2, 0): 1, (0, 0, 2): 1, (0, 0, 0): -1}
    plane = {(1, 0, 0): 1, (0, 1, 0): 1, (0, 0, 1): 1, (0, 0, 0): F(-1, 2)}
    box = ((F(-2), F(2)),) * 3
    samples = samples_of([sphere, plane], box, 3)
    check_basic([sphere, plane], box, samples)
    inside = lambda x, y, z: x * x + y * y + z * z < 1
    above = lambda x, y, z: x + y + z > F(1, 2)
    for want_in, want_above in product((True, False), repeat=2):
        assert region_hits(samples, lambda *p: inside(*p) == want_in and above(*p) == want_above) >= 1
    check_grid([sphere, plane], box, samples, 14)


def test_tangent_circles_and_line():
    """Tangencies: circle tangent to y = 1 and two circles touching at (1, 0); thin regions near the contacts."""
    line = {(0, 1): 1, (0, 0): -1}
    other = {(2, 0): 1, (1, 0): -4, (0, 2): 1, (0, 0): 3}  # (x-2)^2 + y^2 = 1 touches the unit circle at (1, 0)
    box = ((F(-2), F(4)), (F(-2), F(2)))
    polys = [CIRCLE, other, line]
    samples = samples_of(polys, box, 2)
    check_basic(polys, box, samples)
    check_grid(polys, box, samples, 40)
    inside1 = lambda x, y: x * x + y * y < 1
    inside2 = lambda x, y: (x - 2) ** 2 + y * y < 1
    for pred in (inside1, inside2, lambda x, y: y > 1,
                 lambda x, y: y < 1 and not inside1(x, y) and not inside2(x, y)):
        assert region_hits(samples, pred) >= 1


def test_narrow_sliver_between_close_curves():
    """y = x^2 and y = x^2 + 1/1000: a sliver far thinner than any grid spacing here."""
    lower = {(0, 1): 1, (2, 0): -1}
    upper = {(0, 1): 1000, (2, 0): -1000, (0, 0): -1}
    box = ((F(-1), F(1)), (F(-1), F(2)))
    samples = samples_of([lower, upper], box, 2)
    check_basic([lower, upper], box, samples)
    assert region_hits(samples, lambda x, y: x * x < y < x * x + F(1, 1000)) >= 1


def test_nullification_on_a_slice():
    """x z - y vanishes identically on the fibre x = y = 0; (x - 1/3)(y - z) vanishes on the slice x = 1/3."""
    f = {(1, 0, 1): 1, (0, 1, 0): -1}
    g = {(1, 1, 0): 3, (1, 0, 1): -3, (0, 1, 0): -1, (0, 0, 1): 1}  # 3 (x - 1/3)(y - z)
    box = ((F(-1), F(1)),) * 3
    samples = samples_of([f, g], box, 3)
    check_basic([f, g], box, samples)
    check_grid([f, g], box, samples, 14)
    for sx, sy in product((1, -1), repeat=2):
        assert region_hits(samples, lambda x, y, z: sign(x - F(1, 3)) == sx and sign(y - z) == sy) >= 1


def test_one_variable_exact_roots():
    x, = ctx_of(1).gens()
    samples = open_cell_samples([x ** 3 - 2, x - 1, 2 * x - 3], [(0, 3)])
    # roots 1, 2^(1/3) ~ 1.26, 3/2 -> four pieces
    assert len(samples) == 4
    a, b, c, d = (s[0] for s in samples)
    assert 0 < a < 1 < b and b ** 3 < 2 < c ** 3 and c < F(3, 2) < d < 3


def test_root_on_the_box_side_and_no_polynomial_cut():
    x, y = ctx_of(2).gens()
    samples = open_cell_samples([x, y - 1, x * x + 1], [(0, 1), (F(1, 2), 1)])
    assert samples == [(F(1, 2), F(2, 3))]  # the simplest rationals of (0, 1) and (1/2, 1)


def test_integer_polynomials_and_determinism():
    zctx = fmpz_mpoly_ctx.get(NAMES)
    x, y, z = zctx.gens()
    polys = [x * y * z - 1 + x, x * x + y * y + z * z - 2]
    box = [(F(0), F(2)), (F(-1), F(2)), (F(0), F(3, 2))]
    first = open_cell_samples(polys, box)
    cylindrical._factor_cache.clear()
    cylindrical._op_cache.clear()
    assert open_cell_samples(polys, box) == first
    qctx = ctx_of(3)
    qpolys = [qctx.from_dict({e: fmpq(int(c)) for e, c in p.to_dict().items()}) for p in polys]
    assert open_cell_samples(qpolys, box) == first
    as_dicts = [{tuple(map(int, e)): F(int(c)) for e, c in p.to_dict().items()} for p in polys]
    check_basic(as_dicts, box, first)


def test_bad_input():
    x, y = ctx_of(2).gens()
    with pytest.raises(ValueError):
        open_cell_samples([x * 0], [(0, 1), (0, 1)])
    with pytest.raises(ValueError):
        open_cell_samples([x], [(0, 1)])
    with pytest.raises(ValueError):
        open_cell_samples([x], [(1, 1), (0, 1)])
    with pytest.raises(ValueError):
        open_cell_samples([x, ctx_of(3).gens()[0]], [(0, 1), (0, 1)])


@settings(max_examples=15)
@given(st.lists(st.lists(st.integers(-4, 4), min_size=4, max_size=4), min_size=4, max_size=4))
def test_two_parameters_meets_every_cell_of_the_refined_cells_sampler(rows):
    """n = 2: every sign pattern met by abstraction.refined_cells' sampler (D-like bilinear curves) is met here."""
    from lts2smv.abstraction.refined_cells import CTX2, cell_samples

    s, u = CTX2.gens()
    a1, b1, a2, b2 = (r[0] + r[1] * s + r[2] * u + r[3] * s * u for r in rows)
    curves = [c for c in (a1, b1 + a1, b2 - a2, b1 * a2 - b2 * a1) if not c.is_constant()]
    if not curves:
        return
    box = ((F(0), F(1)), (F(-1, 2), F(3, 2)))
    theirs = list(cell_samples(curves, *box[0], *box[1]))
    polys = [{tuple(map(int, e)): F(int(c.p), int(c.q)) for e, c in p.to_dict().items()} for p in curves]
    ours = samples_of(polys, box, 2)
    check_basic(polys, box, ours)
    found = {pattern(polys, p) for p in ours}
    for point in theirs:
        pat = pattern(polys, tuple(F(int(v.numerator), int(v.denominator)) for v in point))
        if 0 not in pat:
            assert pat in found, (pat, point)
