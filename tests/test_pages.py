"""Letting go of a memory-mapped array's pages keeps its data and frees the process's memory."""
from __future__ import annotations

import sys
import tempfile

import numpy as np
import pytest

from lts2smv.pages import release, shared_map
from lts2smv.workers import Background


def _resident_file_kib() -> int:
    with open("/proc/self/status") as handle:
        return next(int(line.split()[1]) for line in handle if line.startswith("RssFile"))


def _mapped(n: int, mode: str = "r+"):
    handle = tempfile.TemporaryFile()
    handle.truncate(8 * n)
    return handle, np.memmap(handle, dtype=np.int64, mode=mode, shape=(n,))


def test_released_blocks_keep_their_values():
    n = 3_000_001  # not a whole number of pages: the partial pages at the ends stay
    handle, a = _mapped(n)
    expect = np.arange(n, dtype=np.int64) * 7 - 5
    for lo in range(0, n, 100_003):
        a[lo:lo + 100_003] = expect[lo:lo + 100_003]
        release(a[lo:lo + 100_003])
    release(np.asarray(a)[10:])  # a plain view of the map is found through its base
    assert np.array_equal(a, expect)
    again = np.memmap(handle, dtype=np.int64, mode="r", shape=(n,))
    assert np.array_equal(again, expect)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the resident file pages from /proc/self/status (Linux)")
def test_release_gives_the_pages_back():
    n = 8 << 20  # 64 MiB
    _handle, a = _mapped(n)
    a[:] = 1
    before = _resident_file_kib()
    release(a)
    assert before - _resident_file_kib() > 60 * 1024
    assert int(a.sum()) == n


def test_private_maps_and_plain_arrays_are_left_alone():
    _handle, a = _mapped(1 << 16, "c")  # copy-on-write: dropping its pages would lose the writes
    a[:] = 3
    assert shared_map(a) is None
    release(a)
    assert int(a.sum()) == 3 << 16
    b = np.full(1 << 16, 4, np.int64)
    release(b)
    assert int(b.sum()) == 4 << 16


def _square(context, task):
    return context * task * task


def test_background_task_forked_or_inline_gives_the_same_value():
    assert Background(_square, 7, 2).result() == Background(_square, 7, 2, fork=False).result() == 98


def _fails(context, task):
    raise ValueError(f"no {task}")


def test_background_task_error_reaches_the_caller():
    with pytest.raises(ValueError, match="no 3"):
        Background(_fails, 3, None).result()
