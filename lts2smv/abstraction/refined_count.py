"""``count --refined``: the number of sequences and of refined states of the free system.

Refined states need the split triples of every plain state and the refined pieces of the walks,
so unlike ``count_states`` (clusters, no walks) this walks the whole free system once, as
``build`` does, and costs about as much.
"""
from __future__ import annotations

from lts2smv.abstraction.count import count_states
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.refined_walks import refined_state_count, refined_walk
from lts2smv.errors import InputError


def count_refined(ev: Events, k: int, progress=None) -> tuple[int, int]:
    """(sequences, refined states) of k <= 4 robots; with fewer than three they are equal."""
    if k < 3:
        n = count_states(ev, k)
        return n, n
    if k > 4:
        raise InputError(f"-k {k}: refined states are counted for 1 to 4 robots")
    walker, rec = refined_walk(ev, k, progress=progress)
    plain = len(walker.space.keys)
    return plain, refined_state_count(rec, plain)
