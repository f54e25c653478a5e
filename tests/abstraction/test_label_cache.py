"""Labels from this process's kept facts (``labelarray.label_facts``) equal the cold per-state ones.

The pair table and the covering's situation facts are kept across ``label_matrix`` calls for the
system labelled last; whatever was labelled before (another system, other shards' states, in
any order), every slice's rows and unsure list must equal ``StateLabeler`` state by state.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lts2smv.abstraction import build, labelarray
from lts2smv.abstraction.keyarray import key_matrix
from lts2smv.abstraction.labelarray import label_facts, label_matrix
from lts2smv.abstraction.statespace import Walker
from spread_systems import spread_system

ROOT = Path(__file__).resolve().parents[2]
SPIKE = [[0, 0], [8, 0], [8, 6], [5, 6], [4, 2], [3, 6], [0, 6]]
LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]


def polygon(name: str):
    return json.loads((ROOT / "examples" / f"{name}.json").read_text())["polygon"]


def _states(poly, k: int, most: int | None = None):
    _, ev = spread_system(poly, k)
    space = Walker(ev, k).run()
    order = np.random.default_rng(k).permutation(len(space.keys))[:most]
    matrix = key_matrix([space.keys[o] for o in order.tolist()], len(space.keys[0]))
    return ev, space, order, matrix


def _labelled(ev, k, space, order, matrix, rows):
    """label_matrix of ``rows`` (of ``matrix``), unsure rows numbered within ``rows``."""
    return label_matrix(ev, k, matrix[rows], lambda r: space.witness[int(order[rows[r]])])


@pytest.mark.parametrize("name, k, most", [("lemma1_counterexample", 3, 12_000), ("twisted_star4", 3, None),
                                           ("twisted_star4", 4, 3_000), (SPIKE, 3, None)])
def test_warm_facts_give_the_cold_labels(name, k, most):
    ev, space, order, matrix = _states(SPIKE if name is SPIKE else polygon(name), k, most)
    slow, slow_unsure = build._label_rows((space, ev, k, order), (0, len(order)))
    ev2, space2, order2, matrix2 = _states(LSHAPE, k)  # another system first: its facts must not be used
    _labelled(ev2, k, space2, order2, matrix2, np.arange(len(order2)))
    assert len(label_facts(ev2, k).pairs.index)
    halves = np.array_split(np.arange(len(order)), 2)
    for half in halves[::-1]:  # "shards" in another order than the rows'; the second one meets a warm table
        cells = len(label_facts(ev, k).pairs.index)
        rows, unsure = _labelled(ev, k, space, order, matrix, half)
        assert np.array_equal(rows, slow[half])
        assert unsure == [(int(np.flatnonzero(half == r)[0]), w) for r, w in slow_unsure if r in set(half.tolist())]
    assert cells and len(label_facts(ev, k).pairs.index) < 2 * cells  # the second half found most cells known
    rows, unsure = _labelled(ev, k, space, order, matrix, np.arange(len(order)))  # all warm
    assert np.array_equal(rows, slow) and unsure == slow_unsure
    assert rows[:, 1].any() and not rows[:, 1].all()
    if name == "lemma1_counterexample":
        assert slow_unsure


def test_facts_are_kept_for_the_last_system_only():
    """Switching systems starts new facts (identity of the events, and k); the same events keep them."""
    ev, space, order, matrix = _states(SPIKE, 3)
    _labelled(ev, 3, space, order, matrix, np.arange(len(order)))
    held = label_facts(ev, 3)
    assert label_facts(ev, 3) is held
    assert label_facts(ev, 2) is not held
    assert label_facts(ev, 3) is not held and labelarray._HELD[0].ev is ev
