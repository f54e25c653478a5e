"""Covering of many states at once (``coverarray``) against ``StateLabeler`` state by state.

The labels of ``label_matrix`` (whose covering now comes from triple verdicts per distinct
window situation and a certified float sign of D) must equal ``build._label_rows`` (the
per-state ``StateLabeler.labels``) on every state of small systems and on sampled states of
the Table 1 systems, unsure windows included.
"""
from __future__ import annotations

import json
from fractions import Fraction
from itertools import product
from pathlib import Path

import numpy as np
import pytest

from lts2smv.abstraction import build, coverarray
from lts2smv.abstraction.coverarray import WindowLines, choice_table
from lts2smv.abstraction.keyarray import key_matrix
from lts2smv.abstraction.labelarray import label_matrix
from lts2smv.abstraction.labels import _det3, _window_line, three_choices
from lts2smv.abstraction.statespace import Walker
from spread_systems import spread_system

ROOT = Path(__file__).resolve().parents[2]
SPIKE = [[0, 0], [8, 0], [8, 6], [5, 6], [4, 2], [3, 6], [0, 6]]


def polygon(path: str):
    return json.loads((ROOT / path).read_text())["polygon"]


def same_as_per_state(ev, k, space, rows) -> tuple[np.ndarray, list]:
    """label_matrix on the states ``rows`` of ``space`` equals the per-state labels; returns them."""
    order = np.asarray(rows, dtype=np.int64)
    slow, slow_unsure = build._label_rows((space, ev, k, order), (0, len(order)))
    matrix = key_matrix([space.keys[o] for o in order.tolist()], len(space.keys[0]))
    fast, fast_unsure = label_matrix(ev, k, matrix, lambda r: space.witness[int(order[r])])
    assert np.array_equal(fast, slow)
    assert fast_unsure == slow_unsure
    return fast, fast_unsure


def _every_state(path, k: int, most: int | None = None):
    _, ev = spread_system(polygon(path) if isinstance(path, str) else path, k)
    space = Walker(ev, k).run()
    rows = np.random.default_rng(k).permutation(len(space.keys))[:most]
    fast, unsure = same_as_per_state(ev, k, space, rows)
    covering = fast[:, 1]
    assert covering.any() and not covering.all()  # both values occur: the comparison is not vacuous
    return unsure


@pytest.mark.parametrize("path, k, most", [("examples/twisted_star4.json", 3, None), ("examples/twisted_star4.json", 4, 20_000),
                                           (SPIKE, 3, None), (SPIKE, 4, None)])
def test_every_state_equals_state_labeler(path, k, most):
    """(The Lemma 1 example with its unsure states and the L-shape: ``test_arrays``.)"""
    _every_state(path, k, most)


@pytest.mark.slow
@pytest.mark.parametrize("path, k", [("examples/twisted_star4.json", 4), ("examples/ushape.json", 4)])
def test_every_state_of_four_robot_systems_equals_state_labeler(path, k):
    _every_state(path, k)


def test_slices_give_the_same_rows(monkeypatch):
    """Slices of fewer states (halved when their choices are many; caches shared across them)
    give the rows and unsure list of one slice."""
    _, ev = spread_system(polygon("examples/lemma1_counterexample.json"), 3)
    space = Walker(ev, 3).run()
    matrix = key_matrix(space.keys, len(space.keys[0]))
    whole, whole_unsure = label_matrix(ev, 3, matrix, lambda r: space.witness[r])
    calls = []
    real = coverarray.CoverArrays._evaluate  # once per slice, and again per half of a slice with too many choices
    monkeypatch.setattr(coverarray.CoverArrays, "_evaluate", lambda self, rows: calls.append(len(rows)) or real(self, rows))
    monkeypatch.setattr(coverarray, "ROWS", 20_000)
    monkeypatch.setattr(coverarray, "CHOICES", 20_000)
    split, split_unsure = label_matrix(ev, 3, matrix, lambda r: space.witness[r])
    assert len(calls) > 4 and min(calls) < max(calls)  # several slices, some of them halved
    assert np.array_equal(split, whole)
    assert split_unsure == whole_unsure and whole_unsure


def _grids(sets, most: int):
    masks = np.zeros((len(sets), most, most), dtype=bool)
    ranks = np.full((len(sets), most, most), -1, dtype=np.int64)
    for s, meet in enumerate(sets):
        for n, (x, y) in enumerate(meet):
            masks[s, x, y], ranks[s, x, y] = True, n
    return masks, ranks


@pytest.mark.parametrize("k", [3, 4])
def test_choice_table_is_the_search_order(k, monkeypatch):
    """The choices of each kind: ``three_choices``'s list (three robots) or the pairwise meeting
    choices in lexicographic order (four: the depth-first search's), in blocks of few kinds too."""
    rng = np.random.default_rng(3)
    slots = [(i, j) for i in range(k) for j in range(i + 1, k)]
    sets = list({frozenset((x, y) for x in range(3) for y in range(3) if rng.random() < 0.6) for _ in range(40)})
    masks, ranks = _grids(sets, 3)
    kinds = rng.integers(0, len(sets), (60, len(slots)))
    for cells in (coverarray.CHOICE_CELLS, 100):
        monkeypatch.setattr(coverarray, "CHOICE_CELLS", cells)
        table, counts = choice_table(k, masks, ranks, kinds)
        want = []
        for kind in kinds.tolist():
            meets = [sets[c] for c in kind]
            if k == 3:
                want.append(three_choices(*meets))
            else:
                want.append([c for c in product(range(3), repeat=k) if all((c[i], c[j]) in meets[p] for p, (i, j) in enumerate(slots))])
        assert counts.tolist() == [len(w) for w in want] and 0 in counts and max(counts) > 1
        assert k > 3 or any(w != sorted(w) for w in want)  # the sets' iteration order is not the lexicographic one
        assert [tuple(c) for c in table.tolist()] == [c for w in want for c in w]


