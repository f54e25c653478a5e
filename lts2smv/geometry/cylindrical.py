"""Rational samples of every open cell of a polynomial arrangement in a box (open cylindrical decomposition).

``open_cell_samples(polys, box)`` returns, for polynomials in n variables (n = 1, 2, 3, any n works)
and an open rational box, one rational point in every open sector of an open cylindrical algebraic
decomposition of the box adapted to the polynomials. Every connected open region of the box minus the
zero sets holds at least one of them (proof below), so every sign pattern that holds on an open set is
met. All decisions are exact: flint's multivariate factorisation, resultants and discriminants over Q,
and the certified real root isolation of ``geometry.algebraic``.

Projection (variables x_1 .. x_n in the context's order; x_n is eliminated first). Let F be the
distinct irreducible factors with main variable x_n (positive degree in x_n). The projection is

    lc(f), disc(f) (degree >= 2), f(x', lo_n), f(x', hi_n)   for f in F;   res(f, g)   for f != g in F,

all with respect to x_n, together with the given polynomials free of x_n. It is the open-CAD
projection (leading coefficients, discriminants and pairwise resultants: A. Strzebonski, "Solving
systems of strict polynomial inequalities", J. Symbolic Comput. 29 (2000); the reduced McCallum
projection without the other coefficients) plus the two box sides. Why it suffices: on a connected
open set C of the lower box where none of these vanishes, every f has constant degree (lc != 0) and
simple roots (disc != 0), so by the implicit function theorem its real roots are continuous, in
constant number (a real root can only leave the real line by meeting another), never meet those of
another g (res != 0) nor the box sides (f(x', lo_n) f(x', hi_n) != 0): the part of the box above C
minus the zero sets is the disjoint union of the open sectors between consecutive roots, each
connected and sign-invariant. Each projection polynomial is not identically zero (f irreducible hence
square-free in x_n over Q(x'); distinct irreducibles have no common factor; f(x', lo_n) == 0 would
make f = x_n - lo_n, which has no zero in the open box and is dropped), so the union of the lower open
cells is dense and every open region above meets some sector, which then lies inside it. Nullification
cannot occur: a lifting point is in an open cell, where lc(f) != 0, so no f vanishes on its fibre.

Speed: factors that certainly have no zero in the closed box (an exact interval bound around the box
centre) are dropped at every level; factorisations, resultants and discriminants are cached.
"""
from __future__ import annotations

from fractions import Fraction
from itertools import groupby
from typing import Iterable, Iterator, NamedTuple, Sequence

from flint import fmpq, fmpq_mpoly, fmpq_mpoly_ctx, fmpq_poly, fmpz_mpoly, fmpz_poly
from gmpy2 import mpq

from lts2smv.geometry.algebraic import real_root_balls, simplest_rational, to_fmpq, to_mpq

Box = Sequence[tuple]
_CACHE_LIMIT = 200_000
_MAX_PREC = 1 << 16  # bits; distinct simple roots of these slices separate far earlier
_factor_cache: dict[tuple, tuple] = {}
_op_cache: dict[tuple, fmpq_mpoly] = {}


def to_fraction(x) -> Fraction:
    """An mpq or fmpq as a Fraction."""
    return Fraction(int(x.numerator), int(x.denominator))


def _put(cache: dict, key, value):
    if len(cache) >= _CACHE_LIMIT:
        cache.clear()
    cache[key] = value
    return value


def _to_q(p, ctx: fmpq_mpoly_ctx) -> fmpq_mpoly:
    """The polynomial in the rational context ``ctx`` (integer polynomials are converted)."""
    if isinstance(p, fmpq_mpoly):
        return p
    if isinstance(p, fmpz_mpoly):
        return ctx.from_dict({e: fmpq(int(c)) for e, c in p.to_dict().items()})
    raise TypeError(f"not a flint multivariate polynomial: {p!r}")


class _Keyed(NamedTuple):
    """An exact value (polynomial or box side) with its text, made once: the text keys every cache."""

    text: str
    value: object


def _keyed(value) -> _Keyed:
    return _Keyed(str(value), value)


def _main(p: fmpq_mpoly) -> int:
    """The index of the highest variable p depends on (-1 for a constant)."""
    degs = p.degrees()
    return max((i for i, d in enumerate(degs) if d > 0), default=-1)


def _factors(names: tuple, p: _Keyed) -> tuple[_Keyed, ...]:
    """The distinct irreducible non-constant factors of p, each made monic (flint's term order)."""
    key = (names, p.text)
    hit = _factor_cache.get(key)
    if hit is not None:
        return hit
    out = []
    if not p.value.is_constant():
        for f, _ in p.value.factor()[1]:
            if not f.is_constant():
                out.append(_keyed(f / f.leading_coefficient()))
    return _put(_factor_cache, key, tuple(out))


