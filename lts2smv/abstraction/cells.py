"""Cell sampling: one exact rational sample in every cell of the other robots' arrangement.

A walking robot's moves only depend on the cell of the others' configuration it walks in, so
sampling every cell once (and only once where the cells look alike) finds every transition.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Iterable

from lts2smv.abstraction.arrangement import Geometry, coincidences, samples_between, sorted_unique
from lts2smv.geometry.quadratic import Quad


def samples_1d(geo: Geometry, b: int) -> list[Fraction]:
    """A sample of every cell of one other robot in interval b."""
    iv = geo.ev.intervals[b]
    return samples_between(iv.lo, iv.hi, geo.constants(b))


def _critical_2d(geo: Geometry, b: int, boxes) -> list[Quad]:
    """Parameters in interval b where the slice of some box (b, c) changes its cells."""
    ev = geo.ev
    iv = ev.intervals[b]
    crit: list[Quad] = list(geo.constants(b))
    lo_b, hi_b = Quad(iv.lo), Quad(iv.hi)
    for c, maps in boxes:
        ic = ev.intervals[c]
        crit.extend(coincidences(maps, [Quad(ic.lo), Quad(ic.hi), *geo.constants(c)]))
    return sorted_unique(q for q in crit if lo_b < q < hi_b)


def samples_2d(geo: Geometry, b: int) -> Iterable[tuple[Fraction, int, Fraction]]:
    """(s_j, c, s_l): a sample of every cell of two other robots' arrangement, j in b."""
    ev = geo.ev
    iv = ev.intervals[b]
    boxes = [(c, geo.curves(b, c)) for c in range(geo.m)]
    boxes = [(c, f) for c, f in boxes if f]
    crit = _critical_2d(geo, b, boxes)
    # Boxes without curves look the same for every s_j between two of b's own cut points
    # (no event of this robot can meet one of the other's there): sample them once per
    # such piece.
    coarse = geo.constants(b)
    curved = {c for c, _ in boxes}
    last_piece = -1
    for s_j in samples_between(iv.lo, iv.hi, crit):
        piece = sum(1 for q in coarse if q.sign_minus(Quad(s_j)) < 0)
        fresh = piece != last_piece
        last_piece = piece
        on_curve = {c: [f(s_j) for f in maps if f.b0 + f.b1 * s_j != 0] for c, maps in boxes}
        for c in (range(geo.m) if fresh else sorted(curved)):
            ic = ev.intervals[c]
            cuts = geo.constants(c)
            values = on_curve.get(c)
            if values:
                cuts = sorted_unique([*cuts, *(Quad(v) for v in values if ic.lo < v < ic.hi)])
            for s_l in samples_between(ic.lo, ic.hi, cuts):
                yield s_j, c, s_l


def samples_3d(geo: Geometry, b1: int, within=None) -> Iterable[tuple[Fraction, int, Fraction, int, Fraction]]:
    """(s1, b2, s2, b3, s3): a sample of every cell of three other robots' arrangement, s1 in b1
    (``within``: only the boxes (b1, b2, b3) of this set, the others not even sampled)."""
    for b2 in range(geo.m):
        for b3 in range(geo.m):
            if within is not None and (b1, b2, b3) not in within:
                continue
            for s1, s2, s3 in box_samples_3d(geo, b1, b2, b3):
                yield s1, b2, s2, b3, s3


def _slice_cuts(maps, s, base: list[Quad], lo: Fraction, hi: Fraction) -> list[Quad]:
    """Cut points of the second robot's interval (lo, hi) with the first fixed at s on ``maps``."""
    if maps:
        values = [f(s) for f in maps if f.b0 + f.b1 * s != 0]
        values = [Quad(v) for v in values if lo < v < hi]
        if values:
            return sorted_unique([*base, *values])
    return base


def box_samples_2d(geo: Geometry, b: int, c: int) -> Iterable[tuple[Fraction, Fraction]]:
    """(s_b, s_c): a sample of every cell of two robots' arrangement in the box b x c."""
    ev = geo.ev
    ib, ic = ev.intervals[b], ev.intervals[c]
    maps = geo.curves(b, c)
    crit = [*geo.constants(b), *coincidences(maps, [Quad(ic.lo), Quad(ic.hi), *geo.constants(c)])]
    crit = sorted_unique(q for q in crit if Quad(ib.lo) < q < Quad(ib.hi))
    base = geo.constants(c)
    for s_b in samples_between(ib.lo, ib.hi, crit):
        for s_c in samples_between(ic.lo, ic.hi, _slice_cuts(maps, s_b, base, ic.lo, ic.hi)):
            yield s_b, s_c


