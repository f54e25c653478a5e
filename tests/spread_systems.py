"""Test systems with k robots at the midpoints of spread-out event intervals of a polygon."""
from lts2smv.abstraction.events import compute_events
from lts2smv.system import parse_system


def spread_system(polygon, k: int):
    """The system and its events; robot r stands mid-interval ((r m) // k + r) mod m."""
    ev = compute_events(parse_system({"polygon": polygon}, "test", require_robots=False))
    m = len(ev.intervals)
    robots = []
    for r in range(k):
        iv = ev.intervals[((r * m) // k + r) % m]
        p = ev.point_at(iv.edge, (iv.lo + iv.hi) / 2)
        robots.append([str(p.x), str(p.y)])
    return parse_system({"polygon": polygon, "robots": robots}, "test"), ev
