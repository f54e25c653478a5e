"""Refined states: where a concurrency of three windows can change covering inside a state.

A plain state is *split* when its labeler finds window triples whose concurrency could change
covering (``Labels.unsure``). For each such triple the refined state records whether the small
triangle of the three pairwise crossing windows lies in all three pockets (``+``: nobody sees it)
or in none (``-``); docs/refinement.md proves that the sequence and these values decide covering.

The refined transitions are read off the same walks as the plain ones: the concurrency
determinant of a triple is linear in the moving robot's edge parameter (the other robots fixed),
so along every arc of a split state it vanishes at most once, at a rational point; the arc is cut
there. Consecutive pieces are transitions, each with a configuration and crossing point.
"""
from __future__ import annotations

from bisect import bisect_left, bisect_right
from fractions import Fraction
from typing import Sequence

import numpy as np
from gmpy2 import mpq

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.labels import Chord, StateLabeler, _chord_points, _det3, _triangle_inside, _window_line
from lts2smv.geometry.predicates import Point

CACHE = 1_000_000  # entries of each of the recorder's geometry caches
Triple = tuple[tuple[int, int], ...]  # (robot, pocket index in its interval) of three robots, in robot order
Config = tuple[tuple[int, Fraction], ...]


class RefineRecorder:
    """Collects refined states and the transitions touching split states from the walks."""

    def __init__(self, ev: Events, k: int, space, certificates=None):
        self.ev, self.k, self.space = ev, k, space
        self.labeler = StateLabeler(ev, k)
        self.certificates = certificates  # a certificates.Recorder for the plain rows, or None
        self.triples: dict[int, tuple[Triple, ...]] = {}
        self.ids: dict[tuple[int, tuple[bool, ...]], int] = {}
        self.keys: list[tuple[int, tuple[bool, ...]]] = []
        self.configs: list[Config] = []
        self.found: dict[tuple[int, int, int], tuple[Config, tuple[int, Fraction]]] = {}
        self.candidates: frozenset | None = None  # if known: the only plain states that can be split
        # Both depend on the triple's three robots only; the walks meet the same ones many times.
        self._unseen: dict = {}
        self._roots: dict = {}
        self._chords: dict = {}  # (interval, parameter, pocket index) -> chord: the fixed robots' recur
        self._lines: dict = {}  # (interval, pocket index, parameter) -> window line, likewise
        self._trio_robots: dict = {}
        # One walk's own caches: the walker gives each walk its own parameter list, in which only the
        # walking robot's entry changes, so within a walk a root needs only (interval, triple) and a
        # value only (triple, the walker's place) or the triple alone when the walker is not in it.
        self._walk_params: list | None = None
        self._walk_roots: dict = {}
        self._walk_values: dict = {}
        self._walk_arc_roots: dict = {}

    def _robots(self, trio: Triple) -> tuple[int, int, int]:
        """The triple's three robots, in order (``robots_of``), cached per triple."""
        hit = self._trio_robots.get(trio)
        if hit is None:
            hit = self._trio_robots[trio] = tuple(r for r, _ in robots_of(trio))
        return hit

    def _line(self, b: int, x: int, s) -> tuple:
        return _cached(self._lines, (b, x, s), lambda: exact_line(self.ev, b, x, s))

    def _chord(self, a: int, t, idx: int) -> Chord:
        return _cached(self._chords, (a, t, idx), lambda: exact_chord(self.labeler, a, t, idx))

    # -- per plain state ---------------------------------------------------------------------
    def triples_of(self, x: int) -> tuple[Triple, ...]:
        hit = self.triples.get(x)
        if hit is None and self.candidates is not None and x not in self.candidates:
            return ()
        if hit is None:
            key = self.space.keys[x]
            k = self.k
            lab = self.labeler.labels(key[:k], self.space.witness[x], key[k:])
            out = []
            for trio in lab.unsure:
                out.append(tuple((r, _pocket_index(self.ev, key[r], pivot)) for r, pivot in trio))
            hit = tuple(out)
            self.triples[x] = hit
        return hit

    def values(self, x: int, config: Config) -> tuple[bool, ...]:
        """For each split triple of x: whether its triangle lies in all three pockets at ``config``."""
        return tuple(self._value(trio, config) for trio in self.triples_of(x))

    def _value(self, trio: Triple, config: Config) -> bool:
        r0, r1, r2 = self._robots(trio)
        key = (trio, config[r0], config[r1], config[r2])
        hit = self._unseen.get(key)
        if hit is None:
            if len(self._unseen) > CACHE:
                self._unseen.clear()
            hit = self._unseen[key] = triangle_unseen(self.labeler, config, trio, self._chord)
        return hit

    def _walk_state(self, x: int, config: Config, m: int) -> int:
        """``state(x, config)`` for a configuration of the current walk of robot m (``_walk_values``)."""
        seen = self._walk_values
        out = []
        for trio in self.triples_of(x):
            key = (trio, config[m]) if m in self._robots(trio) else trio
            hit = seen.get(key)
            if hit is None:
                hit = seen[key] = self._value(trio, config)
            out.append(hit)
        return self.placed(x, tuple(out), config)

    def state(self, x: int, config: Config) -> int:
        return self.placed(x, self.values(x, config), config)

    def placed(self, x: int, values: tuple[bool, ...], config: Config) -> int:
        """The refined state (x, values), created with ``config`` if new."""
        key = (x, values)
        rid = self.ids.get(key)
        if rid is None:
            rid = len(self.keys)
            self.ids[key] = rid
            self.keys.append(key)
            self.configs.append(config)
        return rid

    # -- walker hook -------------------------------------------------------------------------
    def link(self, m: int, intervals, params, x: int, y: int, before, after, crossing) -> None:
        if self.certificates is not None:
            self.certificates.link(m, intervals, params, x, y, before, after, crossing)
        known = self.candidates
        tx = self.triples_of(x) if known is None or x in known else ()
        ty = self.triples_of(y) if known is None or y in known else ()
        if not tx and not ty:
            return  # the plain transition is the refined one
        if params is not self._walk_params:  # another walk
            self._walk_params, self._walk_roots, self._walk_values, self._walk_arc_roots = params, {}, {}, {}
        base = list(zip(intervals, params))
        ev = self.ev
        a_y = after[0]
        edge_x, edge_y = ev.intervals[before[0]].edge, ev.intervals[a_y].edge
        # The crossing in y's edge parameter: the same point, or the start of y's edge when the
        # crossing is the end of x's edge (a vertex).
        end_y = crossing[1] if crossing[0] == edge_y else ev.intervals[a_y].lo
        ours = self.pieces(base, m, before, crossing[1], tx)  # from x's sample to the crossing
        theirs = self.pieces(base, m, after, end_y, ty)[::-1]  # crossing to y's sample
        # Pieces in clockwise order, each with the crossing into the next one.
        chain = [(x, cfg, (edge_x, cut)) for cfg, cut in ours[:-1]]
        chain.append((x, ours[-1][0], crossing))
        for j, (cfg, _) in enumerate(theirs):
            nxt = (edge_y, theirs[j + 1][1]) if j + 1 < len(theirs) else None
            chain.append((y, cfg, nxt))
        ids = [self._walk_state(p, cfg, m) for p, cfg, _ in chain]
        for i in range(len(ids) - 1):
            cut = chain[i][2]
            self._add((ids[i], 2 * m, ids[i + 1]), chain[i][1], cut)
            self._add((ids[i + 1], 2 * m + 1, ids[i]), chain[i + 1][1], cut)

    def _add(self, key, config: Config, crossing) -> None:
        if key not in self.found:
            self.found[key] = (config, crossing)

    def _arc_roots(self, base: list, m: int, a: int, triples) -> list[Fraction]:
        """The distinct concurrency roots, sorted, of robot m in interval a (the others at ``base``) of the
        triples with m in them: the others' values are constant along the walk. Kept per walk."""
        hit = self._walk_arc_roots.get((a, triples))
        if hit is not None:
            return hit
        roots = set()
        mine = self._walk_roots
        for trio in triples:
            robots = self._robots(trio)
            if m not in robots:
                continue
            r = mine.get((a, trio), mine)
            if r is mine:
                key = (m, a, trio, *(base[q] for q in robots if q != m))
                r = self._roots.get(key, self)
                if r is self:
                    if len(self._roots) > CACHE:
                        self._roots.clear()
                    r = self._roots[key] = concurrency_root(self.ev, base, m, a, trio, self._line)
                mine[(a, trio)] = r
            if r is not None:
                roots.add(r)
        hit = self._walk_arc_roots[(a, triples)] = sorted(roots)
        return hit

    def pieces(self, base: list, m: int, start: tuple[int, Fraction], end: Fraction, triples) -> list[tuple[Config, Fraction]]:
        """Pieces of robot m's arc from its sample ``start`` towards ``end``: (sample config, cut after it).

        The cut after a piece is the root where the next piece begins (towards ``end``); the
        last piece's cut is ``end``.
        """
        a, t0 = start

        def config(t):
            cfg = list(base)
            cfg[m] = (a, t)
            return tuple(cfg)

        roots = self._arc_roots(base, m, a, triples)
        if not roots:  # one piece, the sample's (the usual case)
            return [(config(t0), end)]
        if t0 < end:
            ordered = roots[bisect_right(roots, t0):bisect_left(roots, end)]
        else:
            ordered = roots[bisect_right(roots, end):bisect_left(roots, t0)][::-1]
        out = []
        first = t0
        if t0 in roots:
            # The sample stands on a concurrency: start with the piece just behind it (the sample is
            # the middle of its arc, so the arc reaches |end - t0| behind it) and cross at t0.
            gap = min([abs(end - t0), *(abs(r - t0) for r in roots if r != t0)])
            out.append((config(t0 - gap / 2 if t0 < end else t0 + gap / 2), t0))
            first = (t0 + (ordered[0] if ordered else end)) / 2
        samples = [first] + [(u + v) / 2 for u, v in zip(ordered, [*ordered[1:], end])]
        cuts = [*ordered, end]
        out.extend((config(t), cut) for t, cut in zip(samples, cuts))
        return out


