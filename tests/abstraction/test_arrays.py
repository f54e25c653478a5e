"""The array forms of the builder's bookkeeping against the per-state forms they replace.

Labels from distinct pair cells (``labelarray``) against ``StateLabeler`` state by state; role
permutation of whole key matrices (``keyarray``) against ``Roles.permute_key`` key by key.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lts2smv.abstraction import build
from lts2smv.abstraction.keyarray import KeyCodes, SortedCodes, SwapTable, key_matrix, permute_matrix, sorted_search
from lts2smv.abstraction.labelarray import label_matrix
from lts2smv.abstraction.statespace import Walker
from spread_systems import spread_system

ROOT = Path(__file__).resolve().parents[2]
LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]
UPOLY = json.loads((ROOT / "examples" / "ushape.json").read_text())["polygon"]
LEMMA1 = json.loads((ROOT / "examples" / "lemma1_counterexample.json").read_text())["polygon"]  # has unsure states


def fig(name: str):
    return json.loads((ROOT / "benchmarks" / "polygons" / f"{name}.json").read_text())["polygon"]


@pytest.mark.parametrize("polygon, k", [(LSHAPE, 1), (LSHAPE, 2), (LSHAPE, 3), (LSHAPE, 4), (UPOLY, 3), (fig("fig1b"), 3), (LEMMA1, 3)])
def test_label_matrix_equals_per_state_labels(polygon, k):
    _, ev = spread_system(polygon, k)
    space = Walker(ev, k).run()
    n = len(space.keys)
    order = np.random.default_rng(k).permutation(n)  # any order: rows follow it
    slow, slow_unsure = build._label_rows((space, ev, k, order), (0, n))
    matrix = key_matrix([space.keys[o] for o in order.tolist()], len(space.keys[0]))
    fast, fast_unsure = label_matrix(ev, k, matrix, lambda r: space.witness[int(order[r])])
    assert fast.shape == slow.shape
    assert np.array_equal(fast, slow)
    assert fast_unsure == slow_unsure
    if polygon is LEMMA1:
        assert fast_unsure
    # the labels are not all alike (the comparison could not pass vacuously)
    assert len({row.tobytes() for row in fast}) > 2 or k == 1


@pytest.mark.parametrize("k", [2, 3, 4])
def test_permuted_key_matrix_equals_permute_key(k):
    _, ev = spread_system(LSHAPE, k)
    walker = Walker(ev, k)
    space = walker.run()
    matrix = key_matrix(space.keys, len(space.keys[0]))
    coder = KeyCodes(matrix, k)
    known = coder.codes(matrix)
    assert len(np.unique(known)) == len(known)
    table = SwapTable(walker.geo)
    perms = [list(range(k))[::-1], [1, 0] + list(range(2, k))]
    for perm in perms:
        moved = permute_matrix(matrix, k, walker.slots, walker.slot_index, perm, table)
        assert [tuple(r) for r in moved.tolist()] == [walker.permute_key(key, perm) for key in space.keys]
        ids = SortedCodes(known).positions(coder.codes(moved))
        assert [space.keys[i] for i in ids.tolist()] == [walker.permute_key(key, perm) for key in space.keys]


def test_sorted_codes_refuse_a_missing_key():
    known = SortedCodes(np.array([5, 1, 9], dtype=np.int64))
    assert known.positions(np.array([9, 5], dtype=np.int64)).tolist() == [2, 0]
    with pytest.raises(KeyError):
        known.positions(np.array([4], dtype=np.int64))
    with pytest.raises(KeyError):
        known.positions(np.array([10], dtype=np.int64))


def test_sorted_search_is_searchsorted():
    """Queries out of order, repeated, missing, past both ends, as one- and two-word codes: each gets
    the position ``np.searchsorted`` gives it, in the queries' own order."""
    rng = np.random.default_rng(7)
    table = np.unique(rng.integers(0, 1000, 400))
    queries = rng.integers(-10, 1010, 5000)
    assert sorted_search(table, queries).tolist() == np.searchsorted(table, queries).tolist()
    words = np.dtype((np.void, 16))
    table = np.unique(np.ascontiguousarray(rng.integers(0, 6, (200, 2))).view(words).ravel())
    queries = np.ascontiguousarray(rng.integers(0, 7, (3000, 2))).view(words).ravel()
    assert sorted_search(table, queries).tolist() == np.searchsorted(table, queries).tolist()
    assert sorted_search(table, queries[:1]).tolist() == np.searchsorted(table, queries[:1]).tolist()


@pytest.mark.parametrize("polygon, k", [(LSHAPE, 3), (UPOLY, 3), (fig("fig1b"), 3)])
def test_pair_facts_equal_state_labeler(polygon, k, monkeypatch):
    """The table's pair facts of every pair cell of a walk (floats where certified, else exact
    ranks; and all by ranks) equal ``StateLabeler._pair`` and ``order_code`` of its arcs."""
    from lts2smv.abstraction import pairtable
    from lts2smv.abstraction.coverarray import order_code
    from lts2smv.abstraction.labels import StateLabeler

    _, ev = spread_system(polygon, k)
    space = Walker(ev, k).run()
    labeler = StateLabeler(ev, k)
    points, want = {}, []
    for key, w in zip(space.keys, space.witness):
        for p, (i, j) in enumerate([(0, 1), (0, 2), (1, 2)]):
            points.setdefault((key[i], key[j], key[k + p]), (key[i], w[i], key[j], w[j]))
    points = list(points.values())
    for a, t, b, s in points:
        see, meet = labeler._pair(a, b, None, t, s)  # key None: no cache, computed from these arcs
        labeler._pairs.clear()
        arcs_a, arcs_b = labeler._arcs(a, t), labeler._arcs(b, s)
        want.append((see, meet, {(x, y): order_code(arcs_a[x], arcs_b[y]) for x, y in meet}))
    most = max(len(p) for p in ev.pockets)
    ranked = []
    real_ranks, real_facts = pairtable._ranks, pairtable._facts
    monkeypatch.setattr(pairtable, "_ranks", lambda *a: ranked.append(a) or real_ranks(*a))
    for force in (False, True):  # True: no float sign is taken as certified, every pair by ranks
        def facts(*a, calls=[]):
            see, meets, codes, sure = real_facts(*a)
            calls.append(1)
            return see, meets, codes, sure & (not (force and len(calls) == 1))
        monkeypatch.setattr(pairtable, "_facts", facts)
        ranked.clear()
        see, meets, codes = pairtable.pair_facts(labeler, points, most)
        for c, (s, meet, code) in enumerate(want):
            assert see[c] == s
            assert {tuple(x) for x in np.argwhere(meets[c]).tolist()} == meet
            assert {xy: int(codes[c][xy]) for xy in meet} == code and (codes[c] >= 0).sum() == len(meet)
        assert len(ranked) == len(points) if force else len(ranked) < len(points)
    assert len({w[0] for w in want}) == 2 and len({len(w[1]) for w in want}) > 1  # not all alike
