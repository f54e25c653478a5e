"""Python's cyclic garbage collector paused over work that makes millions of objects and no cycles.

The walks, the shard files' records and the refined tail build dicts, tuples and Fractions by the
million and keep them; every full collection traverses all of them again, so the collector's cost
grows with the heap and frees nothing (docs/scale.md: a plain shard of (d), k = 4, 17 % faster
paused, with the same peak memory). Nested and threaded uses share one pause; the collector is
switched on again, if it was on, when the last one ends, with the objects made meanwhile moved to
the oldest generation first: else the first allocation after would traverse them all as young ones
(a plain shard of (d), k = 4: about a second).
"""
from __future__ import annotations

import gc
import threading
from contextlib import contextmanager
from typing import Iterator

_lock = threading.Lock()
_depth = 0
_resume = False  # whether the collector was on when the outermost pause began


@contextmanager
def paused() -> Iterator[None]:
    """The collector off inside the block (and inside any block nested in it, in any thread)."""
    global _depth, _resume
    with _lock:
        if _depth == 0:
            _resume = gc.isenabled()
            gc.disable()
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0 and _resume:
                gc.freeze()  # every tracked object to the permanent generation, then all to the oldest
                gc.unfreeze()
                gc.enable()
