"""Test systems with k robots at the midpoints of spread-out event intervals of a polygon."""
from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.placement import midpoint_robots, spread_intervals
from lts2smv.system import parse_system


def spread_system(polygon, k: int):
    """The system and its events; robot r stands mid-interval ((r m) // k + r) mod m."""
    ev = compute_events(parse_system({"polygon": polygon}, "test", require_robots=False))
    robots = midpoint_robots(ev, spread_intervals(len(ev.intervals), k))
    return parse_system({"polygon": polygon, "robots": robots}, "test"), ev
