"""Four robots: covering of a split state from its triple values, and the refined cells of three fixed robots.

With k = 4 a plain state can hold several split triples, some without robot 0 (docs/refinement.md,
"Four robots"). Covering is false iff some choice of pairwise meeting pockets, one per robot, has all
four of its triples meeting (Helly); a decided triple meets or not by the sequence, a split one iff its
value is ``+``.

Completeness: robot 0 walks with robots 1, 2, 3 fixed at (s1, s2, s3) in a box of intervals
(b1, b2, b3). Its refined walk is decided by the order of its plain cuts and of the roots t = -B/A of
the split triples that contain it (A, B bilinear in the two fixed robots of the triple), and by the
signs of the concurrency determinants of the split triples of the three fixed robots (trilinear, no
t). ``box_polys`` returns the polynomials in (s1, s2, s3) whose arrangement decides all of it; a
sample of each open cell of that arrangement (``geometry.cylindrical``, exact open cylindrical
decomposition) is walked, one per sign vector (``box_samples``); per split interval of robot 0,
with its neighbours, and near that interval only (``walk_refined_cells4``).
"""
from __future__ import annotations

from fractions import Fraction
from itertools import groupby
from typing import Iterable, Iterator, Mapping, Sequence

from flint import fmpq, fmpq_mpoly, fmpq_mpoly_ctx

from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.labels import StateLabeler
from lts2smv.abstraction.refined import robots_of
from lts2smv.abstraction.refined_cells import _det3, _line, _mobius_curve, _quad_poly, _root_meets
from lts2smv.geometry.algebraic import to_fmpq
from lts2smv.geometry.cylindrical import open_cell_points, to_fraction
from lts2smv.geometry.polysigns import signs_at

CTX4 = fmpq_mpoly_ctx.get(("t", "s1", "s2", "s3"))
CTX3 = fmpq_mpoly_ctx.get(("s1", "s2", "s3"))
Triple = tuple[tuple[int, int], ...]
Box = tuple[tuple[Fraction, Fraction], ...]


# -- covering from the values of the split triples ----------------------------------------------
def covering_from_values(labeler: StateLabeler, intervals: Sequence[int], params: Sequence, bits: Sequence[int],
                         values: Mapping[Triple, bool]) -> bool:
    """Covering of a state of k >= 4 robots: its plain facts (pairs, decided triples) and, for each
    split triple ((robot, pocket index) x 3), whether its triangle is unseen (``values``)."""
    k = labeler.k
    meets = {}
    for n, (i, j) in enumerate(labeler.slots):
        meets[(i, j)] = labeler._pair(intervals[i], intervals[j], bits[n], params[i], params[j])[1]
    if not all(labeler._has_pockets[a] for a in intervals):
        return True
    arcs = [labeler._arcs(a, t) for a, t in zip(intervals, params)]
    triples = [(i, j, l) for i in range(k) for j in range(i + 1, k) for l in range(j + 1, k)]
    status: dict = {}

    def meets_all(choice) -> bool:
        for rs in triples:
            pockets = tuple(choice[r] for r in rs)
            key = (rs, pockets)
            hit = status.get(key)
            if hit is None:
                hit = labeler._triple(rs, pockets, intervals, params, arcs)
                if hit == "unsure":
                    hit = "meet" if values[tuple(zip(rs, pockets))] else "no"
                status[key] = hit
            if hit == "no":
                return False
        return True

    def search(choice: tuple) -> bool:
        r = len(choice)
        if r == k:
            return meets_all(choice)
        return any(all((choice[i], x) in meets[(i, r)] for i in range(r)) and search(choice + (x,))
                   for x in range(len(arcs[r])))

    try:
        return not search(())
    finally:
        del search  # it calls itself: a cycle that only the collector frees


# -- the refined arrangement of three fixed robots ------------------------------------------------
def _concurrency(geo: Geometry, intervals: Sequence[int], trio: Triple) -> fmpq_mpoly:
    """The triple's concurrency determinant in (t, s1, s2, s3): robot r at its own variable."""
    gens = CTX4.gens()
    return _det3(*(_line(geo, intervals[r], x, gens[r]) for r, x in robots_of(trio)))