def _coefficients(p: fmpq_mpoly, k: int, nvars: int) -> dict[int, dict]:
    """p as a polynomial in x_k: degree -> {exponents with x_k's set to 0: coefficient}."""
    out: dict[int, dict] = {}
    for e, c in p.to_dict().items():
        out.setdefault(e[k], {})[e[:k] + (0,) + e[k + 1:]] = c
    return out


def _lead(ctx, p: fmpq_mpoly, k: int) -> fmpq_mpoly:
    cs = _coefficients(p, k, ctx.nvars())
    return ctx.from_dict(cs[max(cs)])


def _cached(ctx, op: str, p: _Keyed, k: int, extra: _Keyed | None = None) -> _Keyed:
    key = (ctx.names(), op, k, p.text, extra.text if extra is not None else "")
    hit = _op_cache.get(key)
    if hit is not None:
        return hit
    name = ctx.names()[k]
    f = p.value
    if op == "disc":
        value = f.discriminant(name)
    elif op == "res":
        value = f.resultant(extra.value, name)
    elif op == "side":
        value = f.subs({name: extra.value})
    else:
        value = _lead(ctx, f, k)
    return _put(_op_cache, key, _keyed(value))


def _coefficients_kept(ctx, f: _Keyed, k: int) -> list[fmpq_mpoly]:
    """``_coefficient_polys`` of a factor, kept per polynomial: the lifting asks again at every box."""
    key = (ctx.names(), "coefficients", k, f.text)
    hit = _op_cache.get(key)
    return hit if hit is not None else _put(_op_cache, key, _coefficient_polys(ctx, f.value, k))


def _surely_nonzero(ctx, p: fmpq_mpoly, box: Sequence[tuple[fmpq, fmpq]]) -> bool:
    """True if p certainly has no zero in the closed box: |p - p(centre)| <= sum |coefficients| < |p(centre)|."""
    gens = ctx.gens()
    centre = [(lo + hi) / 2 for lo, hi in box]
    shifted = p.compose(*(c + (hi - lo) / 2 * g for c, (lo, hi), g in zip(centre, box, gens)))
    const = fmpq(0)
    rest = fmpq(0)
    for e, c in shifted.to_dict().items():
        if any(e):
            rest += abs(c)
        else:
            const = abs(c)
    return rest < const


def _vanishes_maybe(ctx, f: _Keyed, k: int, sides: Sequence[tuple[_Keyed, _Keyed]], box_text: str) -> bool:
    """Whether f (main variable x_k) may vanish in the open box: it is no side x_k - lo, x_k - hi (up to a
    constant) and not ``_surely_nonzero``. Kept per polynomial and box: neighbouring intervals share a box."""
    key = (ctx.names(), "vanishes", f.text, box_text)
    hit = _op_cache.get(key)
    if hit is None:
        side = f.value.degrees()[k] == 1 and any(_cached(ctx, "side", f, k, end).value.is_zero() for end in sides[k])
        hit = _put(_op_cache, key, not side and not _surely_nonzero(ctx, f.value, [(lo.value, hi.value) for lo, hi in sides]))
    return hit


def _projection(ctx, fs: Sequence[_Keyed], k: int, lo: _Keyed, hi: _Keyed) -> list[_Keyed]:
    """The open-CAD projection of the factors fs (main variable x_k) with the box sides x_k = lo, hi."""
    out = []
    for n, f in enumerate(fs):
        out.append(_cached(ctx, "lead", f, k))
        if f.value.degrees()[k] >= 2:
            out.append(_cached(ctx, "disc", f, k))
        out.append(_cached(ctx, "side", f, k, lo))
        out.append(_cached(ctx, "side", f, k, hi))
        for g in fs[n + 1:]:
            out.append(_cached(ctx, "res", f, k, g))
    return out


def _order(f: _Keyed) -> tuple:
    return (f.value.total_degree(), f.text)


