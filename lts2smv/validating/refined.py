"""Refined states for validate: the ``[r1>p9 r2>p6 r3>p3: +]`` tokens, decided independently.

A refined state's sequence ends with one bracket per split window triple: ``+`` when the small
triangle of the three windows lies in all three pockets (nobody sees it), ``-`` when it lies in
none. Here the value is recomputed from validate's own windows (``Boundary.chords``): the
triangle's vertices are the pairwise crossings of the three window segments, and its centroid is
tested against each window's pocket side.
"""
from __future__ import annotations

import re
from typing import Sequence

from lts2smv.geometry.predicates import Point, cross, dot
from lts2smv.validating.geometry import Boundary, NonGeneric, Spot

_BRACKET = re.compile(r"^\[((?:[A-Za-z][A-Za-z0-9_]*>p\d+ ?)+): [+-]\]$")

Windows = tuple[tuple[str, int], ...]  # (robot name, 0-based pivot) per window


def is_bracket(token: str) -> bool:
    return token.startswith("[")


def windows_of(token: str) -> Windows:
    """The windows named by a bracket token (ValueError when it is not one)."""
    m = _BRACKET.match(token)
    if m is None:
        raise ValueError(f"not a refinement token: {token!r}")
    out = []
    for w in m.group(1).split():
        name, pivot = w.split(">p")
        out.append((name, int(pivot) - 1))
    return tuple(out)


def split_sequence(sequence: Sequence[str]) -> tuple[tuple[str, ...], tuple[Windows, ...]]:
    """The plain sequence and the window triples of its brackets."""
    plain = tuple(t for t in sequence if not is_bracket(t))
    return plain, tuple(windows_of(t) for t in sequence if is_bracket(t))


def _crossing(c, d) -> Point | None:
    """The crossing of two window segments (strictly inside both), or None."""
    r, s = c.b - c.a, d.b - d.a
    den = cross(r, s)
    if den == 0:
        return None
    u = cross(d.a - c.a, s) / den
    v = cross(d.a - c.a, r) / den
    if not (0 < u < 1 and 0 < v < 1):
        return None
    return Point(c.a.x + r.x * u, c.a.y + r.y * u)


def bracket(geo: Boundary, spots: Sequence[Spot], names: Sequence[str], windows: Windows, chords: Sequence | None = None) -> str:
    """The bracket token of a triple at a configuration; raises NonGeneric when the windows are concurrent.

    ``?`` instead of ``+``/``-`` when the triple is not three pairwise crossing windows with the
    triangle in all or none of the pockets (no refined state of the LTS can match it then).
    ``chords`` are the robots' windows at ``spots`` when the caller has them already.
    """
    if chords is None:
        chords = geo.chords(spots)
    text = " ".join(f"{n}>p{j + 1}" for n, j in windows)
    picked = []
    for name, j in windows:
        r = names.index(name)
        found = [c for c in chords if c.robot == r and c.pivot == j]
        if len(found) != 1:
            return f"[{text}: ?]"
        picked.append(found[0])
    a, b, c = picked
    xs = [_crossing(a, b), _crossing(b, c), _crossing(c, a)]
    if any(x is None for x in xs):
        return f"[{text}: ?]"
    if xs[0] == xs[1]:
        raise NonGeneric(f"the windows {text} are concurrent")
    g = Point(sum(x.x for x in xs) / 3, sum(x.y for x in xs) / 3)
    inside = sum(1 for ch in picked if dot(ch.normal, g - ch.a) > 0)
    return f"[{text}: {'+' if inside == 3 else '-' if inside == 0 else '?'}]"


def refinements(sequences: Sequence[Sequence[str]]) -> dict[tuple[str, ...], tuple[Windows, ...]]:
    """Plain sequence -> the window triples its refined states list (one set per plain sequence)."""
    out: dict[tuple[str, ...], tuple[Windows, ...]] = {}
    for seq in sequences:
        if any(is_bracket(t) for t in seq):
            plain, triples = split_sequence(seq)
            out.setdefault(plain, triples)
    return out
