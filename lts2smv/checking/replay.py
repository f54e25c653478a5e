"""Configurations along a path of an LTS in which only the acting robot ever moves.

Every state stores one witness configuration; drawing a counterexample from the witnesses
would make robots that stood still jump. Instead the first state's witness is kept and each
move is replayed exactly: the acting robot walks in its direction, the others standing where
they are, to the first point where the sequence changes.
"""
from __future__ import annotations

from bisect import bisect_left
from fractions import Fraction
from typing import Sequence

from lts2smv.abstraction.events import Events
from lts2smv.geometry.boundary import locate
from lts2smv.geometry.predicates import Point
from lts2smv.lts import LTS
from lts2smv.abstraction.sequence import configuration_sequence
from lts2smv.abstraction.statespace import Walker

Config = tuple[tuple[int, Fraction], ...]  # (interval, edge parameter) per robot


def witness_config(lts: LTS, ev: Events, state: int) -> Config | None:
    """The stored witness of ``state`` as intervals and edge parameters (None if it is not in that state)."""
    out = []
    for x, y in lts.witnesses[state]:
        try:
            edge, t = locate(Point(Fraction(x), Fraction(y)), ev.vertices)
        except ValueError:
            return None
        a = ev.interval_of((edge, t))
        if a is None:
            return None
        out.append((a, t))
    config = tuple(out)
    return config if _sequence(lts, ev, config) == tuple(lts.sequences[state]) else None


def first_exit(walker: Walker, config: Config, robot: int, clockwise: bool) -> Config | None:
    """Where ``robot`` is just after the first change of sequence in its direction (None if it stands on a cut)."""
    fixed = {o: c for o, c in enumerate(config) if o != robot}
    a, t = config[robot]
    count = len(walker.ev.intervals)
    cuts = walker.cut_points(robot, a, fixed)
    j = bisect_left(cuts, t)
    if j < len(cuts) and cuts[j] == t:
        return None
    j += 1 if clockwise else -1
    if not 0 <= j <= len(cuts):
        a = (a + (1 if clockwise else -1)) % count
        cuts = walker.cut_points(robot, a, fixed)
        j = 0 if clockwise else len(cuts)
    iv = walker.ev.intervals[a]
    bounds = [iv.lo, *cuts, iv.hi]
    moved = list(config)
    moved[robot] = (a, (bounds[j] + bounds[j + 1]) / 2)
    return tuple(moved)


def replay(lts: LTS, ev: Events, states: Sequence[int], actions: Sequence[str | None]) -> list[tuple[Point, ...]]:
    """Robot positions for each state of the path; ``actions[i]`` led to ``states[i]``.

    A move that the current positions cannot make (the transition came from another
    configuration of the same state) falls back to the next state's stored witness.
    """
    walker = Walker(ev, len(lts.names))
    moves = {f"{name}_{d}": (r, d == "cw") for r, name in enumerate(lts.names) for d in ("cw", "ccw")}

    def witness(state: int) -> tuple[Config | None, tuple[Point, ...]]:
        return witness_config(lts, ev, state), tuple(Point(Fraction(x), Fraction(y)) for x, y in lts.witnesses[state])

    config, points = witness(states[0])
    out = [points]
    for state, action in zip(states[1:], actions[1:]):
        moved = first_exit(walker, config, *moves[action]) if config is not None and action in moves else config
        if moved is not None and _sequence(lts, ev, moved) == tuple(lts.sequences[state]):
            config, points = moved, config_points(ev, moved)
        else:
            config, points = witness(state)
        out.append(points)
    return out


def _sequence(lts: LTS, ev: Events, config: Config) -> tuple[str, ...]:
    return configuration_sequence(ev, lts.names, [a for a, _ in config], [t for _, t in config])


def config_points(ev: Events, config: Config) -> tuple[Point, ...]:
    return tuple(ev.point_at(ev.intervals[a].edge, t) for a, t in config)
