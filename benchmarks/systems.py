"""Robot systems for the build benchmarks: a Table 1 polygon with K robots at interval midpoints.

    python benchmarks/systems.py NAME:K OUT.json
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def midpoint_system(name: str, k: int) -> dict:
    """benchmarks/polygons/NAME.json with k robots at the midpoints of spread-out event intervals."""
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.placement import midpoint_robots, spread_intervals
    from lts2smv.system import parse_system

    polygon = json.loads((ROOT / "benchmarks" / "polygons" / f"{name}.json").read_text())["polygon"]
    ev = compute_events(parse_system({"polygon": polygon}, name, require_robots=False))
    return {"polygon": polygon, "robots": midpoint_robots(ev, spread_intervals(len(ev.intervals), k))}


def thirds_system(name: str, k: int):
    """(polygon, robots, events) of benchmarks/polygons/NAME.json with up to three robots at the
    midpoints of the event intervals 0, m/3 + 1 and 2m/3 + 2 (the validate, certificate, algorithm
    and synthesis benchmarks' systems)."""
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.placement import midpoint_robots, thirds_intervals
    from lts2smv.system import parse_system

    polygon = json.loads((ROOT / "benchmarks" / "polygons" / f"{name}.json").read_text())["polygon"]
    ev = compute_events(parse_system({"polygon": polygon}, name, require_robots=False))
    return polygon, midpoint_robots(ev, thirds_intervals(len(ev.intervals), k)), ev


if __name__ == "__main__":
    spec, out = sys.argv[1], Path(sys.argv[2])
    name, k = spec.split(":")
    out.write_text(json.dumps(midpoint_system(name, int(k))) + "\n")