def _free_of_t(p: fmpq_mpoly) -> fmpq_mpoly:
    """A polynomial of CTX4 without t, in CTX3."""
    out = {}
    for (i, *rest), c in p.to_dict().items():
        if i:
            raise ValueError("t remains")
        out[tuple(rest)] = c
    return CTX3.from_dict(out) if out else CTX3.from_dict({(0, 0, 0): 0})


def _denominator(f, x: fmpq_mpoly) -> fmpq_mpoly:
    """The denominator b0 + b1 x of a Moebius map of x: its sign orients the curve y = f(x)."""
    return to_fmpq(f.b0) + to_fmpq(f.b1) * x


def _center(q, x: fmpq_mpoly) -> fmpq_mpoly:
    """x - a for a quadratic number a + b sqrt d: with (x - a)^2 - b^2 d it places x against both conjugates."""
    return x - to_fmpq(q.a)


def box_polys(geo: Geometry, boxes: Sequence[int], groups: Mapping[int, Iterable[Triple]],
              orient: bool = False) -> tuple[list[fmpq_mpoly], Box]:
    """The polynomials in (s1, s2, s3) of the refined arrangement of the box ``boxes`` = (b1, b2, b3),
    and the box; groups: robot 0's interval -> its split triples there.

    ``orient`` adds the polynomials whose signs, with the others', place every cut and root of robot 0
    (the Moebius maps' denominators, the centres of quadratic constants): then robot 0's refined walk
    is a function of the sign vector of the list (see ``distinct_walks``).

    Plain: each pair's curves (``Geometry.curves``) and each robot's constants. Per interval a of
    robot 0: for each split triple with robot 0 (D = A t + B): A = 0, the root at a's ends, the root
    at each plain cut of robot 0 (a threshold of one fixed robot), the root at each other root;
    for each split triple of robots 1, 2, 3: D = 0.
    """
    polys, extra, box = _box_polys(geo, boxes, groups)
    return _distinct(polys + extra if orient else polys), box


def _box_polys(geo: Geometry, boxes: Sequence[int], groups: Mapping[int, Iterable[Triple]]) -> tuple[list, list, Box]:
    """``box_polys``' polynomials, those that orient apart, and the box; neither list made distinct."""
    ev = geo.ev
    gens = CTX3.gens()
    polys: list[fmpq_mpoly] = []
    extra: list[fmpq_mpoly] = []
    for i in range(3):
        for j in range(i + 1, 3):
            maps = geo.curves(boxes[i], boxes[j])
            polys += [_mobius_curve(f, gens[i], gens[j]) for f in maps]
            extra += [_denominator(f, gens[i]) for f in maps]
        polys += [_quad_poly(q, gens[i]) for q in geo.constants(boxes[i])]
        extra += [_center(q, gens[i]) for q in geo.constants(boxes[i]) if not q.is_rational]
    for a in sorted(groups):
        iv = ev.intervals[a]
        where = (a, *boxes)
        cuts = [(geo.threshold_map(A, B), gens[i]) for i in range(3) for A, B in geo.mover_pairs(a, boxes[i])]
        extra += [_denominator(f, x) for f, x in cuts]
        parts, fixed = _split_parts(geo, where, groups[a])
        polys += fixed
        for n, (A, B) in enumerate(parts):
            polys += [A, B + A * to_fmpq(iv.lo), B + A * to_fmpq(iv.hi)]
            polys += [_root_meets(A, B, f, x) for f, x in cuts]
            polys += [B * A2 - B2 * A for A2, B2 in parts[n + 1:]]
    return polys, extra, tuple((ev.intervals[b].lo, ev.intervals[b].hi) for b in boxes)


def _split_parts(geo: Geometry, where: Sequence[int], trios: Iterable[Triple]) -> tuple[list, list]:
    """For robot 0 in ``where[0]`` and the box ``where[1:]``: (A, B) of D = A t + B for each split triple
    with robot 0, and D for each without it (no t), triples in sorted order."""
    parts, fixed = [], []
    for trio in sorted(set(trios)):
        part = _split_part(geo, tuple(where), trio)
        (parts if isinstance(part, tuple) else fixed).append(part)
    return parts, fixed


