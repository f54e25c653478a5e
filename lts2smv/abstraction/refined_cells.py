"""Samples of every cell of the refined arrangement of two fixed robots (robot 0 walks).

With robots 1 and 2 fixed at (s, u) in intervals (b, c), robot 0's walk is decided by the order
of its cuts: the plain ones (thresholds, functions of s or of u alone; interval ends) and, in a
split state, the root t = -B/A of each split triple's concurrency determinant D = A t + B (A, B
bilinear in s, u). That order changes on the plain curves of the box (``Geometry.curves``,
``constants``) and on the curves where a root meets a plain cut, an interval end or another root,
or runs off to infinity (A = 0): algebraic curves in (s, u) of degree up to 4. The cells of their
arrangement are sampled cylindrically: critical values of s (resultants, discriminants, leading
coefficients, box sides) by certified root isolation (``geometry.algebraic``), then at each
rational s between them the curves' roots in u (degree <= 2: the quadratic fast path).
"""
from __future__ import annotations

from typing import Iterable, Iterator, Mapping

from flint import fmpq_mpoly, fmpq_mpoly_ctx, fmpq_poly

from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.refined import robots_of
from lts2smv.geometry.algebraic import samples_between_roots, to_fmpq
from lts2smv.geometry.mobius import Mobius
from lts2smv.geometry.quadratic import Quad

CTX3 = fmpq_mpoly_ctx.get(("t", "s", "u"))
CTX2 = fmpq_mpoly_ctx.get(("s", "u"))
Triple = tuple[int, int, int]


def _line(geo: Geometry, interval: int, pocket: int, var: fmpq_mpoly) -> tuple:
    """The window line through a robot (at edge parameter ``var``) and its pocket's pivot."""
    ev = geo.ev
    edge = ev.intervals[interval].edge
    a, b = ev.vertices[edge], ev.vertices[(edge + 1) % ev.n]
    rx = to_fmpq(a.x) + (to_fmpq(b.x) - to_fmpq(a.x)) * var
    ry = to_fmpq(a.y) + (to_fmpq(b.y) - to_fmpq(a.y)) * var
    p = ev.vertices[ev.pockets[interval][pocket].pivot]
    px, py = to_fmpq(p.x), to_fmpq(p.y)
    return (py - ry, rx - px, px * ry - py * rx)


def _det3(l1, l2, l3):
    return (l1[0] * (l2[1] * l3[2] - l2[2] * l3[1]) - l1[1] * (l2[0] * l3[2] - l2[2] * l3[0])
            + l1[2] * (l2[0] * l3[1] - l2[1] * l3[0]))


def _to2(p: fmpq_mpoly) -> fmpq_mpoly:
    """A polynomial of CTX3 free of t, in CTX2."""
    s, u = CTX2.gens()
    out = s * 0
    for (i, j, k), c in p.to_dict().items():
        if i:
            raise ValueError("t remains")
        out += c * s ** j * u ** k
    return out


def concurrency_parts(geo: Geometry, intervals: tuple[int, int, int], trio: Triple) -> tuple[fmpq_mpoly, fmpq_mpoly]:
    """(A, B) with D(t, s, u) = A(s, u) t + B(s, u): the triple's concurrency determinant."""
    t, s, u = CTX3.gens()
    d = _det3(*(_line(geo, a, x, v) for a, (_, x), v in zip(intervals, robots_of(trio), (t, s, u))))
    return _to2(d.derivative("t")), _to2(d.subs({"t": 0}))


def _mobius_curve(f: Mobius, x: fmpq_mpoly, y: fmpq_mpoly) -> fmpq_mpoly:
    """y = f(x) as a polynomial: y (b0 + b1 x) - (a0 + a1 x)."""
    a0, a1, b0, b1 = (to_fmpq(c) for c in f)
    return y * (b0 + b1 * x) - (a0 + a1 * x)


def _quad_poly(q: Quad, x: fmpq_mpoly) -> fmpq_mpoly:
    """A polynomial vanishing at x = q (and its conjugate)."""
    if q.is_rational:
        return x - to_fmpq(q.a)
    a, b, d = to_fmpq(q.a), to_fmpq(q.b), to_fmpq(q.d)
    return (x - a) ** 2 - b * b * d


def _root_meets(A, B, f: Mobius, x) -> fmpq_mpoly:
    """Where t = -B/A equals the threshold f(x) = (a0 + a1 x) / (b0 + b1 x)."""
    a0, a1, b0, b1 = (to_fmpq(c) for c in f)
    return B * (b0 + b1 * x) + A * (a0 + a1 * x)


