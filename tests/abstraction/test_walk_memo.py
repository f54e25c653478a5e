"""The walker's memo of active-interval arcs (``RobotWalk._arc_ids``, walks without a recorder) changes nothing but the repeats.

A walk that meets an active interval under the same fixed intervals, fixed bits and partners'
parameters as an earlier walk skips it; the states, their ids and witnesses and the set of moves
must be those of the walker without the memo (a dict that never keeps anything).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from lts2smv.abstraction.space import unique_rows
from lts2smv.abstraction.statespace import Walker
from repo_paths import EXAMPLES, POLYGONS
from spread_systems import spread_system


class Forgetful(dict):
    def __setitem__(self, key, value) -> None:
        pass


def walked(ev, k, memo: bool, only=None):
    walker = Walker(ev, k)
    if not memo:
        walker._arc_ids = Forgetful()
    space = walker.run(only=only)
    return space, walker


@pytest.mark.parametrize("name, k, only, skips", [("lshape", 4, None, False), ("fig1b", 3, None, True),
                                                  ("fig1b", 4, [3], True)])
def test_memo_gives_the_same_space(name, k, only, skips):
    folder = EXAMPLES if name == "lshape" else POLYGONS
    _, ev = spread_system(json.loads((folder / f"{name}.json").read_text())["polygon"], k)
    (a, wa), (b, _) = walked(ev, k, True, only), walked(ev, k, False, only)
    assert len(wa._arc_ids) > 0
    assert np.array_equal(a.key_matrix(), b.key_matrix())
    assert list(a.witness) == list(b.witness) and [type(x) for w in a.witness for x in w] == [type(x) for w in b.witness for x in w]
    n = len(a.keys)
    assert np.array_equal(unique_rows(a.walked_rows(), n), unique_rows(b.walked_rows(), n))
    assert np.array_equal(a.transitions(), b.transitions())
    assert (len(a.walked_rows()) < len(b.walked_rows())) == skips  # repeats were skipped


class KeepsNothing(set):
    def add(self, item) -> None:
        pass


class KeepsNone(dict):
    def setdefault(self, key, default=None):
        return KeepsNothing()


@pytest.mark.parametrize("name, k, only, skips", [("lshape", 4, None, False), ("fig1b", 3, None, True),
                                                  ("fig1b", 4, [3], True)])
def test_moves_across_interval_ends_recorded_once_give_the_same_space(name, k, only, skips):
    """A move across an interval end that a walk without a recorder made before is not recorded again
    (``RobotWalk._joined``): the same states and the same set of moves as with every repeat recorded,
    and fewer raw rows where moves repeat; every robot walked directly (``movers``) where no shard is asked."""
    folder = EXAMPLES if name == "lshape" else POLYGONS
    _, ev = spread_system(json.loads((folder / f"{name}.json").read_text())["polygon"], k)
    movers = None if only else list(range(k))
    spaces = []
    for keep in (True, False):
        walker = Walker(ev, k)
        if not keep:
            walker._joined = KeepsNone()
        spaces.append(walker.run(movers=movers, only=only))
    a, b = spaces
    assert np.array_equal(a.key_matrix(), b.key_matrix()) and list(a.witness) == list(b.witness)
    n = len(a.keys)
    assert np.array_equal(unique_rows(a.walked_rows(), n), unique_rows(b.walked_rows(), n))
    assert (len(a.walked_rows()) < len(b.walked_rows())) == skips
