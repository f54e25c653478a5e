"""The layered, array-based search numbers states exactly as the one-state-at-a-time queue does."""
from __future__ import annotations

import numpy as np
import pytest

from lts2smv.abstraction.build import _bfs
from lts2smv.abstraction.reach import reachable


def random_rows(seed: int, count: int, acts: int, per: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    src = np.repeat(np.arange(count), per)
    rows = np.stack([src, rng.integers(0, acts, len(src)), rng.integers(0, count, len(src))], axis=1)
    rows = np.unique(rows, axis=0)  # sorted, distinct
    return rows


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("mask", [(True, True, True, True), (True, False, True, False), (False, True, False, False)])
def test_reachable_equals_the_queue(seed, mask):
    count = 300
    rows = random_rows(seed, count, 4, 2 if seed % 2 else 3)
    ok = np.array(mask)
    start = seed * 7 % count
    order, trans, dead = reachable(start, rows, count, ok)
    offsets = np.searchsorted(rows[:, 0], np.arange(count + 1))
    ref_order, kept = _bfs(start, rows, offsets, lambda s, mine: mine[ok[mine[:, 1]]])
    assert order.tolist() == ref_order.tolist()
    new_id = {int(old): i for i, old in enumerate(ref_order)}
    ref = sorted((i, int(a), new_id[int(d)]) for i, m in enumerate(kept) for _, a, d in m.tolist())
    assert sorted(map(tuple, trans.tolist())) == ref
    assert dead.tolist() == [len(m) == 0 for m in kept]
    if all(mask):
        assert len(order) > 100  # the full graph is mostly reachable: a real test of the order


def test_rows_sorted_in_place_equal_the_lts_order():
    from lts2smv.abstraction.reach import sort_rows_in_place
    from lts2smv.lts import LTS

    rng = np.random.default_rng(3)
    for n in (0, 1, 7, 5000):
        rows = rng.integers(0, 40, (n, 3)).astype(np.int64)
        rows = np.concatenate([rows, rows[: n // 3]])  # repeats to drop
        want = LTS.sorted_rows(rows.copy())
        got = sort_rows_in_place(rows.copy())
        assert np.array_equal(got, want)
        if n > 7:
            assert len(got) < len(rows)
