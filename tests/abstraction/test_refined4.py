"""Refined states with four robots (docs/refinement.md, "Four robots").

The test system (examples/twisted_star4.json, found by benchmarks/refined4_search.py) is a twisted
three-pointed star, the smallest kind of room found whose windows bound an unseen triangle that a
move can shrink to a point: with four robots a plain state holds two split triples, one without r1.
Fast tests check the labeler and the covering formula against two exact independent computations
(labels.covered and validate's face test); the slow ones build the LTS and check it against
validate's geometry, certificates, brute-force exact motion and ``count --refined``.
"""
from __future__ import annotations

import json
import random
from fractions import Fraction as F

import numpy as np
import pytest
from flint import fmpq
from gmpy2 import mpq
from typer.testing import CliRunner

from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.labelarray import open_choices
from lts2smv.abstraction.labels import StateLabeler, _det3, _window_line, configuration_labels
from lts2smv.abstraction.refined import _pocket_index, triangle_unseen
from lts2smv.abstraction.refined4 import box_polys, covering_from_values, grid_samples
from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.statespace import Walker
from lts2smv.cli import app
from lts2smv.geometry.boundary import locate
from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point
from lts2smv.lts import read_lts
from lts2smv.system import load_system
from lts2smv.validating import certificates as vc
from lts2smv.validating.context import Context, coordinate, spot_at
from lts2smv.validating.geometry import Boundary, NonGeneric
from lts2smv.validating.refined import split_sequence

from repo_paths import EXAMPLES

STAR = EXAMPLES / "twisted_star4.json"
# Witnesses of split states (from a build): r1 on either side of the concurrency of r1>p2 r2>p6 r3>p4.
SPLIT = [
    (("21/4", "-3/2"), ("-1/2", "7/2"), ("-3/2", "-7/2"), ("5", "-3/2")),
    (("329/92", "-47/46"), ("-1/2", "7/2"), ("-3/2", "-7/2"), ("5", "-3/2")),
    (("21/4", "-3/2"), ("-399/2944", "31/368"), ("-3/2", "-7/2"), ("5", "-3/2")),
]


def _point(xy) -> Point:
    return Point(parse_number(xy[0]), parse_number(xy[1]))


class Star:
    def __init__(self):
        self.system = load_system(STAR)
        self.ev = compute_events(self.system)
        self.walker = Walker(self.ev, 4)
        self.labeler = StateLabeler(self.ev, 4)
        self.boundary = Boundary.of(self.system.vertices)

    def config(self, points):
        pos = [locate(p, self.system.vertices) for p in points]
        return [self.ev.interval_of(p) for p in pos], [p[1] for p in pos]


@pytest.fixture(scope="module")
def star():
    return Star()


def _perturbed(star: Star, seed: int, count: int):
    """Configurations near the split witnesses: one robot moved by a small random rational."""
    rng = random.Random(seed)
    geo = star.boundary
    out = []
    for _ in range(count):
        base = [geo.spot_of(_point(p)) for p in rng.choice(SPLIT)]
        r = rng.randrange(4)
        base[r] = spot_at(mpq(coordinate(base[r])) + mpq(rng.randint(-999, 999), 10 ** rng.randint(2, 4)), geo.n)
        out.append([geo.point(s) for s in base])
    return out


