"""The Table 1 polygons: valid systems, exact one-robot counts, and count(2) >= count(1)^2."""
from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from lts2smv.count import count_states
from lts2smv.events import boundary_pos, compute_events
from lts2smv.system import load_system, parse_system

POLYGONS = Path(__file__).resolve().parent.parent / "benchmarks" / "polygons"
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
        assert ev.interval_of(boundary_pos(r, system.vertices)) is not None


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_two_robots_at_least_the_product(events, name):
    _, ev = events[name]
    one = count_states(ev, 1)
    assert count_states(ev, 2) >= one * one
