"""Search small polygons whose refined state count exceeds the sequence count (a real split).

Random twisted three-pointed stars (6 vertices, 3 reflex) and random small polygons with 15 to 30
event intervals; for each, ``count --refined`` with three robots, and the plain k = 4 count of the
hits. examples/twisted_star4.json is the first hit with seed 1 (|I| = 15: 4,692 -> 4,734 refined
states with three robots, 95,976 sequences with four); random polygons with |I| < 15 had no
undecided state at all.

    python benchmarks/refined4_search.py [--seed 1] [--seconds 300]
"""
from __future__ import annotations

import argparse
import math
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lts2smv.abstraction.count import count_states  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.refined_count import count_refined  # noqa: E402
from lts2smv.system import parse_system  # noqa: E402


def twisted_star(rng: random.Random) -> list[list[int]]:
    """Three outer tips and three reflex corners, the corners turned by a random twist, jittered."""
    big, small, twist, jitter = rng.randint(5, 12), rng.randint(1, 4), rng.uniform(-0.9, 0.9), rng.randint(0, 2)
    out = []
    for i in range(3):
        a = 2 * math.pi * i / 3
        out.append([round(big * math.cos(a)) + rng.randint(-jitter, jitter), round(big * math.sin(a)) + rng.randint(-jitter, jitter)])
        b = a + math.pi / 3 + twist
        out.append([round(small * math.cos(b)) + rng.randint(-jitter, jitter), round(small * math.sin(b)) + rng.randint(-jitter, jitter)])
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=300)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    start = time.time()
    while time.time() - start < args.seconds:
        if rng.random() < 0.5:
            poly = twisted_star(rng)
        else:
            poly = [[rng.randint(-6, 6), rng.randint(-6, 6)] for _ in range(rng.choice([6, 7, 8]))]
        try:
            ev = compute_events(parse_system({"polygon": poly, "robots": [poly[0]]}, "search"))
        except Exception:  # not a simple polygon, collinear vertices, ...
            continue
        if not 15 <= len(ev.intervals) <= 30:
            continue
        plain, refined = count_refined(ev, 3)
        if refined > plain:
            print(poly, "|I|", len(ev.intervals), "k=3", plain, "->", refined, "k=4 sequences", count_states(ev, 4), flush=True)


if __name__ == "__main__":
    main()
