"""Which pairs of non-adjacent polygon edges meet, without testing all n^2 / 2 pairs.

Edges are swept by the left end of their bounding boxes; a pair gets the exact test only
when the boxes overlap in x and y. Coordinates are scaled to integers first (one common
denominator), so every test is integer arithmetic. Typical polygons cost O(n log n); a
polygon whose edges' boxes overlap pairwise still costs O(n^2), as before.
"""
from __future__ import annotations

from math import lcm
from typing import Iterator, Sequence

from lts2smv.geometry.predicates import Point, segments_intersect


def integer_scaled(vertices: Sequence[Point]) -> list[Point]:
    """The same polygon times the common denominator of its coordinates (orientation kept)."""
    den = lcm(*(c.denominator for p in vertices for c in p)) if vertices else 1
    return [Point(int(p.x * den), int(p.y * den)) for p in vertices]


def meeting_edges(vertices: Sequence[Point]) -> Iterator[tuple[int, int]]:
    """Pairs (i, j), i < j, of non-adjacent edges (edge i runs from v_i to v_{i+1}) that share a point."""
    pts = integer_scaled(vertices)
    n = len(pts)
    boxes = []
    for i in range(n):
        a, b = pts[i], pts[(i + 1) % n]
        boxes.append((min(a.x, b.x), max(a.x, b.x), min(a.y, b.y), max(a.y, b.y)))
    order = sorted(range(n), key=lambda i: boxes[i][0])
    active: list[int] = []
    for i in order:
        x0, _, y0, y1 = boxes[i]
        active = [j for j in active if boxes[j][1] >= x0]
        for j in active:
            lo, hi = (i, j) if i < j else (j, i)
            if hi == lo + 1 or (lo == 0 and hi == n - 1):
                continue  # adjacent edges share their vertex; checked separately
            if boxes[j][2] > y1 or boxes[j][3] < y0:
                continue
            if segments_intersect(pts[lo], pts[(lo + 1) % n], pts[hi], pts[(hi + 1) % n]):
                yield lo, hi
        active.append(i)
