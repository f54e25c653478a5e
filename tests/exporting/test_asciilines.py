"""ascii_lines against Python's own formatting, on edge values and random rows."""
import numpy as np
import pytest

from lts2smv.exporting.asciilines import ascii_lines, decimal_digits


def test_lines_equal_python_formatting():
    rng = np.random.default_rng(3)
    edges = np.array([0, 1, 9, 10, 99, 100, 101, 999_999, 10**9, 2**40 + 7], dtype=np.int64)
    a = np.concatenate([edges, rng.integers(0, 10**12, 500)])
    b = np.concatenate([edges[::-1], rng.integers(0, 20, 500)])
    words = np.array([b"r1_cw", b"r12_ccw", b"x"], dtype="S")[rng.integers(0, 3, len(a))]
    got = ascii_lines([a, b" ", b, b" 1 ", words, b"\n"])
    want = "".join(f"{x} {y} 1 {w.decode()}\n" for x, y, w in zip(a.tolist(), b.tolist(), words))
    assert got == want


def test_single_column_and_empty():
    assert ascii_lines([np.array([0, 0, 7]), b"\n"]) == "0\n0\n7\n"
    assert ascii_lines([np.zeros(0, np.int64), b"\n"]) == ""
    assert decimal_digits(np.array([5, 123])).tolist() == [[0, 0, ord("5")], [ord("1"), ord("2"), ord("3")]]


def test_negative_values_are_refused():
    with pytest.raises(ValueError, match="negative"):
        decimal_digits(np.array([3, -1]))
