"""Reading and validating a robot system file: polygon, robots on its boundary, names."""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from lts2smv.errors import InputError
from lts2smv.geometry.exact import format_number, parse_number
from lts2smv.geometry.simple import meeting_edges
from lts2smv.geometry.predicates import Point, dot, on_segment, orient, segment_parameter, signed_area2
from lts2smv.jsonio import read_json
from lts2smv.naming import derived_names

NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
KEYS = ("polygon", "robots", "names")
MAX_POLYGON = 5000  # vertices; see lts2smv.abstraction.limits for the event computation's limit
# The most robots the exact enumeration (build, count, replay) handles; one source for every check.
MAX_ROBOTS = 4


@dataclass(frozen=True, slots=True)
class RobotSystem:
    """A simple polygon in clockwise order (p1 = first vertex listed), robots on its boundary."""

    vertices: tuple[Point, ...]
    robots: tuple[Point, ...]
    names: tuple[str, ...]
    source: str = "<system>"

    @property
    def n(self) -> int:
        return len(self.vertices)

    def edge(self, e: int) -> tuple[Point, Point]:
        return self.vertices[e], self.vertices[(e + 1) % self.n]

def default_names(k: int) -> tuple[str, ...]:
    return tuple(f"r{i + 1}" for i in range(k))


def fmt_point(p: Point) -> str:
    return f"({format_number(p.x)}, {format_number(p.y)})"


def _point(raw: object, where: str, source: str) -> Point:
    if not isinstance(raw, (list, tuple)) or len(raw) != 2:
        raise InputError(f"{source}: {where} must be a pair [x, y]; got {json.dumps(raw)}")
    try:
        return Point(parse_number(raw[0]), parse_number(raw[1]))
    except ValueError as err:
        raise InputError(f"{source}: {where} has a bad coordinate {json.dumps(raw)}: {err}") from err


def _check_simple(vertices: list[Point], source: str) -> None:
    n = len(vertices)
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        if a == b:
            raise InputError(f"{source}: polygon[{i}] and polygon[{(i + 1) % n}] are the same point {fmt_point(a)}; remove the repeated vertex")
    seen: dict[Point, int] = {}
    for i, v in enumerate(vertices):
        if v in seen:
            raise InputError(f"{source}: polygon[{seen[v]}] and polygon[{i}] are the same point {fmt_point(v)}; the boundary touches itself there")
        seen[v] = i
    for i in range(n):
        # adjacent edges may only share their common vertex
        prev, shared, nxt = vertices[i - 1], vertices[i], vertices[(i + 1) % n]
        if orient(prev, shared, nxt) == 0 and dot(prev - shared, nxt - shared) > 0:
            e, f = sorted(((i - 1) % n, i))
            raise InputError(f"{source}: edges {e} and {f} fold back onto each other at {fmt_point(shared)}; remove the spike")
    crossing = min(meeting_edges(vertices), default=None)
    if crossing is not None:
        i, j = crossing
        a, b, c, d = vertices[i], vertices[(i + 1) % n], vertices[j], vertices[(j + 1) % n]
        raise InputError(
            f"{source}: the boundary is not simple: edge polygon[{i}]-polygon[{(i + 1) % n}] meets edge "
            f"polygon[{j}]-polygon[{(j + 1) % n}] near {fmt_point(_meeting_point(a, b, c, d))}; fix the vertex order or coordinates"
        )


def _meeting_point(a: Point, b: Point, c: Point, d: Point) -> Point:
    for p, (s, t) in ((c, (a, b)), (d, (a, b)), (a, (c, d)), (b, (c, d))):
        if on_segment(p, s, t):
            return p
    r, s = b - a, d - c
    den = r.x * s.y - r.y * s.x
    u = ((c.x - a.x) * s.y - (c.y - a.y) * s.x) / den
    return Point(a.x + r.x * u, a.y + r.y * u)