def _split_part(geo: Geometry, where: tuple[int, ...], trio: Triple):
    """``_split_parts`` of one triple, kept in ``geo.derived``: the boxes near a box's split intervals and
    the hooked walks ask for the same ones again."""
    key = ("split part", where, trio)
    hit = geo.derived.get(key)
    if hit is None:
        d = _concurrency(geo, where, trio)
        if 0 in (r for r, _ in robots_of(trio)):
            hit = (_free_of_t(d.derivative("t")), _free_of_t(d.subs({"t": 0})))
        else:
            hit = _free_of_t(d)
        if len(geo.derived) > 200_000:
            geo.derived.clear()
        geo.derived[key] = hit
    return hit


def _distinct(polys: Iterable[fmpq_mpoly]) -> list[fmpq_mpoly]:
    """Non-constant polynomials, each once (monic), in a fixed order."""
    seen = _monic(polys)
    return [seen[k] for k in sorted(seen)]


def _monic(polys: Iterable[fmpq_mpoly]) -> dict[str, fmpq_mpoly]:
    """The non-constant polynomials made monic, by their text (``_distinct`` sorts these)."""
    seen: dict[str, fmpq_mpoly] = {}
    for p in polys:
        if p.is_zero() or p.is_constant():
            continue
        p = p / p.leading_coefficient()
        seen.setdefault(str(p), p)
    return seen


def distinct_walks(polys: Sequence[fmpq_mpoly], samples: Iterable[tuple]) -> list[tuple]:
    """The first sample of each sign vector of the oriented polynomials (``box_polys(orient=True)``).

    Robot 0's walk is decided by the order of its cuts and roots and the signs of the fixed robots'
    split determinants; every one of those comparisons is the sign of a polynomial of the list (the
    oriented curve's sign times its denominator's), so samples with one sign vector walk alike.
    """
    samples = list(samples)
    seen: dict[bytes, tuple] = {}
    for point, signs in zip(samples, signs_at(polys, samples)):
        seen.setdefault(signs.tobytes(), point)
    return list(seen.values())


def grid_samples(polys: Sequence[fmpq_mpoly], box: Box, n: int) -> Iterator[tuple[Fraction, ...]]:
    """The points of an n^3 exact grid strictly inside the box that lie on no curve (tests only:
    a grid is not complete, a cell thinner than its spacing is missed)."""
    axes = [[lo + (hi - lo) * Fraction(i, n + 1) for i in range(1, n + 1)] for lo, hi in box]
    for x in axes[0]:
        for y in axes[1]:
            for z in axes[2]:
                at = [fmpq(int(v.numerator), int(v.denominator)) for v in (x, y, z)]
                if all(p(*at) != 0 for p in polys):
                    yield x, y, z


def box_samples(geo: Geometry, boxes: Sequence[int], groups: Mapping[int, Iterable[Triple]],
                cells: dict | None = None, kept: KeptCells | None = None) -> list[tuple]:
    """A sample of every open cell of the box's refined arrangement (``geometry.cylindrical``), one per
    oriented sign vector. ``cells`` (one box's): the cell points of each list of polynomials met; ``kept``
    (any boxes' of one geometry): the points kept of each decomposition made.

    The decomposition is made in the variable order of ``_variable_order`` (``_renamed``): it costs a
    fraction of (s1, s2, s3)'s, and the boxes (b1, b2, b3) and (b1, b3, b2) then share one. Any variable
    order samples every open region of the arrangement, and each region's walk is the same
    (docs/refinement.md, "Per robot-0 interval"), so the permuted points serve. The points kept are one
    per sign vector of a list closed under the swap of robots 2 and 3 (with the inverse denominators of
    their curves, ``_mirrored``), and each box keeps one per vector of its own oriented list from those,
    the vectors it would keep from all the points.
    """
    polys, extra, box = _box_polys(geo, boxes, groups)
    plain = _monic(polys)
    if not plain:
        return [tuple((lo + hi) / 2 for lo, hi in box)]
    oriented = {**_monic(extra), **plain}
    wide = {**_monic(_mirrored(geo, boxes)), **oriented}
    order = _variable_order(plain.values(), boxes)
    if order != tuple(range(len(order))):
        texts = {k: _monic([_renamed(p, order)]).popitem() for k, p in wide.items()}
        plain = dict(texts[k] for k in plain)
        wide = dict(texts.values())
    ordered = tuple(box[o] for o in order)
    key = (ordered, tuple(sorted(plain)), tuple(sorted(wide)))
    points = None if kept is None else kept.get(key)
    if points is None:
        points = None if cells is None else cells.get(key[:2])
        if points is None:
            points = list(open_cell_points([plain[k] for k in key[1]], ordered))
            if cells is not None:
                cells[key[:2]] = points
        points = distinct_walks([wide[k] for k in key[2]], points)
        if kept is not None:
            kept.put(key, points)
    back = [order.index(i) for i in range(len(order))]
    mine = [tuple(point[j] for j in back) for point in points]
    return [tuple(map(to_fraction, point)) for point in distinct_walks([oriented[k] for k in sorted(oriented)], mine)]


