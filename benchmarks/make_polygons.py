"""Polygons for Table 1: four art-gallery shapes whose one-robot state counts are 133, 23, 135, 84.

The paper's Fig. 1 was not published with coordinates, so each polygon is found by a
deterministic search over one parametrised family of typical art-gallery test shapes. The
candidates of a family are tried in a fixed order and the first whose event set I (the
one-robot states, ``len(compute_events(system).events)``) has exactly the target size wins:

(a) 133 -- a star with 9 spikes (18 vertices, 9 reflex): spike tips at radius R_i and the
    inner (reflex) corners at radius r, at angles i*20 degrees, rounded to integers. The
    candidates vary the spike radii (all equal, then alternating 10/11/12) and r in {4, 5}.
(b) 23 -- a room with two corridors (12 vertices, 4 reflex): a w x h room, a corridor of
    width 1 and length L1 leaving the right wall at height o1, and one of length L2 leaving
    the top wall at x = o2. The candidates run over small integer w, h, L1, L2, o1, o2.
(c) 135 -- a comb with 6 teeth of varying depth (24 vertices, 10 reflex): a spine of
    height 1, teeth of width 1 separated by gaps of width 1, tooth i rising d_i above the
    spine. The candidates are depth patterns: constant, alternating, ramps, repeated ramps.
(d) 84 -- three rooms joined by corridors (20 vertices, 8 reflex): rooms of widths w_i and
    height h in a row, joined by corridors of width 1 and length 2 at height 1. The
    candidates vary the room widths and the height.

Every coordinate is a small integer; no collinear vertices or perturbations were needed.
Each file also places two robots at generic boundary points: the midpoints of the first
interval of I and of the interval halfway round (a robot must not stand on an event point).

    python benchmarks/make_polygons.py            # search, write benchmarks/polygons/fig1*.json
    python benchmarks/make_polygons.py --check    # only verify the written files
    python benchmarks/make_polygons.py --only b   # one polygon

Each evaluation of a candidate computes the exact events (a few seconds for 20-30
vertices); the whole search evaluates a few dozen candidates.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from fractions import Fraction
from itertools import product
from pathlib import Path
from typing import Callable, Iterator

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from lts2smv.errors import InputError  # noqa: E402
from lts2smv.abstraction.events import Events, compute_events  # noqa: E402
from lts2smv.geometry.exact import format_number  # noqa: E402
from lts2smv.system import RobotSystem, parse_system  # noqa: E402
from lts2smv.geometry.windows import reflex_vertices  # noqa: E402

OUT = HERE / "polygons"
Poly = list[tuple[int, int]]


# -- families ------------------------------------------------------------------------------------
def comb(depths: list[int], width: int = 1, gap: int = 1, spine: int = 1) -> Poly:
    """A comb: bottom edge, then the teeth from right to left; tooth i rises depths[i] above the spine."""
    upper: Poly = []
    x = 0
    for i, d in enumerate(depths):
        if i:
            upper += [(x, spine), (x + gap, spine)]
            x += gap
        upper += [(x, spine + d), (x + width, spine + d)]
        x += width
    return [(0, 0), (x, 0), *reversed(upper)]


def star(radii: list[int], inner: int) -> Poly:
    """A star with len(radii) spikes: tip i at radius radii[i], reflex corners at radius ``inner``."""
    m = len(radii)
    pts: Poly = []
    for i in range(2 * m):
        a = math.pi * i / m
        rad = radii[i // 2] if i % 2 == 0 else inner
        pts.append((round(rad * math.cos(a)), round(rad * math.sin(a))))
    return pts


def room_two_corridors(w: int, h: int, l1: int, o1: int, l2: int, o2: int) -> Poly:
    """Room [0,w]x[0,h]; a corridor (width 1, length l1) out of the right wall at height o1, one
    (length l2) out of the top wall at x = o2."""
    return [(0, 0), (w, 0), (w, o1), (w + l1, o1), (w + l1, o1 + 1), (w, o1 + 1),
            (w, h), (o2 + 1, h), (o2 + 1, h + l2), (o2, h + l2), (o2, h), (0, h)]


def rooms(widths: list[int], height: int, corridor: int = 2, level: int = 1) -> Poly:
    """Rooms of the given widths and one height in a row, joined by width-1 corridors at ``level``."""
    bottom: Poly = []
    top: Poly = []
    x = 0
    for i, w in enumerate(widths):
        if i:
            bottom += [(x, level), (x + corridor, level)]
            top += [(x, level + 1), (x + corridor, level + 1)]
            x += corridor
        bottom += [(x, 0), (x + w, 0)]
        top += [(x, height), (x + w, height)]
        x += w
    return bottom + list(reversed(top))


# -- candidate orders ------------------------------------------------------------------------------
def candidates_a() -> Iterator[tuple[str, Poly]]:
    for radii, inner in [([10] * 9, 4), ([11] * 9, 4), ([10] * 9, 5), ([11] * 9, 5),
                         ([10, 11] * 4 + [10], 4), ([12, 10] * 4 + [12], 4), ([12, 11] * 4 + [12], 4)]:
        yield f"star(radii={radii}, inner={inner})", star(radii, inner)


def candidates_b() -> Iterator[tuple[str, Poly]]:
    for w, h, l1, l2 in product(range(3, 6), range(3, 6), (1, 2), (1, 2)):
        for o1, o2 in product(range(1, h - 1), range(1, w - 1)):
            yield f"room_two_corridors(w={w}, h={h}, l1={l1}, o1={o1}, l2={l2}, o2={o2})", room_two_corridors(w, h, l1, o1, l2, o2)


def candidates_c() -> Iterator[tuple[str, Poly]]:
    for depths in [[2] * 6, [1, 2] * 3, [2, 3] * 3, [1, 2, 3, 3, 2, 1], [3, 2, 1, 1, 2, 3], [1, 2, 3] * 2, [1, 2, 3, 4, 5, 6]]:
        yield f"comb(depths={depths})", comb(depths)


def candidates_d() -> Iterator[tuple[str, Poly]]:
    for widths in ([4, 4, 4], [3, 4, 5], [3, 5, 5]):
        for height in (4, 5, 6):
            yield f"rooms(widths={widths}, height={height})", rooms(widths, height)


TARGETS: dict[str, tuple[int, Callable[[], Iterator[tuple[str, Poly]]]]] = {
    "a": (133, candidates_a),
    "b": (23, candidates_b),
    "c": (135, candidates_c),
    "d": (84, candidates_d),
}


# -- search and output ---------------------------------------------------------------------------
def clockwise(poly: Poly) -> Poly:
    """The same polygon listed clockwise from the same first vertex (the project's convention)."""
    area2 = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]))
    return poly if area2 < 0 else [poly[0], *reversed(poly[1:])]