def nearest_boundary_point(p: Point, vertices: tuple[Point, ...]) -> Point:
    best, best_d = vertices[0], None
    n = len(vertices)
    for i in range(n):
        a, b = vertices[i], vertices[(i + 1) % n]
        t = min(Fraction(1), max(Fraction(0), segment_parameter(p, a, b)))
        q = Point(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)
        d = dot(q - p, q - p)
        if best_d is None or d < best_d:
            best, best_d = q, d
    return best


def parse_system(data: object, source: str = "<system>", require_robots: bool = True) -> RobotSystem:
    """Validate a decoded system document; every problem is one InputError line."""
    if not isinstance(data, dict):
        raise InputError(f"{source}: the file must hold a JSON object with keys {', '.join(KEYS)}")
    for key in data:
        if key not in KEYS:
            raise InputError(f"{source}: unknown key {key!r}; allowed keys are {', '.join(KEYS)}")
    raw_poly = data.get("polygon")
    if not isinstance(raw_poly, list):
        raise InputError(f"{source}: missing \"polygon\": give a list of at least 3 vertices [x, y]")
    if len(raw_poly) < 3:
        raise InputError(f"{source}: polygon has {len(raw_poly)} vertices; a polygon needs at least 3")
    if len(raw_poly) > MAX_POLYGON:
        raise InputError(f"{source}: polygon has {len(raw_poly)} vertices; lts2smv handles at most {MAX_POLYGON}; simplify the polygon")
    given = [_point(v, f"polygon[{i}]", source) for i, v in enumerate(raw_poly)]
    _check_simple(given, source)
    area2 = signed_area2(given)
    if area2 == 0:
        raise InputError(f"{source}: polygon has zero area; give a simple polygon")
    vertices = tuple(given) if area2 < 0 else (given[0], *reversed(given[1:]))
    raw_robots = data.get("robots", [])
    if not isinstance(raw_robots, list) or (require_robots and not raw_robots):
        raise InputError(f"{source}: \"robots\" must be a non-empty list of boundary points [x, y]")
    robots = tuple(_point(r, f"robots[{i}]", source) for i, r in enumerate(raw_robots))
    n = len(vertices)
    for i, r in enumerate(robots):
        if not any(on_segment(r, vertices[e], vertices[(e + 1) % n]) for e in range(n)):
            q = nearest_boundary_point(r, vertices)
            raise InputError(f"{source}: robots[{i}] {fmt_point(r)} is not on the boundary of the polygon; nearest boundary point is {fmt_point(q)}")
        for j in range(i):
            if robots[j] == r:
                raise InputError(f"{source}: robots[{j}] and robots[{i}] stand at the same point {fmt_point(r)}; move one of them")
    names = data.get("names")
    if names is None:
        names = list(default_names(len(robots)))
    if not isinstance(names, list) or len(names) != len(robots):
        raise InputError(f"{source}: \"names\" must list one name per robot ({len(robots)} robots)")
    check_names(names, source)
    return RobotSystem(vertices, robots, tuple(names), source)


def check_names(names: list, source: str) -> None:
    """Robot names: identifiers (fullmatch), unique, not reserved, no clash of derived names."""
    for i, name in enumerate(names):
        if not isinstance(name, str) or not NAME.fullmatch(name):
            raise InputError(f"{source}: names[{i}] {json.dumps(name)} is not an identifier; use letters, digits and _ starting with a letter")
        if name in ("idle", "move", "state") or name in names[:i]:
            raise InputError(f"{source}: names[{i}] {name!r} is {'used twice' if name in names[:i] else 'reserved'}; choose another name")
    _check_derived_names(tuple(names), source)


def _check_derived_names(names: tuple[str, ...], source: str) -> None:
    seen: dict[str, int] = {}
    for ident in derived_names(names):
        seen[ident] = seen.get(ident, 0) + 1
    clash = sorted(i for i, c in seen.items() if c > 1)
    if clash:
        raise InputError(f"{source}: the robot names {', '.join(names)} give the identifier {clash[0]!r} twice (actions r_cw/r_ccw, propositions see_r_s, edge_r, interval_r); rename a robot")


def load_system(path: Path | str, require_robots: bool = True) -> RobotSystem:
    return parse_system(read_json(path), str(path), require_robots)
