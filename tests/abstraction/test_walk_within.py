"""A walk ``within`` a set of intervals makes exactly the full walk's states there and its moves
between two of them, in the same order (the refined shards' hooked walks rely on the order).

The full walk and the restricted one run on separate walkers, so their ids differ: moves are
compared by the states' keys, and the recorder's calls without the walking robot's own entry of
the frame (the walk leaves it wherever its last step put it).
"""
from __future__ import annotations

import json
import random

import pytest

from lts2smv.abstraction.statespace import Walker
from repo_paths import EXAMPLES, POLYGONS
from spread_systems import spread_system


class Calls:
    """A recorder that keeps every move it is told about, by keys."""

    def __init__(self):
        self.calls, self.space = [], None

    def link(self, m, intervals, params, x, y, before, after, crossing):
        others = tuple((b, s) for r, (b, s) in enumerate(zip(intervals, params)) if r != m)
        self.calls.append((self.space.keys[x], self.space.keys[y], before, after, crossing, others))


def walks(ev, k, within_of):
    """Robot 0 walked from every cell sample of the others, each walk ``within`` ``within_of(box)``."""
    walker = Walker(ev, k)
    walker.recorder = Calls()
    walker.recorder.space = walker.space
    for b in range(walker.geo.m):
        for sample in walker.samples_of_others(b):
            walker.walk(0, dict(zip(range(1, k), sample)), within=within_of(tuple(c for c, _ in sample)))
    return walker


@pytest.mark.parametrize("name, k", [("lshape", 3), ("fig1b", 3), ("lshape", 4)])
def test_within_keeps_the_full_walks_part_in_order(name, k):
    folder = EXAMPLES if name == "lshape" else POLYGONS
    _, ev = spread_system(json.loads((folder / f"{name}.json").read_text())["polygon"], k)
    count = len(ev.intervals)
    rng = random.Random(7)
    chosen: dict = {}

    def within_of(box):
        if box not in chosen:
            chosen[box] = frozenset(rng.sample(range(count), rng.randint(1, max(1, count // 3))))
        return chosen[box]

    full = walks(ev, k, lambda box: None)
    part = walks(ev, k, within_of)

    def inside(key, box) -> bool:
        return key[0] in chosen[box]

    def box_of(key) -> tuple:
        return tuple(key[1:k])

    expected = [c for c in full.recorder.calls if inside(c[0], box_of(c[0])) and inside(c[1], box_of(c[1]))]
    assert len(expected) < len(full.recorder.calls)  # the restriction left moves out
    assert part.recorder.calls == expected
    kept = {key for key in full.space.keys if inside(key, box_of(key))}
    assert set(part.space.keys) == kept
    walked = {(full.space.keys[x], a, full.space.keys[y]) for x, a, y in full.space.walked_rows().tolist()}
    restricted = {(part.space.keys[x], a, part.space.keys[y]) for x, a, y in part.space.walked_rows().tolist()}
    assert restricted == {(x, a, y) for x, a, y in walked if inside(x, box_of(x)) and inside(y, box_of(y))}
