"""What validate observes of one configuration: its boundary sequence and its labels.

The sequence merges the polygon's fixed points with the robots and their window ends, sorted by
spot; the labels are mutual visibility, connectivity of the visibility graph and exact covering.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple, Sequence

from lts2smv.geometry.predicates import Point, orient
from lts2smv.validating.covering import covered
from lts2smv.validating.polygon import Spot
from lts2smv.validating.visibility import Chord, chord, pocket_side, visible, window_end

if TYPE_CHECKING:
    from lts2smv.validating.geometry import Boundary

Projection = tuple[int, Spot, Point, int, bool]
MEMO_LIMIT = 20000


class NonGeneric(Exception):
    """The configuration is not generic: two points of the sequence coincide."""


class Observation(NamedTuple):
    """What the geometry says about one configuration."""

    sequence: tuple[str, ...]
    labels: dict[str, bool]


def projections(geo: "Boundary", s: Spot) -> list[Projection]:
    """Windows of the boundary point at spot s: (pivot, end spot, end, pocket side, structural).

    Memoised in ``geo.memo`` (walks move one robot; the others keep their spots)."""
    found = geo.memo.get(s)
    if found is not None:
        return found
    vs, n = geo.vertices, geo.n
    p = geo.point(s)
    ea, eb = vs[s[0]], vs[(s[0] + 1) % n]
    found = []
    for j in geo.reflex:
        end = window_end(geo, p, s, j)
        if end is None:
            continue
        found.append((j, end[0], end[1], pocket_side(geo, p, j), orient(ea, eb, vs[j]) == 0))
    if len(geo.memo) > MEMO_LIMIT:
        geo.memo.clear()
    geo.memo[s] = found
    return found


def sequence_of(geo: "Boundary", robots: Sequence[Spot], names: Sequence[str]) -> tuple[tuple[str, ...], list[Chord]]:
    """The boundary sequence of robots at the given spots and their windows; raises NonGeneric."""
    taken: dict[Spot, str] = {}
    for s, name in zip(robots, names):
        if s in geo.fixed or s in taken:
            raise NonGeneric(f"{name} stands on {geo.fixed.get(s) or taken[s]}")
        taken[s] = name
    chords: list[Chord] = []
    for r, (s, name) in enumerate(zip(robots, names)):
        for j, spot, q, side, structural in projections(geo, s):
            chords.append(chord(r, j, geo.vertices[j], q, side))
            label = f"{name}>p{j + 1}"
            if spot in geo.fixed:
                if structural:
                    continue  # r's edge lies on a line through the pivot
                raise NonGeneric(f"{label} falls on {geo.fixed[spot]}")
            if spot in taken:
                raise NonGeneric(f"{label} falls on {taken[spot]}")
            taken[spot] = label
    merged = dict(geo.fixed)
    merged.update(taken)
    return tuple(merged[s] for s in sorted(merged)), chords


def labels_of(geo: "Boundary", robots: Sequence[Spot], names: Sequence[str], chords: Sequence[Chord], covering: bool = True) -> dict[str, bool]:
    """see_ri_rj for every pair, connectivity and (when ``covering``) covering of robots at the given spots.

    Visibility of a pair is memoised in ``geo.memo`` by the two spots (batched samples keep some robots)."""
    points = [geo.point(s) for s in robots]
    labels: dict[str, bool] = {}
    k = len(robots)
    parent = list(range(k))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    memo = geo.memo
    for a in range(k):
        for b in range(a + 1, k):
            key = ("see", robots[a], robots[b])
            seen = memo.get(key)
            if seen is None:
                seen = memo[key] = visible(geo, points[a], robots[a], points[b])
            labels[f"see_{names[a]}_{names[b]}"] = seen
            if seen:
                parent[root(a)] = root(b)
    labels["connectivity"] = len({root(i) for i in range(k)}) == 1
    if covering:
        labels["covering"] = covered(geo, robots, points, chords)
    return labels


def observe(geo: "Boundary", robots: Sequence[Spot], names: Sequence[str], covering: bool = True, full: bool = True) -> Observation:
    """Sequence and (when ``full``) labels of robots at the given spots; raises NonGeneric."""
    sequence, chords = sequence_of(geo, robots, names)
    if not full:
        return Observation(sequence, {})
    return Observation(sequence, labels_of(geo, robots, names, chords, covering))