class KeptCells:
    """The points kept of each decomposition made for the boxes of one refined task, by their polynomials
    and box; at most about ``LIMIT`` points (some hundreds of MB): all are dropped when more would be held."""

    LIMIT = 1_000_000

    def __init__(self):
        self._points: dict[tuple, list[tuple]] = {}
        self._held = 0

    def get(self, key: tuple) -> list[tuple] | None:
        return self._points.get(key)

    def put(self, key: tuple, points: list[tuple]) -> None:
        if self._held + len(points) > self.LIMIT:
            self._points.clear()
            self._held = 0
        self._points[key] = points
        self._held += len(points)


def _variable_order(polys: Iterable[fmpq_mpoly], boxes: Sequence[int]) -> tuple[int, ...]:
    """The robots in the order of the decomposition's variables. The one eliminated first (the last) is in
    the fewest polynomials, then of the lowest degrees, then in the lower interval: its pairs of
    polynomials make the resultants, so this keeps the projection small. On shards 40 and 69 of (d) with
    four robots it gave 0.20 and 0.55 of the points of (s1, s2, s3), against 0.12 and 0.29 for the best
    order of each decomposition (1,344 and 1,339 of them, each made in all six orders)."""
    degrees = [p.degrees() for p in polys]

    def weight(v: int) -> tuple:
        return sum(1 for d in degrees if d[v]), sum(d[v] for d in degrees), boxes[v], v
    return tuple(sorted(range(len(boxes)), key=weight, reverse=True))


def _renamed(p: fmpq_mpoly, order: Sequence[int]) -> fmpq_mpoly:
    """The polynomial with variable order[j] renamed j."""
    gens = CTX3.gens()
    return p.compose(*(gens[order.index(i)] for i in range(len(order))))


def _mirrored(geo: Geometry, boxes: Sequence[int]) -> list[fmpq_mpoly]:
    """The denominators of the inverses of the curves s3 = f(s2) of robots 2 and 3: they orient each curve
    as a function of s3, as the oriented list's denominators of f do as a function of s2."""
    s3 = CTX3.gens()[2]
    return [_denominator(f.inverse(), s3) for f in geo.curves(boxes[1], boxes[2])]


def hooked_samples(walker, groups: Mapping[tuple[int, ...], Mapping[int, Iterable[Triple]]],
                   samples: Iterable[tuple]) -> Iterator[tuple]:
    """The plain cell samples ((b1, s1), (b2, s2), (b3, s3)) whose hooked walks can record a refined
    state or row not recorded yet: per box, the first of each (fixed bits, oriented sign vector), in
    order; ``groups[box]``: robot 0's intervals walked there (``walk(..., within=...)``), each with its
    split triples (none for a neighbour).

    The polynomials are the box's oriented ones over those intervals, which place every cut, root and
    end of robot 0 there, and each root against its interval's middle. The second placing matters
    because moves between two quiet intervals are recorded by the first walk of each fixed intervals
    and bits only: a later walk's pieces in a quiet interval stop at its middle, the quiet sample. Every
    other arc of a split state is walked from both of its ends by every walk, so where a root lies
    against an active arc's sample changes which move records a piece, not which pieces and rows
    are recorded. So a later sample alike an earlier one records nothing the earlier one did not; a
    sample on a zero set keeps its zero signs and is alike only to samples on the same zero sets.
    """
    geo = walker.geo
    for box, run in groupby(samples, key=lambda sample: tuple(b for b, _ in sample)):
        run = list(run)
        polys, extra, _ = _box_polys(geo, box, groups[box])
        for a, trios in groups[box].items():
            iv = geo.ev.intervals[a]
            middle = to_fmpq((iv.lo + iv.hi) / 2)
            extra += [B + A * middle for A, B in _split_parts(geo, (a, *box), trios)[0]]
        signs = signs_at(_distinct(polys + extra), [tuple(s for _, s in sample) for sample in run])
        seen = set()
        for sample, vector in zip(run, signs):
            key = (*walker.fixed_bits(0, dict(zip((1, 2, 3), sample))), vector.tobytes())
            if key not in seen:
                seen.add(key)
                yield sample