@pytest.mark.parametrize("path", ["benchmarks/polygons/fig1a.json", "examples/twisted_star4.json"])
def test_float_sign_of_d_is_exact_where_certified(path):
    """Every certified sign of D at random parameters of random window triples is the exact sign."""
    _, ev = spread_system(polygon(path), 3)
    lines = WindowLines(ev)
    windows = [(a, x) for a, pockets in enumerate(ev.pockets) for x in range(len(pockets))]
    rng = np.random.default_rng(1)
    picked = [windows[i] for i in rng.integers(0, len(windows), (400, 3)).reshape(-1)]
    params = [Fraction(int(rng.integers(1, 999)), 1000) * (ev.intervals[a].hi - ev.intervals[a].lo) + ev.intervals[a].lo
              for a, _ in picked]
    wins = [np.array([lines.base[a] + x for a, x in picked[n::3]]) for n in range(3)]
    t = np.array([float(v) for v in params]).reshape(-1, 3)
    got = lines.signs(wins, t)
    exact = []
    for i in range(0, len(picked), 3):
        d = _det3(*(_window_line(ev, a, x, params[i + n]) for n, (a, x) in enumerate(picked[i:i + 3])))
        exact.append((d > 0) - (d < 0))
    exact = np.array(exact)
    certified = got != 0
    assert certified.mean() > 0.5 and np.array_equal(got[certified], exact[certified])
    assert (exact[~certified] == 0).sum() == (exact == 0).sum() > 0  # exact zeros are never given a sign


def test_float_sign_abstains_where_windows_are_concurrent():
    """Hand case: every window of the L-shape passes through its one reflex vertex, so D = 0
    at every parameter, and the float sign must never claim a sign."""
    _, ev = spread_system([[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]], 3)
    assert len(ev.reflex) == 1 and {p.pivot for pockets in ev.pockets for p in pockets} == set(ev.reflex)
    lines = WindowLines(ev)
    rng = np.random.default_rng(2)
    wins = [rng.integers(0, lines.count, 500) for _ in range(3)]
    assert not lines.signs(wins, rng.random((500, 3))).any()


def _table1_sample(name: str, k: int, n: int = 20_000):
    _, ev = spread_system(polygon(f"benchmarks/polygons/{name}.json"), k)
    space = Walker(ev, k).run()
    rows = np.random.default_rng(7).choice(len(space.keys), size=min(n, len(space.keys)), replace=False)
    return same_as_per_state(ev, k, space, rows)


@pytest.mark.slow
@pytest.mark.parametrize("name, k", [("fig1a", 3), ("fig1b", 4), ("fig1d", 3)])
def test_table1_sampled_states_equal_state_labeler(name, k):
    fast, _ = _table1_sample(name, k)
    assert len({row.tobytes() for row in fast}) > 2
    if name != "fig1a":  # (a) with three robots: about 90 of its 2.7 million states are covering
        assert fast[:, 1].any() and not fast[:, 1].all()


def test_corner_signs_in_integers_equal_concurrency_can_change():
    """``WindowLines.can_turn_exactly`` (integers) and the float ``can_turn`` where it is certified
    equal ``StateLabeler.concurrency_can_change`` (rationals) on random window triples."""
    from lts2smv.abstraction.labels import StateLabeler

    _, ev = spread_system(polygon("examples/twisted_star4.json"), 3)
    lines, labeler = WindowLines(ev), StateLabeler(ev, 3)
    windows = [(a, x) for a, pockets in enumerate(ev.pockets) for x in range(len(pockets))]
    rng = np.random.default_rng(5)
    trios = [[windows[i] for i in rng.integers(0, len(windows), 3)] for _ in range(300)]
    ids = [[int(lines.base[a] + x) for a, x in trio] for trio in trios]
    floats = lines.can_turn([np.array([t[n] for t in ids]) for n in range(3)])
    seen = set()
    for trio, w, f in zip(trios, ids, floats):
        want = labeler.concurrency_can_change([a for a, _ in trio], [x for _, x in trio])
        assert lines.can_turn_exactly(w) == want
        assert f is None or f == want
        seen.add((want, f is None))
    assert {w for w, _ in seen} == {True, False} and {u for _, u in seen} == {True, False}  # both kinds, both paths


def test_open_choices_are_the_same_when_slices_are_halved(monkeypatch):
    """open_choices through halved slices (few choices allowed at once) equals one pass, and its
    rows with open choices are exactly label_matrix's unsure rows."""
    from lts2smv.abstraction.labelarray import open_choices

    _, ev = spread_system(polygon("examples/lemma1_counterexample.json"), 3)
    space = Walker(ev, 3).run()
    matrix = key_matrix(space.keys, len(space.keys[0]))
    whole = open_choices(ev, 3, matrix, lambda r: space.witness[r])
    _, unsure = label_matrix(ev, 3, matrix, lambda r: space.witness[r])
    assert {r for r, c in enumerate(whole) if c} == {r for r, _ in unsure} != set()
    monkeypatch.setattr(coverarray, "ROWS", 20_000)
    monkeypatch.setattr(coverarray, "CHOICES", 20_000)
    assert open_choices(ev, 3, matrix, lambda r: space.witness[r]) == whole
