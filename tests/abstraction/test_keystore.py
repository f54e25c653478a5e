"""The packed key store (``space.KeyStore``): keys of every width round-trip, and ``extend`` adds
a matrix of keys as ``add`` adds them one by one."""
from __future__ import annotations

import random

import numpy as np
import pytest

from lts2smv.abstraction.space import KeyStore


@pytest.mark.parametrize("largest", [200, 60_000, 3_000_000])
def test_keys_round_trip_at_every_width(largest):
    """One, two and four bytes per value: ``key`` and ``matrix`` give back what was added."""
    rnd = random.Random(largest)
    store = KeyStore(5, largest)
    keys = list(dict.fromkeys(tuple(rnd.randint(0, largest) for _ in range(5)) for _ in range(300)))
    ids = [store.add(k) for k in keys]
    assert ids == [(i, True) for i in range(len(keys))]
    assert [store.key(i) for i in range(len(keys))] == keys
    assert store.matrix().tolist() == [list(k) for k in keys]
    assert store.add(keys[7]) == (7, False)


@pytest.mark.parametrize("largest", [200, 60_000, 3_000_000])
def test_extend_is_add_row_by_row(largest):
    rnd = random.Random(largest + 1)
    keys = list(dict.fromkeys(tuple(rnd.randint(0, largest) for _ in range(4)) for _ in range(500)))
    one, many = KeyStore(4, largest), KeyStore(4, largest)
    for k in keys[:100]:
        one.add(k)
        many.add(k)
    for k in keys[100:]:
        one.add(k)
    many.extend(np.array(keys[100:], np.int64))
    assert many.records == one.records and many.ids == one.ids
    assert [many.key(i) for i in range(len(keys))] == keys


def test_extend_refuses_a_repeated_key_and_adds_nothing():
    store = KeyStore(2, 10)
    store.add((1, 2))
    for bad in ([[3, 4], [1, 2]], [[5, 6], [5, 6]], [[3, 256]], [[-1, 0]], [[1, 2, 3]]):
        with pytest.raises(ValueError):
            store.extend(np.array(bad, np.int64))
    assert len(store) == 1 and bytes(store.records) == bytes([1, 2])