def _levels(ctx, polys: Iterable[fmpq_mpoly], box: Sequence[tuple[fmpq, fmpq]]) -> list[list[_Keyed]]:
    """levels[k]: the irreducible factors with main variable x_k that may vanish in the box."""
    n = ctx.nvars()
    names = ctx.names()
    sides = [(_keyed(lo), _keyed(hi)) for lo, hi in box]
    box_text = repr([(lo.text, hi.text) for lo, hi in sides])
    pending: dict[int, dict[str, _Keyed]] = {k: {} for k in range(n)}

    def add(p: _Keyed) -> None:
        if p.value.is_zero():
            raise AssertionError("a projection polynomial vanishes identically")
        for f in _factors(names, p):
            pending[_main(f.value)].setdefault(f.text, f)

    for p in polys:
        add(_keyed(p))
    levels: list[list[_Keyed]] = [[] for _ in range(n)]
    for k in range(n - 1, -1, -1):
        fs = sorted(pending[k].values(), key=_order)
        fs = [f for f in fs if _vanishes_maybe(ctx, f, k, sides, box_text)]
        levels[k] = fs
        if k:
            for p in _projection(ctx, fs, k, *sides[k]):
                add(p)
    return levels


def _coefficient_polys(ctx, f: fmpq_mpoly, k: int) -> list[fmpq_mpoly]:
    """f's coefficients as a polynomial in x_k (each free of x_k), lowest degree first."""
    cs = _coefficients(f, k, ctx.nvars())
    zero = ctx.from_dict({})
    return [ctx.from_dict(cs[j]) if j in cs else zero for j in range(max(cs) + 1)]


def _roots_in(p: fmpz_poly, lo: mpq, hi: mpq, prec: int) -> list[tuple[mpq, mpq]] | None:
    """Isolating intervals (l, u) inside (lo, hi) of the real roots of the square-free p (degree >= 2)
    there, or None if a ball still touches an end at this precision."""
    out = []
    for l, u in real_root_balls(p, prec):
        if u < lo or l > hi:
            continue
        if not (lo < l and u < hi):
            return None
        out.append((l, u))
    return out


def _isolate(roots: Sequence[fmpq], slices: Sequence[fmpz_poly], lo: mpq, hi: mpq) -> list[tuple[mpq, mpq]]:
    """Disjoint sorted isolating intervals of the real roots in (lo, hi) of pairwise coprime factors at a point:
    ``roots`` those of the linear ones (exact), ``slices`` the others (square-free, degree >= 2).

    At a cell sample the slices have simple roots, none shared, none at lo or hi (the projection);
    these are checked exactly, so precision refinement always ends: a root at a side is looked for
    when a ball first touches one."""
    exact = []
    for r in roots:
        q = to_mpq(r)
        if lo < q < hi:
            exact.append(q)
        elif q == lo or q == hi:
            raise AssertionError("a slice vanishes at a box side at a cell sample")
    if not slices:  # the usual case
        exact.sort()
        if any(not u < v for u, v in zip(exact, exact[1:])):
            raise AssertionError("two slices at a cell sample share a root")
        return [(q, q) for q in exact]
    ends = (to_fmpq(lo), to_fmpq(hi))
    found = {n: [(q, q)] for n, q in enumerate(exact)}
    off = len(exact)
    prec = {off + n: 64 for n in range(len(slices))}
    while True:
        for n in prec:
            if n not in found:
                p = slices[n - off]
                boxes = _roots_in(p, lo, hi, prec[n])
                while boxes is None:
                    if p(ends[0]) == 0 or p(ends[1]) == 0:
                        raise AssertionError("a slice vanishes at a box side at a cell sample")
                    prec[n] *= 2
                    if prec[n] > _MAX_PREC:
                        raise AssertionError("a slice root at a box side at a cell sample")
                    boxes = _roots_in(p, lo, hi, prec[n])
                found[n] = boxes
        tagged = sorted((l, u, n) for n, boxes in found.items() for l, u in boxes)
        clash = {n for a, b in zip(tagged, tagged[1:]) if not a[1] < b[0] for n in (a[2], b[2])}
        if not clash:
            return [(l, u) for l, u, _ in tagged]
        for n in clash & prec.keys():
            prec[n] *= 2
            del found[n]
        if not clash & prec.keys() or max(prec.values()) > _MAX_PREC:
            raise AssertionError("two slices at a cell sample share a root")


def _between(roots: Sequence[fmpq], slices: Sequence[fmpz_poly], lo: mpq, hi: mpq) -> list[mpq]:
    """The simplest rational in each open piece of (lo, hi) cut at the factors' real roots (``_isolate``), in order.

    Certified isolating intervals (not the quadratic fast path of geometry.algebraic, whose samples have
    large denominators that would grow the lifted coefficients)."""
    ends = [lo]
    for l, u in _isolate(roots, slices, lo, hi):
        ends += [l, u]
    ends.append(hi)
    out = []
    for i in range(0, len(ends), 2):
        q = simplest_rational(ends[i], ends[i + 1])
        assert ends[i] < q < ends[i + 1]
        out.append(q)
    return out


