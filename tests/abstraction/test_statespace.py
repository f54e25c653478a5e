"""States, transitions, labels and policies, against hand computation and independent oracles.

Hand computations used below
----------------------------
L-shape (clockwise p1=(0,0) p2=(0,2) p3=(3,2) p4=(3,4) p5=(6,4) p6=(6,0); p3 reflex).
Windows through p3: p1 -> p5 and p5 -> p1 (the line y = 2x/3), p2 -> (6,2) (along y = 2),
p4 -> (3,0) (along x = 3); p6 is not tangent, p3 is the pivot. (6,2) and (3,0) look at p3
along an edge, so there are no projections of projections: |I| = 6 + 2 = 8, with intervals
  I0 = p1p2, I1 = p2p3, I2 = p3p4, I3 = p4p5, I4 = (6,4)-(6,2), I5 = (6,2)-p6,
  I6 = p6-(3,0), I7 = (3,0)-p1.
A robot's own moving projection: (0,y) in I0 -> (6,4-y) in I4; (6,y) in I4 -> (0,4-y) in I0;
(x,4) in I3 -> (6-x,0) in I7; (x,0) in I7 -> (6-x,4) in I3 (tangent, visible, ray enters P).
On I1, I2 the projection is the fixed point (structural); on I5, I6 the line is not tangent.
So I0 and I4 form one block: with c = y on I0 and c = 4 - y on I4, all the block's points are
ordered by c, every order of the robots' c values occurs, and nothing else interacts; same
for I3 and I7. Counting orders per block: exponential generating function
1/((1-2x)^2 (1-x)^4), so count(k) = k! [x^k] = 8, 76, 840 for k = 1, 2, 3. A clockwise move
always increases c, so its first event is the next c of the block or the block's end: exactly
one successor per (state, robot, direction), 2k * count(k) transitions.

One-spike polygon (clockwise (0,0) (0,4) (2,4) (3,1) (4,4) (6,4) (6,0); tip (3,1) reflex).
Vertex projections through (3,1): (0,0)->(6,2), (0,4)->(4,0), (2,4)->(10/3,0), (4,4)->(8/3,0),
(6,4)->(2,0), (6,0)->(0,2). Their projections: (6,2)->(0,0), (0,2)->(6,0), (4,0)->(0,4),
(2,0)->(6,4) are vertices; (10/3,0) and (8/3,0) look along an edge. |I| = 7 + 6 = 13.
"""
from __future__ import annotations

import itertools
import json
import math
import random
from collections import Counter, deque
from fractions import Fraction as F
from math import prod

import numpy as np
import pytest
from shapely.geometry import Polygon as SPolygon
from shapely.ops import unary_union
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts, initial_configuration
from lts2smv.cli import app
from lts2smv.abstraction.count import count_states
from lts2smv.errors import InputError, NotGenericError
from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.labels import configuration_labels
from lts2smv.geometry.predicates import Point, sees
from lts2smv.lts import read_lts
from lts2smv.lts_writers import write_json
from lts2smv.abstraction.statespace import Walker
from lts2smv.system import parse_system
from repo_paths import ROOT as REPO_ROOT

REPO = REPO_ROOT
runner = CliRunner()

