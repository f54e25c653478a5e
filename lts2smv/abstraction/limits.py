"""Documented size limits of the event computation, checked before it starts (one-line refusal).

Computing I tests the visibility of O(n r) points against every reflex vertex, each test O(n)
in exact arithmetic, and |I| itself grows like n r on reflex-rich polygons: the cost is about
2.6e-5 s * n^2 r^2 on one core (measured on comb polygons, benchmarks/results/input.md).
Convex and nearly convex polygons of thousands of vertices are fast.
"""
from __future__ import annotations

from lts2smv.errors import InputError
from lts2smv.geometry.windows import reflex_vertices
from lts2smv.system import MAX_POLYGON as MAX_VERTICES, RobotSystem

MAX_EVENT_WORK = 5_000_000  # n^2 r^2: about two minutes of event computation


def check_event_work(system: RobotSystem) -> None:
    """Refuse polygons whose event computation would run for more than about two minutes."""
    n = system.n
    if n > MAX_VERTICES:
        raise InputError(f"{system.source}: the polygon has {n} vertices; lts2smv handles at most {MAX_VERTICES}; simplify the polygon")
    r = len(reflex_vertices(system.vertices))
    work = n * n * r * r
    if work > MAX_EVENT_WORK:
        raise InputError(
            f"{system.source}: {n} vertices with {r} reflex ones: computing the event points would take about "
            f"{work * 2.6e-5 / 60:.0f} minutes (limit n^2 r^2 <= {MAX_EVENT_WORK}); use fewer reflex vertices"
        )
