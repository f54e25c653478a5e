"""validate on real LTSs of the Table 1 polygons: zero violations, and a flipped label is caught.

Starts: midpoints of the event intervals 0, m//3+1 and 2m//3+2 (m intervals). CI-sized; the
large runs are in benchmarks/results/validate.md.
"""
from __future__ import annotations

import collections
import json
import random
from fractions import Fraction as F

import numpy as np
import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.events import compute_events
from lts2smv.system import parse_system
from lts2smv.validating.sampling import boundary_of, validate
from lts2smv.validating.geometry import NonGeneric

from validate_helpers import replace
from repo_paths import ROOT as REPO_ROOT

CASES = [("fig1b", 2), ("fig1d", 2), ("fig1b", 3)]
SAMPLES, STEPS = 2000, 2000


def table_lts(name: str, k: int):
    polygon = json.load(open(REPO_ROOT / f"benchmarks/polygons/{name}.json"))["polygon"]
    ev = compute_events(parse_system({"polygon": polygon}, name, require_robots=False))
    m = len(ev.intervals)
    robots = []
    for i in (0, m // 3 + 1, 2 * m // 3 + 2)[:k]:
        iv = ev.intervals[i]
        p = ev.point_at(iv.edge, (iv.lo + iv.hi) / 2)
        robots.append([str(p.x), str(p.y)])
    return build_lts(parse_system({"polygon": polygon, "robots": robots}, name), nudge=True, events=ev)


@pytest.fixture(scope="module", params=CASES, ids=[f"{n}-k{k}" for n, k in CASES])
def case(request):
    return table_lts(*request.param)


def test_builder_agrees_with_the_geometry(case):
    report = validate(case, samples=SAMPLES, steps=STEPS, seed=1, workers=2, witness_states=300)
    assert report.violations == 0, report.to_dict()["witnesses"]
    assert report.samples >= SAMPLES and report.steps >= STEPS and report.events > 100
    assert "covering" in report.checked and report.transitions_checked


def most_visited_state(lts, draws: int = 300) -> int:
    geo = boundary_of(lts)
    states = {tuple(q): s for s, q in enumerate(lts.sequences)}
    rng = random.Random(2)
    hits = collections.Counter()
    for _ in range(draws):
        spots = [(rng.randrange(geo.n), F(rng.randrange(1, 2147483647), 2147483647)) for _ in lts.names]
        try:
            hits[states[geo.observe(spots, lts.names, full=False).sequence]] += 1
        except NonGeneric:
            pass
    return hits.most_common(1)[0][0]


def test_flipped_label_is_caught(case):
    state = most_visited_state(case)
    labels = np.array(case.labels)
    col = case.propositions.index("covering")
    labels[state, col] = not labels[state, col]
    report = validate(replace(case, labels=labels), samples=250, steps=0, seed=4, workers=1)
    assert report.counts["label"] >= 1 and set(report.counts.values()) - {0} == {report.counts["label"]}
    assert {w["state"] for w in report.witnesses["label"]} == {state}
    w = report.witnesses["label"][0]
    assert w["labels"] == {"covering": {"lts": bool(labels[state, col]), "geometry": not labels[state, col]}}
