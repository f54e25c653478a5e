"""Text lines made from integer columns in numpy, for the explicit files of millions of rows.

A row's line is its fields in order: decimal integers (non-negative) and fixed or per-row byte
strings. Each field is a block of NUL-padded ASCII columns; the block of all fields is read row
by row with the NULs dropped, so a line is exactly its fields' text, without a Python loop.
"""
from __future__ import annotations

from typing import Sequence, Union

import numpy as np

Field = Union[np.ndarray, bytes]  # an int array (one value per row), an 'S' array (one text per row), or a constant


def decimal_digits(x: np.ndarray) -> np.ndarray:
    """The ASCII decimal digits of non-negative integers, one row each, NUL where a shorter number has none."""
    x = np.asarray(x, dtype=np.int64)
    if len(x) and int(x.min()) < 0:
        raise ValueError("decimal_digits: negative value")
    width = len(str(int(x.max(initial=0))))
    powers = 10 ** np.arange(width - 1, -1, -1, dtype=np.int64)
    digits = (x[:, None] // powers) % 10 + ord("0")
    leading = (x[:, None] < powers) & (powers > 1)  # zeros before the first digit (0 itself keeps one)
    return np.where(leading, 0, digits).astype(np.uint8)


def _block(field: Field, n: int) -> np.ndarray:
    if isinstance(field, bytes):
        return np.tile(np.frombuffer(field, np.uint8), (n, 1))
    if field.dtype.kind == "S":
        return np.ascontiguousarray(field).view(np.uint8).reshape(n, field.dtype.itemsize)
    return decimal_digits(field)


def ascii_lines(fields: Sequence[Field]) -> str:
    """The rows' lines, each the concatenation of its fields' texts (put ``b"\\n"`` last to end lines)."""
    lengths = [len(f) for f in fields if not isinstance(f, bytes)]
    if not lengths or not lengths[0]:
        return ""
    block = np.hstack([_block(f, lengths[0]) for f in fields])
    return block[block != 0].tobytes().decode("ascii")