def _cached(table: dict, key, make):
    """``table[key]``, made by ``make()`` when missing; the table is emptied when it holds CACHE entries."""
    hit = table.get(key)
    if hit is None:
        if len(table) > CACHE:
            table.clear()
        hit = table[key] = make()
    return hit


def _pocket_index(ev: Events, interval: int, pivot: int) -> int:
    for i, pocket in enumerate(ev.pockets[interval]):
        if pocket.pivot == pivot:
            return i
    raise ValueError(f"no pocket through p{pivot + 1} in interval {interval}")


def robots_of(trio) -> Triple:
    """((robot, pocket index), ...) of a triple; three bare pocket indices mean robots 0, 1, 2."""
    return tuple((r, x) if isinstance(x, int) else x for r, x in enumerate(trio))


def concurrency_root(ev: Events, base: Sequence[tuple[int, Fraction]], m: int, a: int, trio: Triple,
                     line=None) -> Fraction | None:
    """The edge parameter of robot m (in interval a, others at ``base``) where the triple's windows meet.

    The determinant of the three window lines is linear in m's parameter: D(t) = D(0) + (D(1) - D(0)) t.
    (In gmpy2 rationals, exact and several times faster than Fractions; the root is given as a Fraction.)
    ``line(b, x, s)``: a window line (``exact_line`` by default; the recorder caches it).
    """
    line = line or (lambda b, x, s: exact_line(ev, b, x, s))

    def det(t: Fraction):
        return _det3(*(line(a, x, t) if r == m else line(base[r][0], x, base[r][1]) for r, x in robots_of(trio)))

    d0, d1 = det(Fraction(0)), det(Fraction(1))
    if d0 == d1:
        return None
    root = d0 / (d0 - d1)
    return Fraction(int(root.numerator), int(root.denominator))