LPOLY = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]
SPIKE = [[0, 0], [6, 0], [6, 4], [4, 4], [3, 1], [2, 4], [0, 4]]
COMB = [[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
STAR = [[0, 10], [-2, 3], [-10, 3], [-4, -1], [-6, -8], [0, -4], [6, -8], [4, -1], [10, 3], [2, 3]]
LEMMA1 = json.loads((REPO / "examples/lemma1_counterexample.json").read_text())["polygon"]


def random_polygon(seed: int) -> list[list[int]]:
    """A small simple grid polygon (points sorted by angle round the origin), validated twice."""
    rng = random.Random(seed)
    while True:
        pts = set()
        n = rng.randint(5, 7)
        while len(pts) < n:
            pts.add((rng.randint(-6, 6), rng.randint(-6, 6)))
        pts.discard((0, 0))
        order = sorted(pts, key=lambda p: (math.atan2(p[1], p[0]), p[0] ** 2 + p[1] ** 2))
        if len(order) < 3 or not SPolygon(order).is_valid or SPolygon(order).area == 0:
            continue
        try:
            parse_system({"polygon": [list(p) for p in order]}, require_robots=False)
        except InputError:
            continue
        return [list(p) for p in order]


RANDOM = [random_polygon(s) for s in range(5)]
NONCONVEX = {"lshape": LPOLY, "spike": SPIKE, "comb": COMB, "star": STAR, **{f"random{i}": p for i, p in enumerate(RANDOM)}}
SMALL = ["lshape", "spike", "random0", "random1", "random3"]  # cheap enough for k = 3


def events_of(poly):
    return compute_events(parse_system({"polygon": poly}, require_robots=False))


def convex(n: int) -> list[list[int]]:
    """n points on the parabola y = x^2, counterclockwise: a convex n-gon."""
    return [[x, x * x] for x in range(n)]


def generic_robots(poly, k: int, seed: int = 0) -> list[list[str]]:
    """k robots at generic positions, found by trying random rational points of random intervals."""
    ev = events_of(poly)
    rng = random.Random(seed)
    while True:
        robots = []
        for _ in range(k):
            iv = ev.intervals[rng.randrange(len(ev.intervals))]
            t = fr(iv.lo) + (fr(iv.hi) - fr(iv.lo)) * F(rng.randint(1, 996), 997)
            p = at(ev, iv.edge, t)
            robots.append([str(p.x), str(p.y)])
        if len({tuple(r) for r in robots}) < k:
            continue
        try:
            initial_configuration(parse_system({"polygon": poly, "robots": robots}), ev)
        except NotGenericError:
            continue
        return robots


def system(poly, robots, names=None):
    doc = {"polygon": poly, "robots": robots}
    if names:
        doc["names"] = list(names)
    return parse_system(doc)


def successors(lts) -> dict[tuple[int, int], set[int]]:
    out: dict[tuple[int, int], set[int]] = {}
    for s, a, d in lts.transitions.tolist():
        out.setdefault((s, a), set()).add(d)
    return out


def key_triples(space) -> set:
    return {(space.keys[s], a, space.keys[d]) for s, a, d in space.transitions().tolist()}


# --- L-shape by hand --------------------------------------------------------------------------
def P(x, y) -> Point:
    return Point(F(x), F(y))


def fr(x) -> F:
    """An exact rational as a Fraction (the engine may use another exact rational type)."""
    assert not isinstance(x, float)
    return F(int(x.numerator), int(x.denominator))


def at(ev, edge, t) -> Point:
    p = ev.point_at(edge, fr(t))
    return Point(fr(p.x), fr(p.y))


def test_lshape_fixed_points_and_events():
    ev = events_of(LPOLY)
    assert {(Point(fr(f.point.x), fr(f.point.y)), f.token) for f in ev.fixed} == {
        (P(0, 0), "p1=p5>p3"), (P(0, 2), "p2"), (P(3, 2), "p3"), (P(3, 4), "p4"),
        (P(6, 4), "p5=p1>p3"), (P(6, 2), "p2>p3"), (P(6, 0), "p6"), (P(3, 0), "p4>p3"),
    }
    assert len(ev.events) == 8
    pts = [at(ev, e, t) for e, t in ev.events]
    assert pts == [P(0, 0), P(0, 2), P(3, 2), P(3, 4), P(6, 4), P(6, 2), P(6, 0), P(3, 0)]
    assert ev.reflex == (2,)


@pytest.mark.parametrize("t", [F(1, 7), F(1, 2), F(5, 6)])
def test_lshape_moving_projections_by_hand(t):
    ev = events_of(LPOLY)

    def projections(i):
        iv = ev.intervals[i]
        u = fr(iv.lo) + (fr(iv.hi) - fr(iv.lo)) * t
        r = at(ev, iv.edge, u)
        return r, [at(ev, mv.edge, mv.map(u)) for mv in ev.movers[i] if mv.pivot >= 0]

    r, pr = projections(0)
    assert pr == [P(6, 4 - r.y)]
    r, pr = projections(4)
    assert pr == [P(0, 4 - r.y)]
    r, pr = projections(3)
    assert pr == [P(6 - r.x, 0)]
    r, pr = projections(7)
    assert pr == [P(6 - r.x, 4)]
    for i in (1, 2, 5, 6):
        assert projections(i)[1] == []


def test_spike_events_by_hand():
    ev = events_of(SPIKE)
    assert ev.reflex == (3,)
    assert len(ev.events) == 13
    proj = {Point(fr(f.point.x), fr(f.point.y)) for f in ev.fixed if ">" in f.token}
    assert proj == {P(6, 2), P(4, 0), P(F(10, 3), 0), P(F(8, 3), 0), P(2, 0), P(0, 2)}


@pytest.mark.parametrize("k, expected", [(1, 8), (2, 76), (3, 840)])
def test_lshape_counts_by_hand(k, expected):
    ev = events_of(LPOLY)
    space = Walker(ev, k).run()
    assert len(space.keys) == expected
    assert count_states(ev, k) == expected
    rows = space.transitions()
    assert len(rows) == 2 * k * expected  # exactly one successor per (state, robot, direction)
    assert Counter(map(tuple, rows[:, :2].tolist())) == Counter({(s, a): 1 for s in range(expected) for a in range(2 * k)})


def test_lshape_one_robot_cycle():
    # one robot: the states are the 8 intervals; cw goes to the next one, ccw to the previous
    ev = events_of(LPOLY)
    space = Walker(ev, 1).run()
    got = {(space.keys[s][0], a, space.keys[d][0]) for s, a, d in space.transitions().tolist()}
    assert got == {(i, 0, (i + 1) % 8) for i in range(8)} | {(i, 1, (i - 1) % 8) for i in range(8)}


def test_lshape_lts_from_example():
    lts = build_lts(parse_system(json.loads((REPO / "examples/lshape.json").read_text())))
    assert lts.num_states == 76 and len(lts.transitions) == 304
    assert lts.sequences[0] == tuple("p1=p5>p3 r2>p3 p2 p3 p4 r1>p3 p5=p1>p3 r2 p2>p3 p6 p4>p3 r1".split())


# --- convex polygons by hand ----------------------------------------------------------------
def convex_cw_successor(seq: tuple[str, ...], r: str, cw: bool) -> tuple[str, ...]:
    """Convex polygon: a robot swaps with its neighbour; past p1 it wraps round (p1 stays first)."""
    s = list(seq)
    i = s.index(r)
    if cw:
        if i + 1 < len(s):
            s[i], s[i + 1] = s[i + 1], s[i]
        else:
            s.pop(i)
            s.insert(1, r)
    else:
        if i > 1:
            s[i], s[i - 1] = s[i - 1], s[i]
        else:
            s.pop(i)
            s.append(r)
    return tuple(s)


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_convex_polygon(n, k):
    poly = convex(n)
    ev = events_of(poly)
    expected = prod(range(n, n + k))
    assert len(ev.events) == n and ev.reflex == ()
    assert len(Walker(ev, k).run().keys) == expected
    assert count_states(ev, k) == expected
    # robots on the edge p1 -> p2: generic, since the only events are the vertices
    vs = parse_system({"polygon": poly}, require_robots=False).vertices
    a, b = vs[0], vs[1]
    robots = [[str(a.x + (b.x - a.x) * F(i + 1, k + 1)), str(a.y + (b.y - a.y) * F(i + 1, k + 1))] for i in range(k)]
    lts = build_lts(system(poly, robots))
    assert lts.num_states == expected
    assert lts.holds("connectivity").all() and lts.holds("covering").all()
    for i, j in itertools.combinations(range(k), 2):
        assert lts.holds(f"see_r{i + 1}_r{j + 1}").all()
    assert not lts.holds("deadlock").any()
    succ = successors(lts)
    assert len(lts.transitions) == 2 * k * expected
    index = {seq: s for s, seq in enumerate(lts.sequences)}
    for s in range(expected):
        for a, act in enumerate(lts.actions):
            assert len(succ[(s, a)]) == 1
            r, d = act.rsplit("_", 1)
            (dst,) = succ[(s, a)]
            assert lts.sequences[dst] == convex_cw_successor(lts.sequences[s], r, d == "cw"), (lts.sequences[s], act)
    assert len(index) == expected


# --- invariants on non-convex polygons -------------------------------------------------------
@pytest.mark.parametrize("name", list(NONCONVEX))
def test_count_products(name):
    ev = events_of(NONCONVEX[name])
    c1, c2 = count_states(ev, 1), count_states(ev, 2)
    assert c1 == len(ev.events)
    assert c2 >= c1 * c1
    assert c2 == len(Walker(ev, 2).run().keys)
    if name in SMALL:
        c3 = count_states(ev, 3)
        assert c3 >= c1 ** 3
        assert c3 == len(Walker(ev, 3).run().keys)


def _variants(poly):
    rev = [poly[0], *reversed(poly[1:])]
    rot = poly[2:] + poly[:2]
    mirror = [[-x, y] for x, y in poly]
    scaled = [[str(F(x, 3) + F(1, 7)), str(F(y, 3) - 5)] for x, y in poly]
    swapped = [[y, x] for x, y in poly]
    return {"reversed": rev, "rotated": rot, "mirrored": mirror, "scaled": scaled, "transposed": swapped}


@pytest.mark.parametrize("name", ["lshape", "spike", "comb", "star", "random0", "random2", "random4"])
def test_counts_do_not_depend_on_listing_or_placement(name):
    poly = NONCONVEX[name]
    ev = events_of(poly)
    base = [len(ev.events), count_states(ev, 2)]
    base_tr = len(Walker(ev, 2).run().transitions())
    for label, var in _variants(poly).items():
        ev2 = events_of(var)
        got = [len(ev2.events), count_states(ev2, 2)]
        assert got == base, label
        assert len(Walker(ev2, 2).run().transitions()) == base_tr, label
    if name in SMALL:
        c3 = count_states(ev, 3)
        for label, var in _variants(poly).items():
            assert count_states(events_of(var), 3) == c3, label


@pytest.mark.parametrize("name", list(NONCONVEX))
def test_free_moves_exist_and_are_reversible(name):
    for k in (2, 3) if name in SMALL else (2,):
        space = Walker(events_of(NONCONVEX[name]), k).run()
        rows = space.transitions()
        n = len(space.keys)
        have = set(map(tuple, rows[:, :2].tolist()))
        assert have == {(s, a) for s in range(n) for a in range(2 * k)}  # >= 1 successor each
        assert not (rows[:, 0] == rows[:, 2]).any()  # a move always changes the state
        cw = {(s, a // 2, d) for s, a, d in rows.tolist() if a % 2 == 0}
        ccw = {(d, a // 2, s) for s, a, d in rows.tolist() if a % 2 == 1}
        assert cw == ccw  # moving back undoes the move


@pytest.mark.parametrize("name", list(NONCONVEX) + ["lemma1"])
def test_walking_any_robot_finds_the_same_states(name):
    poly = LEMMA1 if name == "lemma1" else NONCONVEX[name]
    ev = events_of(poly)
    for k in (2, 3) if name in SMALL else (2,):
        sets = [set(Walker(ev, k).run(movers=[m]).keys) for m in range(k)]
        assert all(s == sets[0] for s in sets)
        # the default run derives the other robots' moves from robot 0's: same as walking each
        direct = Walker(ev, k).run(movers=list(range(k)))
        derived = Walker(ev, k).run()
        assert set(derived.keys) == sets[0] == set(direct.keys)
        assert key_triples(derived) == key_triples(direct)


def test_lemma1_has_several_exits_somewhere():
    # the point: one witness per state is not enough. Whatever the engine does, each
    # (state, robot, direction) has at least one exit and the cw/ccw relations mirror each other.
    space = Walker(events_of(LEMMA1), 2).run()
    rows = space.transitions()
    per = Counter(map(tuple, rows[:, :2].tolist()))
    assert set(per) == {(s, a) for s in range(len(space.keys)) for a in range(4)}
    assert max(per.values()) >= 2


def _rename(seq, mapping):
    out = []
    for tok in seq:
        head, sep, tail = tok.partition(">")
        out.append(mapping.get(head, head) + sep + tail)
    return tuple(out)


@pytest.mark.parametrize("name, k", [("lshape", 2), ("lshape", 3), ("spike", 3), ("comb", 2), ("star", 2), ("random3", 2)])
def test_permuting_robots_gives_an_isomorphic_lts(name, k):
    poly = NONCONVEX[name]
    robots = generic_robots(poly, k, seed=k)
    names = [f"r{i + 1}" for i in range(k)]
    a = build_lts(system(poly, robots, names))
    perm = list(range(k))[::-1] if k == 2 else [1, 2, 0]
    b = build_lts(system(poly, [robots[p] for p in perm], names))
    assert a.num_states == b.num_states and len(a.transitions) == len(b.transitions)
    # robot names[i] of b stands where names[perm[i]] stood in a
    mapping = {names[i]: names[perm[i]] for i in range(k)}
    seq_b = [_rename(s, mapping) for s in b.sequences]
    assert set(seq_b) == set(a.sequences)
    idx_a = {s: i for i, s in enumerate(a.sequences)}
    to_a = [idx_a[s] for s in seq_b]

    def rename_action(act):
        r, d = act.rsplit("_", 1)
        return f"{mapping[r]}_{d}"

    tb = {(to_a[s], rename_action(b.actions[x]), to_a[d]) for s, x, d in b.transitions.tolist()}
    ta = {(s, a.actions[x], d) for s, x, d in a.transitions.tolist()}
    assert tb == ta
    # labels follow the renaming: see_ri_rj of b is see of the mapped pair in a
    for p, prop in enumerate(b.propositions):
        if prop.startswith("see_"):
            _, i, j = prop.split("_")
            x, y = sorted((mapping[i], mapping[j]), key=names.index)
            target = f"see_{x}_{y}"
        else:
            target = prop
        col_a = a.holds(target)
        for s in range(b.num_states):
            assert bool(b.labels[s, p]) == bool(col_a[to_a[s]]), (prop, b.sequences[s])
    assert Counter(a.holds("covering").tolist()) == Counter(b.holds("covering").tolist())


def test_other_orientation_gives_the_same_lts():
    robots = generic_robots(STAR, 2)
    a = build_lts(system(STAR, robots))
    b = build_lts(system([STAR[0], *reversed(STAR[1:])], robots))
    assert a.sequences == b.sequences
    assert np.array_equal(a.transitions, b.transitions) and np.array_equal(a.labels, b.labels)


# --- labels against independent geometry ----------------------------------------------------
def _witness_points(lts, s):
    return [Point(F(x), F(y)) for x, y in lts.witnesses[s]]


def _shadow_union(poly_pts, r):
    """Points of the plane hidden from r by some edge (open cones behind edges), as shapely."""
    n = len(poly_pts)
    big = 1000.0
    shadows = []
    rx, ry = float(r.x), float(r.y)
    for i in range(n):
        a, b = poly_pts[i], poly_pts[(i + 1) % n]
        if (b.x - a.x) * (r.y - a.y) - (b.y - a.y) * (r.x - a.x) == 0:
            continue  # r on the edge's line: no area hidden behind it
        ax, ay, bx, by = float(a.x), float(a.y), float(b.x), float(b.y)
        far_a = (rx + big * (ax - rx), ry + big * (ay - ry))
        far_b = (rx + big * (bx - rx), ry + big * (by - ry))
        shadows.append(SPolygon([(ax, ay), (bx, by), far_b, far_a]).buffer(0))
    return unary_union(shadows)


def _check_labels(vs, k, sequence, pts, labels_see, connectivity, covering, shape) -> bool | None:
    """Compare one state's labels with exact sees and a shapely covering oracle.

    Returns the covering label when it was checked, None when the uncovered area is too thin
    to decide in floats.
    """
    see = {}
    for i, j in itertools.combinations(range(k), 2):
        see[(i, j)] = sees(pts[i], pts[j], vs)
        assert labels_see[(i, j)] == see[(i, j)], ("see", sequence, i, j)
    parent = list(range(k))  # union-find written here

    def find(x):
        while parent[x] != x:
            x = parent[x]
        return x

    for (i, j), v in see.items():
        if v:
            parent[find(i)] = find(j)
    assert connectivity == (len({find(i) for i in range(k)}) == 1), ("connectivity", sequence)
    # P minus what the robots see = P intersected with every robot's shadows
    hidden = shape
    for p in pts:
        hidden = hidden.intersection(_shadow_union(vs, p))
    frac = hidden.area / shape.area
    if 1e-9 < frac < 1e-5:
        return None
    assert covering == (frac <= 1e-9), ("covering", [(str(p.x), str(p.y)) for p in pts], "uncovered fraction", frac)
    return covering


@pytest.mark.parametrize("name", ["lshape", "spike", "comb", "star", "lemma1", "random0", "random3"])
def test_lts_labels_against_sees_and_shapely(name):
    # two robots, through build_lts: every state's witness configuration
    poly = LEMMA1 if name == "lemma1" else NONCONVEX[name]
    robots = generic_robots(poly, 2, seed=22)
    lts = build_lts(system(poly, robots))
    vs = parse_system({"polygon": poly}, require_robots=False).vertices
    shape = SPolygon([(float(p.x), float(p.y)) for p in vs])
    checked = 0
    ids = range(lts.num_states) if lts.num_states <= 400 else random.Random(3).sample(range(lts.num_states), 400)
    for s in ids:
        pts = _witness_points(lts, s)
        got = _check_labels(
            vs, 2, lts.sequences[s], pts, {(0, 1): bool(lts.holds("see_r1_r2")[s])},
            bool(lts.holds("connectivity")[s]), bool(lts.holds("covering")[s]), shape,
        )
        checked += got is not None
    assert checked >= 0.8 * len(ids)


@pytest.mark.parametrize("name", ["lshape", "spike", "comb", "random0"])
def test_three_robot_labels_against_sees_and_shapely(name):
    # three robots: labels of sampled free states at their witnesses
    poly = NONCONVEX[name]
    ev = events_of(poly)
    space = Walker(ev, 3).run()
    vs = parse_system({"polygon": poly}, require_robots=False).vertices
    shape = SPolygon([(float(p.x), float(p.y)) for p in vs])
    ids = random.Random(7).sample(range(len(space.keys)), min(250, len(space.keys)))
    checked = 0
    for s in ids:
        ivs = list(space.keys[s][:3])
        params = space.witness[s]
        lab = configuration_labels(ev, ivs, params)
        pts = [at(ev, ev.intervals[a].edge, t) for a, t in zip(ivs, params)]
        got = _check_labels(vs, 3, space.keys[s], pts, lab.see, lab.connectivity, lab.covering, shape)
        checked += got is not None
    assert checked >= 0.8 * len(ids)


def test_star_covering_by_hand():
    # star, clockwise p1=(0,10) p2=(2,3) p3=(10,3) p4=(4,-1) p5=(6,-8) p6=(0,-4) p7=(-6,-8)
    # p8=(-4,-1) p9=(-10,3) p10=(-2,3). a=(17/7,3) on the top edge of the right arm sees
    # everything below the line y = 3 through the central pentagon (right arm, centre, left
    # arm, both lower arms' visible parts); what it misses is the upper arm above y = 3.
    # b=(3/25,479/50) on the upper arm's edge p1-p2 sees the whole (convex) upper arm, the
    # left arm and the lower arms that a misses. Exact check: no grid point of P is hidden
    # from both, and the shapely shadows leave no area. So P is covered.
    poly = STAR
    robots = [["17/7", "3"], ["3/25", "479/50"]]
    s = system(poly, robots)
    ev = compute_events(s)
    ivs, params = initial_configuration(s, ev)
    lab = configuration_labels(ev, ivs, params)
    vs = s.vertices
    from lts2smv.geometry.predicates import Location, locate

    hidden = [
        Point(F(x, 2), F(y, 2))
        for x in range(-20, 21)
        for y in range(-16, 21)
        if locate(Point(F(x, 2), F(y, 2)), vs) == Location.INTERIOR
        and not any(sees(r, Point(F(x, 2), F(y, 2)), vs) for r in s.robots)
    ]
    assert hidden == []
    assert lab.see[(0, 1)] is False  # the segment ab leaves P above p2
    assert lab.covering is True


def test_comb_robots_on_one_line_see_each_other():
    # comb, clockwise p1=(0,0) p2=(0,3) p3=(1,3) p4=(1,1) p5=(2,1) p6=(2,3) p7=(3,3) p8=(3,1)
    # p9=(4,1) p10=(4,3) p11=(5,3) p12=(5,0): teeth x in [0,1], [2,3], [4,5], slots between.
    # a=(7/2,1) and b=(3/2,1) stand on the two slot bottoms, both on the line y = 1. The
    # segment ab runs along the slot bottom, through the base/tooth border (inside P) and along
    # the other slot bottom: no point of it is exterior, so they see each other (grazing counts).
    s = system(COMB, [["7/2", "1"], ["3/2", "1"]])
    assert sees(s.robots[0], s.robots[1], s.vertices)
    ev = compute_events(s)
    ivs, params = initial_configuration(s, ev)
    lab = configuration_labels(ev, ivs, params)
    assert lab.see[(0, 1)] is True
    assert lab.connectivity is True


# --- policies --------------------------------------------------------------------------------
def _reachable(lts, allowed):
    seen = {lts.initial}
    queue = deque([lts.initial])
    succ: dict[int, list[int]] = {}
    for s, a, d in lts.transitions.tolist():
        if lts.actions[a] in allowed(lts.sequences[s]):
            succ.setdefault(s, []).append(d)
    while queue:
        s = queue.popleft()
        for d in succ.get(s, ()):
            if d not in seen:
                seen.add(d)
                queue.append(d)
    return {lts.sequences[s] for s in seen}


@pytest.mark.parametrize("policy", ["cw", "ccw"])
@pytest.mark.parametrize("name", ["lshape", "spike", "random3"])
def test_builtin_policies_restrict_moves(name, policy):
    poly = NONCONVEX[name]
    robots = generic_robots(poly, 2, seed=3)
    free = build_lts(system(poly, robots))
    lts = build_lts(system(poly, robots), policy=policy)
    used = {lts.actions[a] for a in set(lts.transitions[:, 1].tolist())}
    assert used == {f"r1_{policy}", f"r2_{policy}"}
    assert set(lts.sequences) == _reachable(free, lambda seq: {f"r1_{policy}", f"r2_{policy}"})
    assert lts.sequences[0] == free.sequences[0]
    # the restricted LTS is the free one restricted: same transitions between the same states
    fi = {q: i for i, q in enumerate(free.sequences)}
    ft = {(free.sequences[s], free.actions[a], free.sequences[d]) for s, a, d in free.transitions.tolist() if free.actions[a].endswith("_" + policy)}
    lt = {(lts.sequences[s], lts.actions[a], lts.sequences[d]) for s, a, d in lts.transitions.tolist()}
    assert lt == {t for t in ft if t[0] in set(lts.sequences)}
    assert all(q in fi for q in lts.sequences)
    assert not lts.holds("deadlock").any()


@pytest.fixture
def plugin_path(monkeypatch):
    monkeypatch.syspath_prepend(str(REPO))


def build_lshape_with(tmp_path, policy: str):
    """``lts2smv build`` of the L-shape (robots of seed 4) under ``policy``: (robots, CLI result, output path)."""
    robots = generic_robots(LPOLY, 2, seed=4)
    path = tmp_path / "sys.json"
    path.write_text(json.dumps({"polygon": LPOLY, "robots": robots}))
    out = tmp_path / "out.json"
    return robots, runner.invoke(app, ["build", str(path), "--policy", policy, "-o", str(out)]), out


def test_plugin_policy_only_r1(tmp_path, plugin_path):
    robots, result, out = build_lshape_with(tmp_path, "tests.policies_fixture:only_r1")
    assert result.exit_code == 0, result.stderr
    lts = read_lts(out)
    assert {lts.actions[a] for a in set(lts.transitions[:, 1].tolist())} == {"r1_cw", "r1_ccw"}
    free = build_lts(system(LPOLY, robots))
    assert set(lts.sequences) == _reachable(free, lambda seq: {"r1_cw", "r1_ccw"})
    assert lts.policy == "tests.policies_fixture:only_r1"
    # r2 never moves: its own token keeps its place relative to the fixed points
    fixed = {t for t in free.sequences[0] if t.startswith("p")}
    neighbours = set()
    for seq in lts.sequences:
        i = seq.index("r2")
        j = i
        while seq[j] not in fixed:
            j -= 1
        neighbours.add(seq[j])
    assert len(neighbours) == 1


def test_plugin_policy_sees_labels(plugin_path):
    robots = generic_robots(COMB, 2, seed=6)
    lts = build_lts(system(COMB, robots), policy="tests.policies_fixture:cw_while_connected")
    conn = lts.holds("connectivity")
    for s, a, d in lts.transitions.tolist():
        if lts.actions[a].endswith("_ccw"):
            assert conn[s]


def test_policy_enabling_nothing_deadlocks(tmp_path, plugin_path):
    _, result, out = build_lshape_with(tmp_path, "tests.policies_fixture:nothing")
    assert result.exit_code == 0, result.stderr
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "deadlock" in warnings[0] and "idle" in warnings[0]
    lts = read_lts(out)
    assert lts.num_states == 1
    assert "idle" in lts.actions
    assert lts.transitions.tolist() == [[0, lts.actions.index("idle"), 0]]
    assert lts.holds("deadlock").tolist() == [True]


@pytest.mark.parametrize("spec", ["tests.policies_fixture:missing", "no_such_module_xyz:f", "wobbly", "tests.policies_fixture:bogus"])
def test_bad_policy_is_one_error_line(tmp_path, plugin_path, spec):
    path = tmp_path / "sys.json"
    path.write_text(json.dumps({"polygon": LPOLY, "robots": [[1, 0], [6, "5/2"]]}))
    result = runner.invoke(app, ["build", str(path), "--policy", spec, "-o", str(tmp_path / "o.json")])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sys.json"]


# --- build output, round trip, count ----------------------------------------------------------
def test_build_is_byte_identical(tmp_path):
    src = REPO / "examples/lshape.json"
    outs = []
    for name in ("a.json", "b.json"):
        out = tmp_path / name
        result = runner.invoke(app, ["build", str(src), "-o", str(out)])
        assert result.exit_code == 0, result.stderr
        assert result.stdout == f"{out}: 76 states, 304 transitions\n"
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    doc = json.loads(outs[0])
    assert doc["num_states"] == 76 and len(doc["states"]) == 76 and len(doc["transitions"]) == 304
    assert doc["transitions"] == sorted(doc["transitions"])
    assert doc["system"]["polygon"] == [["0", "0"], ["0", "2"], ["3", "2"], ["3", "4"], ["6", "4"], ["6", "0"]]
    assert doc["initial"] == 0 and doc["states"][0]["witness"] == [["1", "0"], ["6", "5/2"]]


def test_lts_round_trips(tmp_path):
    robots = generic_robots(SPIKE, 3, seed=2)
    lts = build_lts(system(SPIKE, robots))
    for suffix in (".json", ".npz"):
        out = tmp_path / f"x{suffix}"
        if suffix == ".json":
            write_json(lts, out)
        else:
            from lts2smv.lts_writers import write_npz

            write_npz(lts, out)
        back = read_lts(out)
        for field in ("polygon", "robots", "names", "policy", "actions", "propositions", "sequences", "witnesses", "initial"):
            assert getattr(back, field) == getattr(lts, field), field
        for field in ("labels", "robot_edges", "robot_intervals", "transitions"):
            assert np.array_equal(getattr(back, field), getattr(lts, field)), field


def test_lts_arrays_are_read_only():
    lts = build_lts(system(LPOLY, [[1, 0], [6, "5/2"]]))
    with pytest.raises(ValueError):
        lts.transitions[0, 0] = 5
    with pytest.raises(AttributeError):
        lts.initial = 3  # type: ignore[misc]


@pytest.mark.parametrize("poly, k, states, events", [(LPOLY, 1, 8, 8), (LPOLY, 2, 76, 8), (LPOLY, 3, 840, 8), (convex(5), 3, 210, 5), (SPIKE, 1, 13, 13)])
def test_count_json(tmp_path, poly, k, states, events):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"polygon": poly}))
    result = runner.invoke(app, ["count", str(path), "-k", str(k), "--json"])
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert {"states", "robots", "event_points", "seconds"} <= set(doc)
    assert (doc["states"], doc["robots"], doc["event_points"]) == (states, k, events)
    assert isinstance(doc["seconds"], (int, float)) and doc["seconds"] >= 0
    assert result.stdout.count("\n") == 1


def test_count_ignores_the_robots(tmp_path):
    path = tmp_path / "p.json"
    path.write_text((REPO / "examples/lshape.json").read_text())
    result = runner.invoke(app, ["count", str(path), "-k", "3"])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("840 states")


@pytest.mark.parametrize("k", [1, 2, 3])
def test_build_progress_reaches_its_total(k):
    """The progress bar's total is the number of progress calls the build makes."""
    from lts2smv.abstraction.build import progress_steps
    from lts2smv.abstraction.events import compute_events

    data = json.loads((REPO / "examples/lshape.json").read_text())
    data["robots"] = [[1, 0], [6, "5/2"], [3, 3]][:k]
    data.pop("names", None)
    system = parse_system(data)
    calls = []
    build_lts(system, progress=lambda n=1: calls.append(n))
    assert sum(calls) == progress_steps(compute_events(system), k)