def split_boxes4(rec, space) -> dict[tuple[int, int, int], dict[int, set]]:
    """(b1, b2, b3) -> {robot 0's interval: its split triples}, over the split plain states."""
    boxes: dict = {}
    for x, key in enumerate(space.keys):
        trios = rec.triples_of(x)
        if trios:
            boxes.setdefault((key[1], key[2], key[3]), {}).setdefault(key[0], set()).update(trios)
    return boxes


def near_groups(groups: Mapping[int, Iterable[Triple]], a: int, count: int) -> dict[int, Iterable[Triple]]:
    """The split triples of interval a and of its split neighbours a - 1, a + 1 (of ``count``)."""
    return {b: groups[b] for b in sorted({(a - 1) % count, a, (a + 1) % count}) if b in groups}


def walk_refined_cells4(walker, rec) -> int:
    """Walk robot 0 near every split interval of every split box of three fixed robots, from every
    refined cell of that interval and its split neighbours; the number of walks.

    Why it is complete (docs/refinement.md, "Per robot-0 interval"): the hook records pieces only on
    moves with a split end, and with robots 1, 2, 3 in the box every split state has robot 0 in an
    interval a of ``groups``; those moves lie inside such an a or across one of its ends, which
    ``walk(..., only={a})`` records. What a full walk records at a (its arcs' pieces, end to end, and
    the moves across its ends into the neighbours' end pieces) is decided by a's cuts and roots, the
    roots of a - 1, a + 1 at the shared ends (none if quiet or unsplit), and the plain curves of the
    fixed pairs and of robot 0 in a - 1, a, a + 1: a function of the oriented sign vector of those
    polynomials (``interval_samples4``), a part of the whole box's list. So each cell of the whole
    box gives its part near a from a sample of the smaller cell holding it, and what a walk near a
    records besides (the neighbours' end arcs up to their samples) a full walk records too.
    """
    walks = 0
    kept = KeptCells()
    for boxes, groups in sorted(split_boxes4(rec, walker.space).items()):
        for a, samples in interval_samples4(walker.geo, boxes, groups, kept):
            for sample in samples:
                walker.walk(0, fixed_at(boxes, sample), only={a})
                walks += 1
    return walks


def interval_samples4(geo: Geometry, boxes: Sequence[int], groups: Mapping[int, Iterable[Triple]],
                      kept: KeptCells | None = None) -> list[tuple[int, list]]:
    """(a, the samples of a's refined cells) for each split interval a of the box, a ascending.

    The plain curves are those of robot 0 in a - 1, a, a + 1 only (``Geometry.restricted``): the
    walk near a meets no other interval's cuts. Intervals whose lists of plain polynomials are the
    same share one decomposition (about a fifth of them in the shards of (d) with four robots).
    """
    count = len(geo.ev.intervals)
    out = []
    cells: dict = {}
    for a in sorted(groups):
        view = geo.restricted({(a - 1) % count, a, (a + 1) % count, *boxes})
        out.append((a, box_samples(view, boxes, near_groups(groups, a, count), cells, kept)))
    return out


def fixed_at(boxes: Sequence[int], sample: Sequence[Fraction]) -> dict[int, tuple[int, Fraction]]:
    """Robots 1, 2, 3 in the box's intervals at the sample's parameters."""
    return {r: (b, s) for r, b, s in zip((1, 2, 3), boxes, sample)}
