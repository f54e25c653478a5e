"""The clockwise sequence of a configuration: fixed points, robots and robot projections."""
from __future__ import annotations

from fractions import Fraction
from typing import Sequence

from lts2smv.abstraction.events import Events


def configuration_sequence(ev: Events, names: Sequence[str], intervals: Sequence[int], params: Sequence[Fraction]) -> tuple[str, ...]:
    """Tokens in clockwise order from p1 (structural robot projections are the fixed point)."""
    items: list[tuple[Fraction, str]] = [(f.pos[0] + f.pos[1], f.token) for f in ev.fixed]
    for name, a, t in zip(names, intervals, params):
        for mv in ev.movers[a]:
            items.append((mv.edge + mv.map(t), name + mv.suffix))
    items.sort()
    return tuple(token for _, token in items)
