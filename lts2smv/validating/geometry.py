"""Independent exact geometry for ``lts2smv validate``: the polygon with its fixed boundary points.

Nothing here shares the builder's event logic. Visibility, ray exits, windows, the boundary
sequence of a configuration and its labels are computed from scratch with exact rationals
(gmpy2 ``mpq``, several times faster than ``Fraction``),
using only the basic predicates ``cross``/``dot``/``orient``/``segments_intersect`` of
``geometry``. Boundary points are addressed by a *spot* ``(e, t)``: edge ``e`` (from vertex
``e`` to vertex ``e+1``, 0-based, clockwise) and parameter ``0 <= t < 1``; vertex ``i`` is
``(i, 0)``. Sorting spots sorts boundary points clockwise from p1.

The work is done by ``polygon`` (precomputed facts), ``visibility`` (segments, rays, windows),
``observation`` (sequence and labels) and ``covering`` (exact covering); ``Boundary`` bundles
the facts with the fixed points and offers them as methods.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from lts2smv.geometry.predicates import Point
from lts2smv.validating import covering, observation, visibility
from lts2smv.validating.observation import NonGeneric, Observation, Projection
from lts2smv.validating.polygon import ONE, ZERO, Polygon, Spot, polygon_facts
from lts2smv.validating.visibility import Chord

__all__ = ["Boundary", "Chord", "NonGeneric", "Observation", "ONE", "Spot", "ZERO", "merge_labels"]


@dataclass(frozen=True, slots=True)
class Boundary(Polygon):
    """A clockwise simple polygon with the precomputed fixed points of the boundary sequence.

    ``fixed`` maps a spot to the token of the fixed points there (vertices, vertex projections);
    ``memo`` caches the windows of spots (see ``observation.projections``)."""

    fixed: dict
    memo: dict

    @classmethod
    def of(cls, vertices: Sequence[Point]) -> "Boundary":
        facts = polygon_facts(vertices)
        return cls(**facts, fixed=fixed_points(Polygon(**facts)), memo={})

    def visible(self, p: Point, spot: Spot | None, q: Point) -> bool:
        """Whether the closed segment pq has no exterior point; p is on the boundary at spot, or interior (None)."""
        return visibility.visible(self, p, spot, q)

    def ray_end(self, origin: Point, through: int) -> tuple[Spot, Point] | None:
        """Where the ray from origin through vertex ``through`` first leaves P beyond it."""
        return visibility.ray_end(self, origin, through)

    def window_end(self, x: Point, spot: Spot | None, j: int) -> tuple[Spot, Point] | None:
        """The far end of the window of boundary point x through reflex vertex j, or None."""
        return visibility.window_end(self, x, spot, j)

    def projections(self, s: Spot) -> list[Projection]:
        """Windows of the boundary point at spot s (memoised)."""
        return observation.projections(self, s)

    def observe(self, robots: Sequence[Spot], names: Sequence[str], covering: bool = True, full: bool = True) -> Observation:
        """Sequence and (when ``full``) labels of robots at the given spots; raises NonGeneric."""
        return observation.observe(self, robots, names, covering, full)

    def covered(self, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> bool:
        """Exact: whether the union of the robots' visibility polygons is all of P."""
        return covering.covered(self, robots, points, chords)

    def uncovered_point(self, robots: Sequence[Spot], points: Sequence[Point], chords: Sequence[Chord]) -> Point | None:
        """An interior point no robot sees, or None when the robots cover P."""
        return covering.uncovered_point(self, robots, points, chords)

    def chords(self, robots: Sequence[Spot]) -> list[Chord]:
        """The robots' windows (including those whose end coincides with a fixed point)."""
        return covering.chords_of(self, robots)


def fixed_points(poly: Polygon) -> dict[Spot, str]:
    """Spot -> token of the points every sequence contains: the vertices and their projections."""
    vs, n = poly.vertices, poly.n
    groups: dict[Spot, list[str]] = {}
    for i in range(n):
        groups.setdefault((i, ZERO), []).append(f"p{i + 1}")
    for i in range(n):
        for j in poly.reflex:
            end = visibility.window_end(poly, vs[i], (i, ZERO), j)
            if end is not None:
                groups.setdefault(end[0], []).append(f"p{i + 1}>p{j + 1}")
    return {spot: merge_labels(labels) for spot, labels in groups.items()}


def merge_labels(labels: Sequence[str]) -> str:
    """One token for coincident points: vertices first, then the rest sorted as strings."""
    vertices = sorted((l for l in labels if ">" not in l), key=lambda s: int(s[1:]))
    rest = sorted(l for l in labels if ">" in l)
    return "=".join(vertices + rest)
