"""Transition certificates: for every transition, one exact configuration and the crossing.

A certificate of (s, ri_dir, s') is a configuration in s (every robot's interval and edge
parameter) and the boundary point where robot ri, moving in direction dir from there with
the others fixed, leaves s; just past that point the sequence is s'. The walker knows both:
the sample of the arc it stands on and the cut between that arc and the next.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Callable, Sequence

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.geometry.exact import format_number

Config = tuple[tuple[int, Fraction], ...]  # (interval, parameter) per robot
Crossing = tuple[int, Fraction]  # (edge, parameter in [0, 1])
Record = tuple[Config, Crossing]


class Recorder:
    """Keeps the first certificate found for each raw transition (src, action, dst) of a walk."""

    def __init__(self) -> None:
        self.found: dict[tuple[int, int, int], Record] = {}

    def link(self, m: int, intervals: Sequence[int], params: Sequence[Fraction], x: int, y: int,
             before: tuple[int, Fraction], after: tuple[int, Fraction], crossing: Crossing) -> None:
        """Robot m's arc x (sample ``before``) is followed clockwise by arc y (sample ``after``)."""
        found = self.found
        cw = (x, 2 * m, y)
        if cw not in found:
            found[cw] = (_config(intervals, params, m, before), crossing)
        ccw = (y, 2 * m + 1, x)
        if ccw not in found:
            found[ccw] = (_config(intervals, params, m, after), crossing)

    def add_permuted(self, k: int, m: int, mapped: np.ndarray) -> None:
        """Certificates of robot m's moves: robot 0's, with the roles of robots 0 and m exchanged."""
        found = self.found
        mine = [(key, rec) for key, rec in found.items() if key[1] < 2]
        for (x, a, y), (config, crossing) in mine:
            key = (int(mapped[x]), a + 2 * m, int(mapped[y]))
            if key not in found:
                swapped = list(config)
                swapped[0], swapped[m] = swapped[m], swapped[0]
                found[key] = (tuple(swapped), crossing)


def _config(intervals: Sequence[int], params: Sequence[Fraction], m: int, mover: tuple[int, Fraction]) -> Config:
    out = list(zip(intervals, params))
    out[m] = mover
    return tuple(out)


def point_strings(ev: Events, edge: int, t: Fraction) -> tuple[str, str]:
    p = ev.point_at(edge, t)
    return (format_number(p.x), format_number(p.y))


def point_texts(ev: Events) -> Callable[[int, Fraction], tuple[str, str]]:
    """``point_strings`` with one shared result per distinct (edge, parameter): walks reuse few points."""
    cache: dict[tuple[int, Fraction], tuple[str, str]] = {}

    def point(edge: int, t: Fraction) -> tuple[str, str]:
        key = (edge, t)
        hit = cache.get(key)
        if hit is None:
            hit = cache[key] = point_strings(ev, edge, t)
        return hit

    return point


def for_rows(ev: Events, recorder: Recorder, rows: np.ndarray, old_of: Sequence[int], idle: int) -> tuple:
    """Certificates aligned with the LTS's transition rows (new ids); None for ``idle`` loops.

    Each is ``(robots, crossing)``: the robots' exact coordinates and the crossing point, as strings.
    """
    out = []
    found = recorder.found
    point = point_texts(ev)
    for src, act, dst in rows.tolist():
        if act == idle:
            out.append(None)
            continue
        config, (edge, u) = found[(old_of[src], act, old_of[dst])]
        out.append((tuple(point(ev.intervals[a].edge, t) for a, t in config), point(edge, u)))
    return tuple(out)
