"""Resident pages of memory-mapped arrays handed back to the kernel once a pass is done with them.

A pass that writes or reads a big memory-mapped temporary array block by block would otherwise
keep every page it touched resident until the array is unmapped. For a shared file mapping
(``np.memmap`` modes ``r`` and ``r+``) ``MADV_DONTNEED`` only drops the process's page table
entries: the data stays in the file and the page cache and is read back on the next touch.
Private mappings (mode ``c``) and ordinary arrays are left alone, since there it would lose data.
"""
from __future__ import annotations

import mmap

import numpy as np


def shared_map(array: np.ndarray):
    """The shared file mapping an array (or a view of one) lies in, or None."""
    while array is not None and not isinstance(array, np.memmap):
        array = getattr(array, "base", None)
    mm = getattr(array, "_mmap", None)
    if mm is None or array.mode not in ("r", "r+") or not hasattr(mm, "madvise"):
        return None
    return mm


def release(array: np.ndarray) -> None:
    """Drop the whole pages inside a C-contiguous slice of a shared file mapping from this process's memory."""
    mm = shared_map(array)
    if mm is None or not array.nbytes or not array.flags.c_contiguous:
        return
    base = np.frombuffer(mm, np.uint8, count=1).__array_interface__["data"][0]
    lo = array.__array_interface__["data"][0] - base
    hi = lo + array.nbytes
    page = mmap.PAGESIZE
    lo, hi = -(-lo // page) * page, hi // page * page  # only pages wholly inside the slice
    if hi > lo:
        mm.madvise(mmap.MADV_DONTNEED, lo, hi - lo)