def test_every_undecided_triple_is_reported_and_values_decide_covering(star):
    """At configurations near split states: the labeler names every split triple by its robots, each
    can really turn concurrent in the box of intervals, and covering from the values equals two exact
    independent covering tests (labels.covered, validate's faces)."""
    seen_two, flipped = 0, set()
    for points in [[_point(p) for p in c] for c in SPLIT] + _perturbed(star, 5, 300):
        intervals, params = star.config(points)
        if None in intervals:
            continue
        try:
            obs = star.boundary.observe([star.boundary.spot_of(p) for p in points], star.system.names)
        except NonGeneric:
            continue
        key = star.walker.key_of(intervals, params)
        lab = star.labeler.labels(intervals, params, key[4:])
        exact = configuration_labels(star.ev, intervals, params).covering
        assert exact == obs.labels["covering"]
        if not lab.unsure:
            assert lab.covering == exact
            continue
        triples = []
        for trio in lab.unsure:
            robots = [r for r, _ in trio]
            assert robots == sorted(set(robots)) and len(robots) == 3
            triples.append(tuple((r, _pocket_index(star.ev, intervals[r], pivot)) for r, pivot in trio))
            signs = set()  # the concurrency determinant takes both signs on the corners of the box
            for corner in range(8):
                lines = []
                for bit, (r, pivot) in enumerate(trio):
                    iv = star.ev.intervals[intervals[r]]
                    lines.append(_window_line(star.ev, intervals[r], _pocket_index(star.ev, intervals[r], pivot),
                                              iv.hi if corner >> bit & 1 else iv.lo))
                d = _det3(*lines)
                signs.add((d > 0) - (d < 0))
            assert len(signs) > 1 or 0 in signs
        config = tuple(zip(intervals, params))
        values = {t: triangle_unseen(star.labeler, config, t) for t in triples}
        assert covering_from_values(star.labeler, intervals, params, key[4:], values) == exact
        compact = np.array([key]).astype(np.min_scalar_type(max(key)))  # as the sharded merge stores keys
        (choices,) = open_choices(star.ev, 4, compact, lambda r: params)
        assert choices is not None and choices  # the sequence leaves covering open, so some choice is open
        assert (not any(all(values[t] for t in choice) for choice in choices)) == exact
        seen_two += len(triples) >= 2
        if any(r == 0 for r, _ in triples[0]):
            flipped.add((tuple(sorted(values.items())), exact))
    assert seen_two >= 10  # states with two split triples (one of them without r1) are met
    assert len({cov for _, cov in flipped}) == 2  # both coverings occur among split configurations


def test_covering_searches_leave_no_cycle_for_the_collector(star):
    """The covering searches of four robots (``_covering_many``, ``covering_from_values``) recurse through
    nested functions; they must not leave those functions in a cycle (with the labeler and its caches),
    which the paused collector of a shard task would keep until it ends."""
    import gc

    gc.collect()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        met = 0
        for points in [[_point(p) for p in c] for c in SPLIT]:
            intervals, params = star.config(points)
            key = star.walker.key_of(intervals, params)
            lab = star.labeler.labels(intervals, params, key[4:])
            config = tuple(zip(intervals, params))
            triples = [tuple((r, _pocket_index(star.ev, intervals[r], pivot)) for r, pivot in trio) for trio in lab.unsure]
            values = {t: triangle_unseen(star.labeler, config, t) for t in triples}
            covering_from_values(star.labeler, intervals, params, key[4:], values)
            met += bool(lab.unsure)
        gc.collect()
        left = [o for o in gc.garbage if getattr(o, "__qualname__", "").endswith(".search")]
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
    assert met == len(SPLIT)  # every witness's covering is undecided: both searches ran on each
    assert left == []


def test_refined_box_samples_meet_every_sign_vector_of_a_dense_grid(star):
    """The samples walked in a split box (exact open cells, one per oriented sign vector) meet every
    oriented sign vector that a dense exact grid meets, and lie on no curve."""
    from lts2smv.abstraction.refined4 import box_samples

    geo = Geometry(star.ev)
    intervals, params = star.config([_point(p) for p in SPLIT[0]])
    key = star.walker.key_of(intervals, params)
    lab = star.labeler.labels(intervals, params, key[4:])
    groups = {intervals[0]: {tuple((r, _pocket_index(star.ev, intervals[r], p)) for r, p in t) for t in lab.unsure}}
    boxes = tuple(intervals[1:])
    polys, box = box_polys(geo, boxes, groups)
    oriented, _ = box_polys(geo, boxes, groups, orient=True)
    assert any(p.degrees()[1] and p.degrees()[2] for p in polys)  # a split triple of r2, r3, r4 (no r1)
    walked = box_samples(geo, boxes, groups)
    got = [_exact_signs(oriented, p) for p in walked]
    assert len(set(got)) == len(got) and all(0 not in v for v in got)
    grid = {_exact_signs(oriented, p) for p in grid_samples(oriented, box, 13)}
    assert grid and grid <= set(got)


