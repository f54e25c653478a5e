"""The labels' triangle test: hand-worked chords, and random ones against corners found as points."""
from __future__ import annotations

import random
from fractions import Fraction as F

from gmpy2 import mpq

from lts2smv.abstraction.labels import Chord, _inside, _triangle_inside
from lts2smv.geometry.predicates import Point


def _chord(arc, p, q, kind=F) -> Chord:
    return Chord(tuple(F(v) for v in arc), (Point(kind(p[0]), kind(p[1])), Point(kind(q[0]), kind(q[1]))))


def test_hand_worked_chords():
    # a: y = 0 from (0, 0) to (10, 0); b: x = 2 from (2, -5) to (2, 5); c: y = x - 4 from (0, -4) to (10, 6).
    # Corners: on a at a's crossing with b, x = 2 (parameter 1/5), against a's crossing with c, x = 4 (2/5);
    # on b at (2, -2) (3/10) against (2, 0) (1/2); on c at (4, 0) (2/5) against (2, -2) (1/5).
    # So the corner is in the third pocket iff: a starts inside c's arc; b starts inside a's; c does not
    # start inside b's.
    ends = {"a": ((0, 0), (10, 0)), "b": ((2, -5), (2, 5)), "c": ((0, -4), (10, 6))}
    cases = [  # arcs of a, b, c; the count
        (((1, 2), (3, 4), (5, 6)), 1),
        (((1, 2), (3, 4), (F(1, 2), 6)), 2),
        (((1, 2), (F(3, 2), 9), (F(1, 2), 6)), 3),
        (((1, 2), (3, 9), (5, 6)), 0),
    ]
    for kind in (F, mpq):
        for arcs, count in cases:
            a, b, c = (_chord(arc, *ends[n], kind) for arc, n in zip(arcs, "abc"))
            assert _triangle_inside(a, b, c) == count


def _crossing(u: Chord, v: Chord) -> tuple[F, F]:
    """The lines' common point, by Cramer's rule."""
    (p, q), (r, s) = u.ends, v.ends
    a1, b1, c1 = q.y - p.y, p.x - q.x, (q.y - p.y) * p.x + (p.x - q.x) * p.y
    a2, b2, c2 = s.y - r.y, r.x - s.x, (s.y - r.y) * r.x + (r.x - s.x) * r.y
    det = a1 * b2 - a2 * b1
    return (c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det


def _along(u: Chord, point) -> F:
    """The parameter of a point of u's line along u, by projection onto its direction."""
    (p, q) = u.ends
    dx, dy = q.x - p.x, q.y - p.y
    return ((point[0] - p.x) * dx + (point[1] - p.y) * dy) / (dx * dx + dy * dy)


def _reference(a: Chord, b: Chord, c: Chord) -> int:
    count = 0
    for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
        corner, cut = _along(u, _crossing(u, v)), _along(u, _crossing(u, w))
        count += corner < cut if _inside(u.arc[0], w.arc) else corner > cut
    return count


def test_random_chords_against_corners_as_points():
    rng = random.Random(5)

    def value():
        return F(rng.randint(-40, 40), rng.randint(1, 7))

    seen = set()
    for _ in range(3000):
        chords = []
        for _ in range(3):
            p, q = (value(), value()), (value(), value())
            if p == q:
                break
            arc = (F(rng.randint(0, 19), 2), F(rng.randint(0, 19), 2))
            chords.append(_chord(arc, p, q))
        if len(chords) < 3:
            continue
        dirs = [(c.ends[1].x - c.ends[0].x, c.ends[1].y - c.ends[0].y) for c in chords]
        if any(dirs[i][0] * dirs[j][1] == dirs[i][1] * dirs[j][0] for i, j in ((0, 1), (1, 2), (0, 2))):
            continue  # parallel lines have no triangle
        expected = _reference(*chords)
        seen.add(expected)
        assert _triangle_inside(*chords) == expected
        as_mpq = [Chord(c.arc, tuple(Point(mpq(p.x), mpq(p.y)) for p in c.ends)) for c in chords]
        assert _triangle_inside(*as_mpq) == expected
    assert seen == {0, 1, 2, 3}