def exact_line(ev: Events, b: int, x: int, s: Fraction) -> tuple:
    """The window line of pocket x of a robot in interval b at s (``labels._window_line``) in gmpy2 rationals."""
    return tuple(map(mpq, _window_line(ev, b, x, s)))


def exact_chord(labeler: StateLabeler, a: int, t: Fraction, idx: int) -> Chord:
    """Pocket idx's chord of a robot in interval a at t, its end points in gmpy2 rationals (exact, and the
    triangle test is several times faster on them than on Fractions)."""
    arc = labeler._arcs(a, t)[idx]
    return Chord(arc, tuple(Point(mpq(p.x), mpq(p.y)) for p in _chord_points(labeler.ev, a, t, idx, arc)))


def triangle_unseen(labeler: StateLabeler, config: Config, trio: Triple, chord=None) -> bool:
    """Whether the small triangle of the triple's windows lies in all three pockets (else in none).

    ``chord(a, t, idx)``: a robot's pocket chord (``exact_chord`` by default; the recorder caches it).
    """
    chord = chord or (lambda a, t, idx: exact_chord(labeler, a, t, idx))
    inside = _triangle_inside(*(chord(*config[r], idx) for r, idx in robots_of(trio)))
    if inside not in (0, 3):
        raise AssertionError("a split triple's triangle must lie in all or none of the pockets")
    return inside == 3