def _ends(geo: Geometry, b: int) -> list[Quad]:
    """Interval b's ends and cut constants."""
    iv = geo.ev.intervals[b]
    return [Quad(iv.lo), Quad(iv.hi), *geo.constants(b)]


def box_samples_3d(geo: Geometry, b1: int, b2: int, b3: int) -> Iterable[tuple[Fraction, Fraction, Fraction]]:
    """(s1, s2, s3): a sample of every cell of three robots' arrangement in the box b1 x b2 x b3.

    Within a piece of s1 between the box's critical values (its curves, the lines the robot
    in b1 induces on it, their coincidences, b1's own cut points) the slice at s1 has the
    same cells, so one s1 per piece suffices.
    """
    iv1 = geo.ev.intervals[b1]
    lo1, hi1 = Quad(iv1.lo), Quad(iv1.hi)
    fixed2, fixed3 = _ends(geo, b2), _ends(geo, b3)
    maps = geo.curves(b2, b3)
    dyn2, dyn3 = geo.curves(b1, b2), geo.curves(b1, b3)
    crit = list(geo.constants(b1))
    if dyn3:
        crit.extend(coincidences(dyn3, fixed3))
    box_fix = [*fixed2, *coincidences(maps, fixed3)]
    box_dyn = [*dyn2, *(g.inverse().after(h) for g in maps for h in dyn3)]
    if box_dyn:
        crit.extend(coincidences(box_dyn, box_fix))
    crit = sorted_unique(q for q in crit if lo1 < q < hi1)
    for s1 in samples_between(iv1.lo, iv1.hi, crit):
        for _, b2_, s2, b3_, s3 in box_slice(geo, s1, b2, b3, maps, dyn2, dyn3):
            yield s1, s2, s3


def box_slice(geo: Geometry, s1, b2: int, b3: int, maps, dyn2, dyn3):
    """Samples of the (b2, b3) box's cells with the robot in b1 fixed at s1."""
    ev = geo.ev
    i2, i3 = ev.intervals[b2], ev.intervals[b3]
    v2 = [Quad(f(s1)) for f in dyn2 if f.b0 + f.b1 * s1 != 0]
    v2 = [q for q in v2 if i2.lo < q.a < i2.hi]
    v3 = [Quad(f(s1)) for f in dyn3 if f.b0 + f.b1 * s1 != 0]
    v3 = [q for q in v3 if i3.lo < q.a < i3.hi]
    ends3 = [Quad(i3.lo), Quad(i3.hi), *geo.constants(b3), *v3]
    crit = [*geo.constants(b2), *v2, *coincidences(maps, ends3)]
    crit = sorted_unique(q for q in crit if Quad(i2.lo) < q < Quad(i2.hi))
    base3 = sorted_unique([*geo.constants(b3), *v3])
    for s2 in samples_between(i2.lo, i2.hi, crit):
        for s3 in samples_between(i3.lo, i3.hi, _slice_cuts(maps, s2, base3, i3.lo, i3.hi)):
            yield s1, b2, s2, b3, s3


def samples_of_others(geo: Geometry, k: int, b: int, within=None) -> Iterable[tuple[tuple[int, Fraction], ...]]:
    """Samples of every cell of the k-1 other robots' arrangement, the first of them in b, in one
    fixed order; ``within`` (a set of the others' interval tuples) keeps those boxes' samples only."""
    if k == 4:
        for s1, b2, s2, b3, s3 in samples_3d(geo, b, within):
            yield ((b, s1), (b2, s2), (b3, s3))
        return
    if k == 2:
        samples = (((b, s),) for s in samples_1d(geo, b))
    else:
        samples = (((b, s_j), (c, s_l)) for s_j, c, s_l in samples_2d(geo, b))
    for sample in samples:
        if within is None or tuple(c for c, _ in sample) in within:
            yield sample