def _exact_signs(polys, point) -> tuple[int, ...]:
    """The polynomials' signs at a rational point, each by one exact evaluation."""
    at = [fmpq(int(F(v).numerator), int(F(v).denominator)) for v in point]
    return tuple(int((v > 0) - (v < 0)) for v in (p(*at) for p in polys))


# -- the built LTS (slow: about two minutes with certificates) ----------------------------------
@pytest.fixture(scope="module")
def lts(tmp_path_factory):
    out = tmp_path_factory.mktemp("star4") / "star4.json"
    result = CliRunner().invoke(app, ["build", str(STAR), "-o", str(out), "--witnesses"])
    assert result.exit_code == 0, result.output
    return read_lts(out)


@pytest.mark.slow
def test_build_splits_and_both_configurations_land_in_different_states(lts):
    ctx = Context.of(lts)
    cov = lts.propositions.index("covering")
    seqs = [tuple(q) for q in lts.sequences]
    plain = {split_sequence(q)[0] for q in seqs}
    assert lts.num_states > len(plain)  # the build no longer refuses: states are split
    assert any(sum(t.startswith("[") for t in q) == 2 for q in seqs)
    for c in SPLIT[:2]:  # both sides of the r1 concurrency: different refined states, coverings differ
        obs = ctx.observe([ctx.geo.spot_of(_point(p)) for p in c])
        s = ctx.states[obs.sequence]
        assert bool(lts.labels[s, cov]) == obs.labels["covering"]
    a, b = (ctx.observe([ctx.geo.spot_of(_point(p)) for p in c]) for c in SPLIT[:2])
    assert split_sequence(a.sequence)[0] == split_sequence(b.sequence)[0] and a.sequence != b.sequence
    assert a.labels["covering"] != b.labels["covering"]
    for s, q in enumerate(seqs):  # every refined state's witness has its sequence and labels (validate)
        if q[-1].startswith("["):
            obs = ctx.observe([ctx.geo.spot_of(_point(p)) for p in lts.witnesses[s]])
            assert obs.sequence == q and obs.labels["covering"] == bool(lts.labels[s, cov])


@pytest.mark.slow
def test_certificates_of_split_transitions_replay(lts):
    job = vc._Job(ctx=Context.of(lts), rows=[tuple(map(int, r)) for r in lts.transitions], certificates=lts.certificates,
                  actions=lts.actions, sequences=[tuple(q) for q in lts.sequences])
    tokens = {s for s, q in enumerate(lts.sequences) if q[-1].startswith("[")}
    rows = [i for i, (s, a, d) in enumerate(job.rows) if s in tokens or d in tokens]
    within = [i for i in rows if split_sequence(job.sequences[job.rows[i][0]])[0] == split_sequence(job.sequences[job.rows[i][2]])[0]]
    assert within
    for i in rows:
        assert vc.check_one(job, i) is None, (i, job.rows[i])


@pytest.mark.slow
def test_brute_force_motion_finds_no_missing_transition(lts):
    from refined_brute import brute_rows, job_of, lts_rows, random_configurations

    job = job_of(lts)
    rng = random.Random(3)
    near = []
    geo = job.ctx.geo
    for s, q in enumerate(lts.sequences):
        if q[-1].startswith("[") and rng.random() < 0.25:
            base = [geo.spot_of(_point(p)) for p in lts.witnesses[s]]
            r = rng.randrange(4)
            base[r] = spot_at(mpq(coordinate(base[r])) + mpq(rng.randint(-999, 999), 10 ** rng.randint(3, 6)), geo.n)
            near.append(base)
    rows = brute_rows(job, random_configurations(job, 100, 2) + near)
    within = {r for r in rows if r[0][-1].startswith("[") and split_sequence(r[0])[0] == split_sequence(r[2])[0]}
    assert within  # moves that only cross a concurrency are among them
    missing = rows - lts_rows(lts)
    assert not missing, sorted(missing)[:2]


@pytest.mark.slow
def test_count_refined_four_robots_matches_the_build(lts):
    result = CliRunner().invoke(app, ["count", str(STAR), "-k", "4", "--refined", "--json"])
    assert result.exit_code == 0, result.output
    got = json.loads(result.output.strip().splitlines()[-1])
    assert got["states"] == len({split_sequence(tuple(q))[0] for q in lts.sequences})
    assert got["refined_states"] == lts.num_states > got["states"]