def permuted(rec: RefineRecorder, k: int, m: int, mapped, add=None) -> None:
    """Refined rows of robot m: robot 0's, with the roles of robots 0 and m exchanged.

    ``mapped[x]``: the plain state x with the roles exchanged. ``add(row, config, crossing)`` takes
    each new row (by default the recorder's ``found``).
    """
    add = add or rec._add
    mine = [(key, v) for key, v in rec.found.items() if key[1] < 2]
    images: dict[int, tuple | None] = {}  # plain state -> where its split triples' values go (``_image_places``)
    known: dict[int, int] = {}  # refined id -> its image's id, when its values carry over (the same for every row)
    for (src, a, dst), (config, crossing) in mine:
        swapped = list(config)
        swapped[0], swapped[m] = swapped[m], swapped[0]
        swapped = tuple(swapped)
        s2 = known.get(src)
        if s2 is None:
            s2 = _exchanged_state(rec, src, m, int(mapped[rec.keys[src][0]]), swapped, images, known)
        d2 = known.get(dst)
        if d2 is None:
            # The destination's configuration: the source's own, past the crossing, is not stored;
            # its refined identity follows from the destination's values with the roles exchanged.
            cfg = list(rec.configs[dst])
            cfg[0], cfg[m] = cfg[m], cfg[0]
            d2 = _exchanged_state(rec, dst, m, int(mapped[rec.keys[dst][0]]), tuple(cfg), images, known)
        add((s2, a + 2 * m, d2), swapped, crossing)


def _exchanged_state(rec: RefineRecorder, rid: int, m: int, x2: int, config: Config, images: dict, known: dict) -> int:
    """The refined state of plain state x2 at ``config``: refined state rid with the roles of robots 0
    and m exchanged. Its values are rid's, each under its triple's image (the same three windows, so
    the same triangle); only when some split triple of x2 is no image are they computed again (at
    ``config``). Otherwise the state does not depend on ``config`` (which only names it if it is new),
    and ``known`` keeps it for rid."""
    x, values = rec.keys[rid]
    places = images.get(x, images)
    if places is images:
        places = images[x] = _image_places(rec, x, x2, m)
    if places is None:
        return rec.state(x2, config)
    known[rid] = rec.placed(x2, tuple(values[j] for j in places), config)
    return known[rid]


def _image_places(rec: RefineRecorder, x: int, x2: int, m: int) -> tuple[int, ...] | None:
    """For each split triple of x2 (x with robots 0 and m exchanged), the place among x's split triples
    of the one whose image it is; None when some has none (or their numbers differ)."""
    swap = {0: m, m: 0}
    mine = rec.triples_of(x)
    place = {tuple(sorted((swap.get(r, r), i) for r, i in robots_of(t))): j for j, t in enumerate(mine)}
    got = [place.get(tuple(sorted(robots_of(t)))) for t in rec.triples_of(x2)]
    return None if len(got) != len(mine) or None in got else tuple(got)
