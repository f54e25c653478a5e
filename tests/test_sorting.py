"""unique_sorted gives what np.unique gives, on every shape the callers pass."""
import numpy as np
import pytest

from lts2smv.sorting import unique_sorted


@pytest.mark.parametrize("size", [0, 1, 2, 7, 1000])
@pytest.mark.parametrize("dtype", [np.int32, np.int64, np.uint8])
def test_equals_np_unique(size, dtype):
    rng = np.random.default_rng(size)
    values = rng.integers(0, 50, size=size).astype(dtype)
    got = unique_sorted(values)
    assert got.dtype == values.dtype
    assert np.array_equal(got, np.unique(values))


def test_hand_case_and_2d_input():
    assert unique_sorted(np.array([[3, 1], [3, 2]])).tolist() == [1, 2, 3]
    assert unique_sorted([5, 5, 5]).tolist() == [5]
