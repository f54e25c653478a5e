"""Counting the states of the free system by connected clusters of robots.

Two robots interact only when their intervals are partners (some of their movers can meet).
The states with the robots in given intervals are then the product of the states of the
connected clusters, so with cumulants (Moebius inversion over set partitions, zero on every
disconnected tuple) count(k) is a sum over set partitions of products of K_j, the sum of the
cumulants of connected j-tuples. Only connected tuples are ever sampled.
"""
from __future__ import annotations

from math import factorial
from typing import Callable, Iterable, Sequence

from lts2smv.errors import InputError
from lts2smv.system import MAX_ROBOTS
from lts2smv.workers import run_chunks
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.statespace import Geometry, Walker

Tuple = tuple[int, ...]


def set_partitions(items: Sequence[int]) -> Iterable[list[Tuple]]:
    """Every partition of ``items`` into non-empty blocks."""
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for part in set_partitions(rest):
        yield [(first,), *part]
        for i in range(len(part)):
            yield [*part[:i], (first, *part[i]), *part[i + 1:]]


def arrangements(t: Tuple) -> int:
    """Number of distinct orderings of the multiset t."""
    n = factorial(len(t))
    for v in set(t):
        n //= factorial(t.count(v))
    return n


class ClusterCounter:
    """States of robots standing in given intervals, for connected and disconnected tuples."""

    def __init__(self, events: Events):
        self.ev = events
        self.geo = Geometry(events)
        self.partners = self.geo.partner_sets
        self._walkers = {k: Walker(events, k) for k in range(2, MAX_ROBOTS + 1)}
        self._connected: dict[Tuple, int] = {}

    def components(self, t: Tuple) -> list[Tuple]:
        """The connected clusters of the tuple (positions grouped by the partner graph)."""
        left = list(range(len(t)))
        out = []
        while left:
            group = [left.pop(0)]
            grew = True
            while grew:
                grew = False
                for i in list(left):
                    if any(t[i] in self.partners[t[j]] for j in group):
                        group.append(i)
                        left.remove(i)
                        grew = True
            out.append(tuple(sorted(t[i] for i in group)))
        return out

    def states(self, t: Tuple) -> int:
        """Number of states with the robots in the intervals t (in any order)."""
        n = 1
        for c in self.components(t):
            if len(c) > 1:
                n *= self.connected_states(c)
        return n

    def connected_states(self, t: Tuple) -> int:
        """States of a connected sorted tuple: robot 0 walks from a sample of every cell of the rest."""
        hit = self._connected.get(t)
        if hit is not None:
            return hit
        k = len(t)
        walker = self._walkers[k]
        walker.geo = self.geo.restricted(t)
        # The walking robot is the one with most partners in the tuple; the rest is sampled.
        w = max(range(k), key=lambda i: sum(t[j] in self.partners[t[i]] for j in range(k)))
        a, rest = t[w], t[:w] + t[w + 1:]
        if k == 2:
            samples = ((s,) for s in walker.samples_1d(rest[0]))
        elif k == 3:
            samples = walker.box_samples_2d(*rest)
        else:
            samples = walker.box_samples_3d(*rest)
        seen = set()
        for sample in samples:
            fixed = {o + 1: (b, s) for o, (b, s) in enumerate(zip(rest, sample))}
            base = walker.fixed_bits(0, fixed)
            for _, bits in walker.interval_arcs(0, a, fixed, base):
                seen.add(tuple(bits))
        self._connected[t] = len(seen)
        return len(seen)

    def cumulant(self, t: Tuple) -> int:
        """kappa(t) = sum over set partitions pi of mu(pi) * prod of states(block)."""
        total = 0
        for part in set_partitions(list(range(len(t)))):
            mu = (-1) ** (len(part) - 1) * factorial(len(part) - 1)
            prod = 1
            for block in part:
                prod *= self.states(tuple(sorted(t[i] for i in block)))
            total += mu * prod
        return total

    def connected_tuples(self, k: int) -> list[Tuple]:
        """Sorted tuples of k intervals whose partner graph is connected."""
        level = {(a,) for a in range(self.geo.m)}
        for _ in range(k - 1):
            level = {tuple(sorted((*t, b))) for t in level for a in set(t) for b in self.partners[a]}
        return sorted(level)


def _kappa_sum(counter: ClusterCounter, chunk: list[Tuple]) -> int:
    """Sum of the arranged cumulants of a chunk of connected tuples."""
    return sum(arrangements(t) * counter.cumulant(t) for t in chunk)


def count_states(ev: Events, k: int, workers: int = 1, progress: Callable[[int], None] | None = None) -> int:
    """Number of states of k labelled robots."""
    m = len(ev.events)
    if k == 1:
        return m
    if not 1 <= k <= MAX_ROBOTS:
        raise InputError(f"-k {k}: exact counting is implemented for 1 to {MAX_ROBOTS} robots")
    counter = ClusterCounter(ev)
    sums = {1: m}
    for j in range(2, k + 1):
        tuples = counter.connected_tuples(j)
        chunks = [tuples[i:i + 64] for i in range(0, len(tuples), 64)]
        report = (lambda done, chunk: progress(len(chunk))) if progress and j == k else None
        parallel = workers if len(chunks) >= 8 * workers else 1  # a few small chunks cost less than forking
        sums[j] = sum(run_chunks(_kappa_sum, chunks, counter, parallel, report))
    result = 0
    for part in set_partitions(list(range(k))):
        prod = 1
        for block in part:
            prod *= sums[len(block)]
        result += prod
    return result


def progress_total(ev: Events, k: int) -> int:
    """Units of work that ``count_states`` reports through ``progress``."""
    return len(ClusterCounter(ev).connected_tuples(k)) if k > 1 else 0
