"""The Table 1 polygons: valid systems, exact one-robot counts, count(k) >= count(1)^k."""
from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor

import pytest

from lts2smv.abstraction.count import count_states
from lts2smv.abstraction.statespace import Walker
from lts2smv.abstraction.events import compute_events
from lts2smv.geometry.boundary import locate
from lts2smv.system import load_system, parse_system
from repo_paths import ROOT as REPO_ROOT

POLYGONS = REPO_ROOT / "benchmarks" / "polygons"
TARGETS = {"a": 133, "b": 23, "c": 135, "d": 84}


def _events(name: str):
    system = load_system(POLYGONS / f"fig1{name}.json")
    return system, compute_events(system)


@pytest.fixture(scope="module")
def events():
    """Events of the four polygons, computed once, two polygons at a time."""
    with ProcessPoolExecutor(max_workers=2) as pool:
        return dict(zip(TARGETS, pool.map(_events, TARGETS)))


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_file_is_a_valid_system(name):
    path = POLYGONS / f"fig1{name}.json"
    data = json.loads(path.read_text())
    assert set(data) == {"polygon", "robots"}
    system = parse_system(data, str(path), require_robots=True)
    assert 1 <= len(system.robots) <= 2
    assert all(isinstance(c, int) for v in data["polygon"] for c in v)


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_one_robot_count_is_the_papers(events, name):
    _, ev = events[name]
    assert len(ev.events) == TARGETS[name]
    assert count_states(ev, 1) == TARGETS[name]


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_robots_stand_on_generic_points(events, name):
    system, ev = events[name]
    for r in system.robots:
        assert ev.interval_of(locate(r, system.vertices)) is not None


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_counts_at_least_the_product(events, name):
    _, ev = events[name]
    one = count_states(ev, 1)
    for k in (2, 3, 4):
        assert count_states(ev, k, workers=2) >= one**k, k


def test_four_robots_on_polygon_b_match_the_full_enumeration(events):
    # Walker(ev, 4) samples every cell of all four robots; the counter only connected clusters.
    _, ev = events["b"]
    assert count_states(ev, 4) == len(Walker(ev, 4).run().keys)


def _table1_module():
    """benchmarks/table1.py, loaded once by path (benchmarks is not a package)."""
    import importlib.util
    import sys

    name = "lts2smv_benchmarks_table1"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, POLYGONS.parent / "table1.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


@pytest.mark.parametrize(
    "polygon",
    [
        [[0, 0], [0, 4], [4, 4], [4, 0]],
        [[0, 0], [0, 4], [2, 4], [2, 2], [4, 2], [4, 0]],
        [[0, 0], [0, 3], [1, 3], [1, 1], [2, 1], [2, 3], [3, 3], [3, 0]],
    ],
    ids=["square", "L", "comb"],
)
@pytest.mark.parametrize("k", [2, 3])
def test_anonymous_count_is_count_over_k_factorial(polygon, k):
    """Orbits of the robot relabellings, enumerated from the states, are count(k) / k!."""
    table1 = _table1_module()
    ev = compute_events(parse_system({"polygon": polygon}, "<test>", require_robots=False))
    assert table1.anonymous_orbits(ev, k) == table1.anonymous_from_count(count_states(ev, k), k)


def test_anonymous_convex_is_multisets():
    """A convex n-gon: C(n+k-1, k) states up to relabelling (multisets of intervals)."""
    table1 = _table1_module()
    ev = compute_events(parse_system({"polygon": [[0, 0], [0, 2], [1, 3], [3, 2], [3, 0]]}, "<test>", require_robots=False))
    assert [table1.anonymous_orbits(ev, k) for k in (2, 3)] == [15, 35]


def test_lemma2_bound():
    table1 = _table1_module()
    assert table1.lemma2_bound(23, 4, 1) == 23
    assert table1.lemma2_bound(23, 4, 2) == 23 * 23 + 16
    assert table1.lemma2_bound(23, 4, 3) == (23 * 23 + 16) ** 2 + 16
