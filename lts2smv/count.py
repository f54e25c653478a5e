"""Counting the states of the free system without building its transitions.

Robot 0 walks from a sample of every cell of the others' arrangement; intervals of robot 0
that can meet none of the others add exactly one state per state of the others, so only the
intervals where robot 0 meets someone are enumerated.
"""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from typing import Callable

from .errors import InputError
from .events import Events
from .statespace import Walker

_worker: Walker | None = None


def _init(ev: Events, k: int) -> None:
    global _worker
    _worker = Walker(ev, k)


def _count(b: int) -> int:
    assert _worker is not None
    return _worker.count_with_first_other_in(b)


def count_states(ev: Events, k: int, workers: int = 1, progress: Callable[[int], None] | None = None) -> int:
    """Number of states of k labelled robots."""
    m = len(ev.events)
    if k == 1:
        return m
    if k > 4:
        raise InputError(f"-k {k}: exact counting is implemented for 1 to 4 robots")
    if workers <= 1:
        walker = Walker(ev, k)
        total = 0
        for b in range(m):
            total += walker.count_with_first_other_in(b)
            if progress:
                progress(1)
        return total
    total = 0
    with ProcessPoolExecutor(max_workers=workers, initializer=_init, initargs=(ev, k)) as pool:
        for n in pool.map(_count, range(m)):
            total += n
            if progress:
                progress(1)
    return total
