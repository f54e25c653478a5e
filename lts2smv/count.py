"""Counting the states of the free system without building its transitions."""
from __future__ import annotations

from .errors import InputError
from .events import Events
from .statespace import Walker


def count_states(ev: Events, k: int) -> int:
    """Number of states of k labelled robots (one walking robot visits every state)."""
    if k == 1:
        return len(ev.events)
    if k > 3:
        raise InputError(f"-k {k}: exact counting is implemented for 1 to 3 robots")
    return len(Walker(ev, k).run(movers=[0]).keys)
