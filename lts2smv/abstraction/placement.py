"""Robots placed at the midpoints of chosen event intervals: the benchmark and test systems."""
from __future__ import annotations

from lts2smv.abstraction.events import Events


def spread_intervals(m: int, k: int) -> list[int]:
    """k intervals spread over m: robot r takes ((r m) // k + r) mod m."""
    return [((r * m) // k + r) % m for r in range(k)]


def thirds_intervals(m: int, k: int) -> list[int]:
    """Up to three intervals 0, m/3 + 1 and 2m/3 + 2 (the validate and algorithm benchmarks' systems)."""
    return [0, m // 3 + 1, 2 * m // 3 + 2][:k]


def midpoint_robots(ev: Events, intervals: list[int]) -> list[list[str]]:
    """Exact coordinates (as strings) of the midpoint of each given interval."""
    robots = []
    for i in intervals:
        iv = ev.intervals[i]
        p = ev.point_at(iv.edge, (iv.lo + iv.hi) / 2)
        robots.append([str(p.x), str(p.y)])
    return robots