def box_curves(geo: Geometry, b: int, c: int, groups: Mapping[int, Iterable[Triple]]) -> list[fmpq_mpoly]:
    """The curves of the refined arrangement of the box (b, c); groups: robot 0's interval -> split triples."""
    s, u = CTX2.gens()
    curves = [_mobius_curve(f, s, u) for f in geo.curves(b, c)]
    curves += [_quad_poly(q, s) for q in geo.constants(b)]
    curves += [_quad_poly(q, u) for q in geo.constants(c)]
    for a in sorted(groups):
        iv = geo.ev.intervals[a]
        cuts = [(geo.threshold_map(A, B), s) for A, B in geo.mover_pairs(a, b)]
        cuts += [(geo.threshold_map(A, C), u) for A, C in geo.mover_pairs(a, c)]
        parts = [concurrency_parts(geo, (a, b, c), trio) for trio in sorted(set(groups[a]))]
        for n, (A, B) in enumerate(parts):
            curves += [A, B + A * to_fmpq(iv.lo), B + A * to_fmpq(iv.hi)]
            curves += [_root_meets(A, B, f, x) for f, x in cuts]
            curves += [B * A2 - B2 * A for A2, B2 in parts[n + 1:]]
    return curves


def _irreducible(curves: Iterable[fmpq_mpoly]) -> list[fmpq_mpoly]:
    """Distinct irreducible factors of positive degree, monic in the lexicographic order."""
    seen: dict[str, fmpq_mpoly] = {}
    for p in curves:
        if p.is_zero() or p.is_constant():
            continue
        for f, _ in p.factor()[1]:
            f = f / f.leading_coefficient()
            seen.setdefault(str(f), f)
    return [seen[k] for k in sorted(seen)]


def _univariate_s(p: fmpq_mpoly) -> fmpq_poly:
    coeffs: dict[int, object] = {}
    for (i, j), c in p.to_dict().items():
        if j:
            raise ValueError("u remains")
        coeffs[i] = c
    return fmpq_poly([coeffs.get(i, 0) for i in range(max(coeffs, default=0) + 1)])


def _univariate_u(p: fmpq_mpoly) -> fmpq_poly:
    coeffs: dict[int, object] = {}
    for (i, j), c in p.to_dict().items():
        coeffs[j] = c  # s was substituted: i == 0
    return fmpq_poly([coeffs.get(j, 0) for j in range(max(coeffs, default=0) + 1)])


def _lead_u(p: fmpq_mpoly) -> fmpq_mpoly:
    d = p.degrees()[1]
    s, _ = CTX2.gens()
    out = s * 0
    for (i, j), c in p.to_dict().items():
        if j == d:
            out += c * s ** i
    return out


def critical_polys(curves: list[fmpq_mpoly], lo_c, hi_c) -> list[fmpq_poly]:
    """Univariate polynomials in s whose roots bound the cylinders of the arrangement."""
    out: list[fmpq_poly] = []
    moving = []
    for f in curves:
        if f.degrees()[1] == 0:
            out.append(_univariate_s(f))
            continue
        moving.append(f)
        out.append(_univariate_s(_lead_u(f)))
        if f.degrees()[1] >= 2:
            out.append(_univariate_s(f.discriminant("u")))
        for end in (lo_c, hi_c):
            out.append(_univariate_s(f.subs({"u": to_fmpq(end)})))
    for n, f in enumerate(moving):
        for g in moving[n + 1:]:
            out.append(_univariate_s(f.resultant(g, "u")))
    return [p for p in out if not p.is_zero()]


def cell_samples(curves: Iterable[fmpq_mpoly], lo_s, hi_s, lo_u, hi_u) -> Iterator[tuple]:
    """(s, u): a rational sample of every cell of the curves' arrangement in the open box."""
    curves = _irreducible(curves)
    moving = [f for f in curves if f.degrees()[1] > 0]
    for s in samples_between_roots(critical_polys(curves, lo_u, hi_u), lo_s, hi_s):
        at = to_fmpq(s)
        slices = [_univariate_u(f.subs({"s": at})) for f in moving]
        if any(p.is_zero() for p in slices):
            raise AssertionError("a curve vanishes on a whole non-critical slice")
        for u in samples_between_roots(slices, lo_u, hi_u):
            yield s, u


def refined_box_samples(geo: Geometry, b: int, c: int, groups: Mapping[int, Iterable[Triple]]) -> Iterator[tuple]:
    """(s, u): a rational sample of every cell of the refined arrangement of the box (b, c)."""
    ib, ic = geo.ev.intervals[b], geo.ev.intervals[c]
    return cell_samples(box_curves(geo, b, c, groups), ib.lo, ib.hi, ic.lo, ic.hi)
