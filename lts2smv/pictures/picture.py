"""What a picture shows, as plain immutable data: the pure layer under ``lts2smv show``.

Everything geometric here is exact (``Fraction`` points), labels included (covering is decided by
the validator's exact geometry); only the hatched uncovered area is computed with shapely from the
exact visibility polygons, and it is only ever drawn. Nothing in this
module touches matplotlib or the file system beyond reading input documents.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from lts2smv.errors import InputError
from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.boundary import position, spot_of
from lts2smv.geometry.predicates import Point, on_segment, sees, signed_area2
from lts2smv.system import RobotSystem, fmt_point
from lts2smv.geometry.windows import reflex_vertices, windows
from lts2smv.validating.geometry import Boundary

CW, CCW = "cw", "ccw"
# Uncovered pieces smaller than this fraction of the polygon's area are float noise of the union.
_SLIVER = 1e-9


@dataclass(frozen=True, slots=True)
class Tick:
    """A one-robot event point on the boundary, on clockwise edge ``edge`` (p_{e+1} -> p_{e+2})."""

    point: Point
    edge: int


@dataclass(frozen=True, slots=True)
class RobotMark:
    name: str
    point: Point
    edge: int


@dataclass(frozen=True, slots=True)
class WindowSegment:
    """Window w(robot, p_{pivot+1}): from the reflex vertex to its projection ``end``."""

    robot: int
    pivot: int
    start: Point
    end: Point


@dataclass(frozen=True, slots=True)
class Motion:
    """The robot that moves (highlighted) and the boundary point it heads for."""

    robot: int
    direction: str
    toward: Point


@dataclass(frozen=True, slots=True)
class Picture:
    """Everything one frame draws. ``polygon`` is clockwise with p1 first."""

    polygon: tuple[Point, ...]
    reflex: tuple[int, ...]
    ticks: tuple[Tick, ...]
    robots: tuple[RobotMark, ...]
    windows: tuple[WindowSegment, ...]
    visibility: tuple[tuple[Point, ...], ...]
    see_edges: tuple[tuple[int, int], ...]
    uncovered: tuple[tuple[tuple[float, float], ...], ...]
    labels: tuple[tuple[str, bool], ...]
    title: str
    motion: Motion | None = None

    @property
    def vertex_names(self) -> tuple[str, ...]:
        return tuple(f"p{i + 1}" for i in range(len(self.polygon)))

    @property
    def true_labels(self) -> tuple[str, ...]:
        return tuple(name for name, value in self.labels if value)


# ---------------------------------------------------------------- boundary positions

def edge_of(p: Point, vertices: Sequence[Point]) -> int:
    """The edge of boundary point p (a vertex p_i gives edge i, the one starting there)."""
    spot = spot_of(p, vertices)
    if spot is None:
        raise ValueError(f"{fmt_point(p)} is not on the boundary")
    return spot[0]


# ---------------------------------------------------------------- visibility

def visibility_polygon(p: Point, vertices: Sequence[Point], reflex: Sequence[int] | None = None) -> tuple[Point, ...]:
    """The exact visibility polygon of boundary point p, starting at p, clockwise.

    Each window w(p, v) with end e cuts off a pocket: the boundary chain between v and e on the
    side away from p. Walking the boundary clockwise from p, the pocket's boundary is replaced
    by the window; nested pockets disappear inside the outer one.
    """
    n = len(vertices)
    reflex = reflex_vertices(vertices) if reflex is None else reflex
    origin = position(p, vertices)

    def rel(q: Point) -> Fraction:
        return (position(q, vertices) - origin) % n

    cuts = []
    for w in windows(p, vertices, reflex):
        a, b = vertices[w.pivot], w.end
        ra, rb = rel(a), rel(b)
        cuts.append((ra, a, rb, b) if ra < rb else (rb, b, ra, a))
    cuts.sort(key=lambda c: (c[0], -c[2]))
    merged: list[tuple[Fraction, Point, Fraction, Point]] = []
    for cut in cuts:
        if merged and cut[0] < merged[-1][2]:
            if cut[2] > merged[-1][2]:  # overlapping pockets: not expected; keep the outer hull
                last = merged[-1]
                merged[-1] = (last[0], last[1], cut[2], cut[3])
            continue
        merged.append(cut)
    marks: list[tuple[Fraction, int, Point]] = [(Fraction(0), 0, p)]
    for i, v in enumerate(vertices):
        r = rel(v)
        if r != 0 and not any(lo < r < hi for lo, _, hi, _ in merged):
            marks.append((r, 1, v))
    for lo, a, hi, b in merged:
        marks.append((lo, 0, a))
        marks.append((hi, 2, b))
    marks.sort(key=lambda m: (m[0], m[1]))
    out: list[Point] = []
    for _, _, q in marks:
        if not out or out[-1] != q:
            out.append(q)
    while len(out) > 1 and out[-1] == out[0]:
        out.pop()
    return tuple(out)


def see_graph(robots: Sequence[Point], vertices: Sequence[Point]) -> tuple[tuple[int, int], ...]:
    """Pairs (i, j), i < j, of robots that see each other (exact)."""
    k = len(robots)
    return tuple((i, j) for i in range(k) for j in range(i + 1, k) if sees(robots[i], robots[j], vertices))


def connected(k: int, edges: Sequence[tuple[int, int]]) -> bool:
    if k == 0:
        return True
    reach, todo = {0}, [0]
    while todo:
        a = todo.pop()
        for i, j in edges:
            for x, y in ((i, j), (j, i)):
                if x == a and y not in reach:
                    reach.add(y)
                    todo.append(y)
    return len(reach) == k


def _floats(points: Sequence[Point]) -> list[tuple[float, float]]:
    return [(float(q.x), float(q.y)) for q in points]


def uncovered_regions(vertices: Sequence[Point], visibility: Sequence[Sequence[Point]]) -> tuple[tuple[tuple[float, float], ...], ...]:
    """P minus the union of the visibility polygons (shapely, floats), as exterior rings.

    Rings are normalised (clockwise, starting at the lexicographically least point, rounded to
    12 significant digits) and sorted, so the same input always gives the same data.
    """
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    whole = Polygon(_floats(vertices))
    seen = unary_union([Polygon(_floats(v)).buffer(0) for v in visibility if len(v) >= 3])
    rest = whole.difference(seen)
    pieces = [g for g in getattr(rest, "geoms", [rest]) if g.geom_type == "Polygon"]
    rings = []
    for g in pieces:
        if g.is_empty or g.area <= _SLIVER * whole.area:
            continue
        ring = [(float(f"{x:.12g}"), float(f"{y:.12g}")) for x, y in list(g.exterior.coords)[:-1]]
        area2 = sum(ring[i][0] * ring[(i + 1) % len(ring)][1] - ring[(i + 1) % len(ring)][0] * ring[i][1] for i in range(len(ring)))
        if area2 > 0:
            ring.reverse()
        start = ring.index(min(ring))
        rings.append(tuple(ring[start:] + ring[:start]))
    return tuple(sorted(rings))


def exact_covering(vertices: Sequence[Point], robots: Sequence[Point]) -> bool:
    """Whether the robots together see all of P, decided exactly (no area tolerance)."""
    boundary = Boundary.of(vertices)
    spots = [boundary.spot_of(r) for r in robots]
    return boundary.covered(spots, [boundary.point(s) for s in spots], boundary.chords(spots))


def configuration_labels(names: Sequence[str], see_edges: Sequence[tuple[int, int]], covering: bool) -> tuple[tuple[str, bool], ...]:
    """``connectivity``, ``covering``, then ``see_<ri>_<rj>`` for every pair, with their values."""
    k = len(names)
    pairs = tuple((f"see_{names[i]}_{names[j]}", (i, j) in see_edges) for i in range(k) for j in range(i + 1, k))
    return (("connectivity", connected(k, see_edges)), ("covering", covering)) + pairs


# ---------------------------------------------------------------- event ticks

def event_points(system: RobotSystem) -> tuple[Point, ...]:
    """The one-robot event points I, as the builder computes them (``lts2smv.abstraction.events``)."""
    from lts2smv.abstraction import events  # lazy: the event structure is only needed when a picture is made

    ev = events.compute_events(system)
    points = {ev.point_at(e, t) for e, t in ev.events}
    return tuple(sorted(points, key=lambda q: position(q, system.vertices)))


def ticks(system: RobotSystem) -> tuple[Tick, ...]:
    return tuple(Tick(q, edge_of(q, system.vertices)) for q in event_points(system))


# ---------------------------------------------------------------- whole frames

def heading(p: Point, direction: str, vertices: Sequence[Point]) -> Point:
    """The vertex a robot at p reaches first moving in ``direction`` along the boundary."""
    n = len(vertices)
    e = edge_of(p, vertices)
    if direction == CW:
        nxt = vertices[(e + 1) % n]
        return nxt if nxt != p else vertices[(e + 2) % n]
    return vertices[e] if vertices[e] != p else vertices[e - 1]


def picture(
    system: RobotSystem,
    robots: Sequence[Point] | None = None,
    names: Sequence[str] | None = None,
    title: str | None = None,
    motion: Motion | None = None,
    event_ticks: tuple[Tick, ...] | None = None,
) -> Picture:
    """The frame for ``robots`` (default: the system's own) in the system's polygon."""
    vertices = system.vertices
    robots = tuple(system.robots if robots is None else robots)
    names = tuple(system.names if names is None else names)
    if len(names) != len(robots):
        raise InputError(f"{system.source}: {len(robots)} robots but {len(names)} names")
    reflex = reflex_vertices(vertices)
    marks = tuple(RobotMark(name, r, edge_of(r, vertices)) for name, r in zip(names, robots))
    segs = tuple(
        WindowSegment(i, w.pivot, vertices[w.pivot], w.end)
        for i, r in enumerate(robots)
        for w in windows(r, vertices, reflex)
    )
    vis = tuple(visibility_polygon(r, vertices, reflex) for r in robots)
    edges = see_graph(robots, vertices)
    covering = exact_covering(vertices, robots)
    uncovered = () if covering else uncovered_regions(vertices, vis)
    labels = configuration_labels(names, edges, covering)
    if title is None:
        title = "  ".join(name if value else f"!{name}" for name, value in labels)
    return Picture(
        polygon=tuple(vertices),
        reflex=reflex,
        ticks=ticks(system) if event_ticks is None else event_ticks,
        robots=marks,
        windows=segs,
        visibility=vis,
        see_edges=edges,
        uncovered=uncovered,
        labels=labels,
        title=title,
        motion=motion,
    )


def same_polygon(raw: object, system: RobotSystem) -> bool:
    """Whether a stored polygon (list of [x, y], any orientation) is the system's polygon."""
    try:
        points = [Point(parse_number(x), parse_number(y)) for x, y in raw]  # type: ignore[misc, union-attr]
    except (TypeError, ValueError):
        return False
    if len(points) < 3:
        return False
    if signed_area2(points) > 0:
        points = [points[0], *reversed(points[1:])]
    return tuple(points) == tuple(system.vertices)


def witness_points(raw: Sequence[Sequence[str]], where: str) -> tuple[Point, ...]:
    """Exact points of stored [x, y] number strings; InputError naming ``where`` when malformed."""
    try:
        return tuple(Point(parse_number(x), parse_number(y)) for x, y in raw)
    except (TypeError, ValueError) as err:
        raise InputError(f"{where}: bad robot coordinates {json.dumps(raw)}") from err


def state_picture(system: RobotSystem, lts, state: int, lts_source: str = "LTS") -> Picture:
    """The witness configuration of ``state`` of ``lts`` (an ``LTS``), drawn in its system."""
    if not same_polygon(lts.polygon, system):
        raise InputError(f"{lts_source} was made for another system (its polygon differs from {system.source}'s); rebuild it with 'lts2smv build {system.source}'")
    if not 0 <= state < lts.num_states:
        raise InputError(f"{lts_source}: unknown state {state}; states are 0..{lts.num_states - 1}")
    robots = witness_points(lts.witnesses[state], f"{lts_source}: state {state}")
    check_on_boundary(robots, system, f"{lts_source}: state {state}")
    base = picture(system, robots, lts.names, event_ticks=ticks(system))
    dead = "  deadlock" if "deadlock" in lts.state_labels(state) else ""
    title = f"state {state}" + (" (initial)" if state == lts.initial else "") + "\n" + base.title + dead
    return retitled(base, title)


def retitled(p: Picture, title: str) -> Picture:
    """The same picture under another title."""
    return Picture(p.polygon, p.reflex, p.ticks, p.robots, p.windows, p.visibility, p.see_edges, p.uncovered, p.labels, title, p.motion)


def check_on_boundary(robots: Sequence[Point], system: RobotSystem, where: str) -> None:
    n = system.n
    for i, r in enumerate(robots):
        if not any(on_segment(r, *system.edge(e)) for e in range(n)):
            raise InputError(f"{where}: robot {i + 1} at {fmt_point(r)} is not on the boundary of {system.source}'s polygon")


def grid_shape(count: int, max_columns: int = 4) -> tuple[int, int]:
    """(rows, columns) of a filmstrip with ``count`` frames."""
    columns = max(1, min(max_columns, count))
    return math.ceil(count / columns), columns