def system_of(poly: Poly, source: str = "<candidate>") -> RobotSystem:
    return parse_system({"polygon": [list(p) for p in poly]}, source, require_robots=False)


def event_count(poly: Poly) -> tuple[int, Events, RobotSystem] | None:
    try:
        system = system_of(poly)
    except InputError:
        return None
    ev = compute_events(system)
    return len(ev.events), ev, system


def _json_number(x: Fraction) -> int | str:
    """An integer as a JSON integer, anything else as an exact fraction string."""
    return int(x.numerator) if x.denominator == 1 else format_number(x)


def robot_points(ev: Events, count: int = 2) -> list[list[str]]:
    """Midpoints of intervals 0, m/count, ...: generic points, never event points."""
    m = len(ev.intervals)
    out = []
    for j in range(count):
        iv = ev.intervals[j * m // count]
        p = ev.point_at(iv.edge, (iv.lo + iv.hi) / 2)
        out.append([_json_number(Fraction(p.x)), _json_number(Fraction(p.y))])
    return out


def document(poly: Poly, ev: Events) -> dict:
    return {"polygon": [[x, y] for x, y in poly], "robots": robot_points(ev)}


def search(name: str, log=print) -> tuple[str, Poly, Events, RobotSystem]:
    target, candidates = TARGETS[name]
    tried = 0
    for desc, poly in candidates():
        poly = clockwise(poly)
        start = time.perf_counter()
        got = event_count(poly)
        tried += 1
        if got is None:
            log(f"({name}) {desc}: not a simple polygon, skipped")
            continue
        size, ev, system = got
        log(f"({name}) {desc}: n={len(poly)} reflex={len(ev.reflex)} |I|={size} ({time.perf_counter() - start:.1f} s)")
        if size == target:
            log(f"({name}) hit {target} after {tried} candidates")
            return desc, poly, ev, system
    raise SystemExit(f"({name}): no candidate has |I| = {target}; widen the candidate list in {Path(__file__).name}")


def check(name: str) -> str:
    path = OUT / f"fig1{name}.json"
    data = json.loads(path.read_text())
    system = parse_system(data, str(path), require_robots=True)
    ev = compute_events(system)
    target = TARGETS[name][0]
    for r in system.robots:
        from lts2smv.geometry.boundary import locate

        if ev.interval_of(locate(r, system.vertices)) is None:
            raise SystemExit(f"{path}: robot {r} stands on an event point")
    status = "ok" if len(ev.events) == target else f"MISMATCH (want {target})"
    return f"{path.relative_to(ROOT)}: n={system.n} reflex={len(reflex_vertices(system.vertices))} |I|={len(ev.events)} {status}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Search the four Table 1 polygons and write them.")
    ap.add_argument("--check", action="store_true", help="only verify the written files")
    ap.add_argument("--only", default="abcd", help="which polygons, e.g. 'bd'")
    args = ap.parse_args(argv)
    names = [n for n in "abcd" if n in args.only]
    if args.check:
        lines = [check(n) for n in names]
        print("\n".join(lines))
        return 0 if all(line.endswith(" ok") for line in lines) else 1
    OUT.mkdir(parents=True, exist_ok=True)
    for n in names:
        desc, poly, ev, _ = search(n)
        path = OUT / f"fig1{n}.json"
        path.write_text(json.dumps(document(poly, ev), indent=None) + "\n")
        print(f"wrote {path.relative_to(ROOT)}: {desc}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
