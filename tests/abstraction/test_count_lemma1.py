"""Counting against the builder, the convex formula at k = 4, and the undecided states of Lemma 1
(built as refined states: tests/abstraction/test_refined.py)."""
from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import pytest
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts
from lts2smv.cli import app
from lts2smv.abstraction.count import ClusterCounter, arrangements, count_states, set_partitions
from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.labels import StateLabeler
from lts2smv.abstraction.statespace import Walker
from lts2smv.system import load_system, parse_system
from repo_paths import ROOT as REPO_ROOT

ROOT = REPO_ROOT
LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]
COMB = [[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
ARROW = [[0, 0], [8, 0], [8, 8], [5, 3], [3, 7], [0, 8]]


def events_of(polygon):
    return compute_events(parse_system({"polygon": polygon}, "test", require_robots=False))


@pytest.mark.parametrize("polygon", [LSHAPE, COMB, ARROW], ids=["lshape", "comb", "arrow"])
@pytest.mark.parametrize("k", [2, 3])
def test_count_equals_the_builders_states(polygon, k):
    ev = events_of(polygon)
    assert count_states(ev, k) == len(Walker(ev, k).run().keys)


@pytest.mark.parametrize("polygon", [LSHAPE, ARROW], ids=["lshape", "arrow"])
def test_four_robot_count_equals_the_full_enumeration(polygon):
    # The full walker samples every cell of all four robots, interacting or not.
    ev = events_of(polygon)
    assert count_states(ev, 4) == len(Walker(ev, 4).run().keys)


def test_states_of_each_interval_tuple_match_the_enumeration():
    ev = events_of(COMB)
    per_tuple = Counter(tuple(sorted(key[:3])) for key in Walker(ev, 3).run().keys)
    counter = ClusterCounter(ev)
    for t, n in per_tuple.items():
        assert counter.states(t) * arrangements(t) == n, t


def test_far_apart_robots_multiply():
    # Sampling a disconnected tuple as if it were one cluster gives the product of its clusters.
    ev = events_of(COMB)
    counter = ClusterCounter(ev)
    partners = counter.geo.partner_sets
    a, b = next((a, b) for a in range(len(ev.intervals)) for b in partners[a] if a != b and counter.connected_states((a, b)) > 1)
    c = next(c for c in range(len(ev.intervals)) if c not in partners[a] and c not in partners[b] and counter.connected_states((c, c)) > 1)
    assert counter.connected_states(tuple(sorted((a, b, c, c)))) == counter.connected_states((a, b)) * counter.connected_states((c, c))


@pytest.mark.parametrize("n, bell", [(1, 1), (2, 2), (3, 5), (4, 15)])
def test_set_partitions_are_all_distinct_partitions(n, bell):
    parts = list(set_partitions(list(range(n))))
    assert len({tuple(sorted(map(tuple, p))) for p in parts}) == len(parts) == bell
    assert all(sorted(i for b in p for i in b) == list(range(n)) for p in parts)
    if n == 4:  # count(4) = K4 + 4 K3 K1 + 3 K2^2 + 6 K2 K1^2 + K1^4
        by_sizes = Counter(tuple(sorted((len(b) for b in p), reverse=True)) for p in parts)
        assert by_sizes == {(4,): 1, (3, 1): 4, (2, 2): 3, (2, 1, 1): 6, (1, 1, 1, 1): 1}


@pytest.mark.parametrize("n", [3, 4, 5])
def test_convex_count_at_four_robots(n):
    polygon = [[round(100 * math.cos(2 * math.pi * i / n)), round(100 * math.sin(2 * math.pi * i / n))] for i in range(n)]
    assert count_states(events_of(polygon), 4) == n * (n + 1) * (n + 2) * (n + 3)


@pytest.mark.parametrize("polygon", [LSHAPE, COMB, ARROW], ids=["lshape", "comb", "arrow"])
def test_four_robots_at_least_the_product(polygon):
    ev = events_of(polygon)
    assert count_states(ev, 4) >= len(ev.events) ** 4


def test_count_in_two_processes_equals_one():
    ev = events_of(COMB)
    assert count_states(ev, 4, workers=2) == count_states(ev, 4, workers=1)


def test_two_robots_never_leave_covering_undecided():
    ev = events_of(COMB)
    space = Walker(ev, 2).run()
    labeler = StateLabeler(ev, 2)
    assert not any(labeler.labels(key[:2], w, key[2:]).unsure for key, w in zip(space.keys, space.witness))


def test_the_undecided_state_holds_both_covering_values():
    """The two configurations of the counterexample (same state, different covering) are flagged."""
    from lts2smv.geometry.boundary import locate
    from lts2smv.geometry.exact import parse_number
    from lts2smv.geometry.predicates import Point
    from lts2smv.abstraction.labels import configuration_labels

    system = load_system(ROOT / "examples" / "lemma1_counterexample.json")
    ev = compute_events(system)
    walker = Walker(ev, 3)
    labeler = StateLabeler(ev, 3)
    keys, covers = set(), set()
    for r2 in ("13/4", "2"):
        robots = [system.robots[0], Point(parse_number("14"), parse_number(r2)), system.robots[2]]
        pos = [locate(p, system.vertices) for p in robots]
        intervals = [ev.interval_of(p) for p in pos]
        params = [p[1] for p in pos]
        key = walker.key_of(intervals, params)
        keys.add(key)
        covers.add(configuration_labels(ev, intervals, params).covering)
        assert labeler.labels(intervals, params, key[3:]).unsure
    assert len(keys) == 1 and covers == {True, False}
