"""The state budget of ``build``: the free system's exact state count, known before enumeration.

The count (lts2smv count's cluster machinery) bounds every policy's reachable LTS from above and
costs seconds where the enumeration costs minutes and gigabytes, so a too-large build is refused
up front with the number and the way to raise the limit.
"""
from __future__ import annotations

from lts2smv.errors import InputError
from lts2smv.abstraction.count import count_states
from lts2smv.system import MAX_ROBOTS
from lts2smv.workers import worker_count
from lts2smv.abstraction.events import Events

DEFAULT_MAX_STATES = 5_000_000
BYTES_PER_STATE = 240  # peak RSS of build per state: 608 MiB for 2.7 M states, (a) with three robots (docs/scale.md)


def check_state_budget(ev: Events, k: int, max_states: int, source: str) -> int | None:
    """The free system's state count, or None when not checked; InputError when over the budget."""
    if max_states <= 0 or not 1 <= k <= MAX_ROBOTS:
        return None
    states = count_states(ev, k, workers=worker_count())
    if states > max_states:
        need = states * BYTES_PER_STATE
        memory = f"{need / 1e9:.1f} GB" if need >= 1e9 else f"{need / 1e6:.0f} MB"
        raise InputError(
            f"{source}: the free system with {k} robots has {states} states (lts2smv count), more than --max-states {max_states}; "
            f"building may need about {memory}: raise the limit with --max-states {states} (0: no limit)"
        )
    return states