def open_cell_samples(polys: Iterable, box: Box) -> list[tuple[Fraction, ...]]:
    """Rational points strictly inside the open box, one in every open cell of the polynomials' open CAD.

    polys: flint fmpq_mpoly / fmpz_mpoly of one context (n variables); box: n pairs (lo, hi), lo < hi.
    Every connected open region of the box minus the zero sets holds a sample; no sample is on a zero
    set. Order: lexicographic in (x_1, .., x_n), no duplicates.
    """
    return [tuple(map(to_fraction, point)) for point in open_cell_points(polys, box)]


def open_cell_points(polys: Iterable, box: Box) -> list[tuple[mpq, ...]]:
    """``open_cell_samples`` with gmpy2 rationals (for callers that keep only some of the points)."""
    polys = list(polys)
    if not polys:
        raise ValueError("no polynomials: the context (number of variables) is unknown")
    names = polys[0].context().names()
    if any(p.context().names() != names for p in polys):
        raise ValueError("the polynomials are not in one context")
    ctx = fmpq_mpoly_ctx.get(names)
    if len(box) != ctx.nvars():
        raise ValueError(f"box has {len(box)} intervals for {ctx.nvars()} variables")
    qbox = [(to_fmpq(lo), to_fmpq(hi)) for lo, hi in box]
    if any(not lo < hi for lo, hi in qbox):
        raise ValueError("empty box interval")
    qpolys = [_to_q(p, ctx) for p in polys]
    if any(p.is_zero() for p in qpolys):
        raise ValueError("the zero polynomial vanishes on the whole box")
    levels = _levels(ctx, qpolys, qbox)
    mbox = [(to_mpq(lo), to_mpq(hi)) for lo, hi in qbox]
    samples: list[tuple] = [()]
    for k, fs in enumerate(levels):
        lifted = []
        for point, roots, slices in _slices(ctx, fs, k, samples):
            lifted.extend(point + (x,) for x in _between(roots, slices, *mbox[k]))
        samples = lifted
    return samples


def _slices(ctx, fs: Sequence[_Keyed], k: int, samples: Sequence[tuple]) -> Iterator[tuple[tuple, list, list]]:
    """Each sample point (k coordinates) with the factors fs there, in x_k: the roots of the linear ones,
    the others as integer polynomials.

    The points that share all but their last coordinate (consecutive: the samples are in lexicographic
    order) share the coefficients as polynomials in that coordinate, made once. At a cell sample no
    leading coefficient vanishes (the projection): checked, so each factor keeps its degree."""
    n = ctx.nvars()
    if k == 0:  # one point, (); the coefficients are constants
        zeros = (fmpq(0),) * n
        groups = [([[fmpq_poly([c(*zeros)]) for c in _coefficients_kept(ctx, f, 0)] for f in fs], samples)]
    else:
        nested = [_nested_kept(ctx, f, k) for f in fs]
        pad = (fmpq(0),) * (n - k + 1)
        groups = ((_at(nested, prefix, pad), run) for prefix, run in groupby(samples, key=lambda point: point[:-1]))
    for inner, run in groups:
        linear = [cs for cs in inner if len(cs) == 2]
        other = [cs for cs in inner if len(cs) != 2]
        for point in run:
            w = to_fmpq(point[-1]) if k else fmpq(0)
            roots = []
            for c0, c1 in linear:
                lead = c1(w)
                if lead == 0:
                    raise AssertionError("a leading coefficient vanishes at a cell sample")
                roots.append(-c0(w) / lead)
            slices = [fmpq_poly([c(w) for c in cs]).numer() for cs in other]
            if any(p.degree() != len(cs) - 1 for p, cs in zip(slices, other)):
                raise AssertionError("a leading coefficient vanishes at a cell sample")
            yield point, roots, slices


def _at(nested: list, prefix: tuple, pad: tuple) -> list[list[fmpq_poly]]:
    """The nested coefficients (``_nested_kept``) at the prefix: polynomials in the prefix's next coordinate."""
    at = tuple(map(to_fmpq, prefix)) + pad
    return [[fmpq_poly([d(*at) for d in ds]) for ds in cs] for cs in nested]


def _nested_kept(ctx, f: _Keyed, k: int) -> list[list[fmpq_mpoly]]:
    """f's coefficients in x_k (k >= 1), each as its coefficients in x_(k-1), kept per polynomial."""
    key = (ctx.names(), "nested", k, f.text)
    hit = _op_cache.get(key)
    if hit is None:
        cs = _coefficients_kept(ctx, f, k)
        hit = _put(_op_cache, key, [[] if c.is_zero() else _coefficient_polys(ctx, c, k - 1) for c in cs])
    return hit

