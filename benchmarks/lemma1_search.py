"""Search for a counterexample to Lemma 1 (Covering) with k = 3, using validate's own geometry.

A counterexample is a system and two generic configurations with the SAME boundary sequence
but DIFFERENT Covering. Two searches:

* targeted: the "pinwheel" — a square room with three wings, each flush with one room wall,
  so each robot (standing in a wing) sees the room except one half-plane cut off by its
  window through the wing's reflex corner. Three such windows crossing pairwise bound a small
  triangle lying in all three pockets (uncovered); moving one robot turns its window past the
  crossing point of the other two (the windows become concurrent) and the triangle vanishes;
* random: random wing sizes and random robot positions on the wing walls, moving one robot
  in exact steps and reporting the first step where Covering flips while the sequence stays.

    python benchmarks/lemma1_search.py [--seed S] [--tries N] [--save]

With --save the targeted counterexample is written to examples/lemma1_counterexample.json.
"""
from __future__ import annotations

import argparse
import json
import random
import sys
from fractions import Fraction as F
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.geometry.predicates import Point  # noqa: E402
from lts2smv.system import parse_system  # noqa: E402
from lts2smv.validating.geometry import Boundary, NonGeneric  # noqa: E402

NAMES = ("r1", "r2", "r3")


def pinwheel(w: int = 4, side: int = 10) -> list[list[int]]:
    """Square room [0,side]^2 with wings below (flush left), right (flush bottom), above (flush right)."""
    s = side
    return [[0, -w], [w, -w], [w, 0], [s + w, 0], [s + w, w], [s, w], [s, s + w], [s - w, s + w], [s - w, s], [0, s]]


def observe(geo: Boundary, robots: list[Point]):
    spots = [geo.spot_of(p) for p in robots]
    if any(s is None for s in spots):
        raise NonGeneric("a robot is off the boundary")
    return geo.observe(spots, NAMES)


def targeted() -> dict:
    """The hand-designed pinwheel pair: r2 moves from (14, 13/4) to (14, 2) along one edge."""
    polygon = pinwheel()
    system = parse_system({"polygon": polygon, "robots": [[0, 0]], "names": ["r1"]})
    geo = Boundary.of(system.vertices)
    r1, r3 = Point(F(14, 5), F(-4)), Point(F(31, 5), F(14))
    a = observe(geo, [r1, Point(F(14), F(13, 4)), r3])
    b = observe(geo, [r1, Point(F(14), F(2)), r3])
    # the sequence must not change anywhere on the way: check 400 exact intermediate positions
    steady = all(observe(geo, [r1, Point(F(14), F(2) + F(5, 4) * F(i, 401)), r3]).sequence == a.sequence for i in range(1, 401))
    return {
        "polygon": polygon,
        "uncovered": [["14/5", -4], [14, "13/4"], ["31/5", 14]],
        "covered": [["14/5", -4], [14, 2], ["31/5", 14]],
        "same_sequence": a.sequence == b.sequence and steady,
        "covering": (a.labels["covering"], b.labels["covering"]),
        "concurrent_at": "r2 = (14, 44/21): windows r1>p3, r2>p6, r3>p9 (through (4,0), (10,4), (6,10)) meet at (29/5, 6)",
    }


def random_search(seed: int, tries: int) -> dict | None:
    """Random pinwheels and robot positions; move r2 along its wall and watch Covering."""
    rng = random.Random(seed)
    for attempt in range(tries):
        w = rng.randint(3, 5)
        polygon = pinwheel(w)
        system = parse_system({"polygon": polygon, "robots": [[0, 0]], "names": ["r1"]})
        geo = Boundary.of(system.vertices)
        q = 997
        # r1 on the lower wing's bottom wall, r2 on the right wing's far wall, r3 on the top wing's top wall
        r1 = Point(F(rng.randrange(1, q), q) * w, F(-w))
        r3 = Point(10 - w + F(rng.randrange(1, q), q) * w, F(10 + w))
        ys = sorted(F(rng.randrange(1, q), q) * w for _ in range(2))
        try:
            lo = observe(geo, [r1, Point(F(10 + w), ys[0]), r3])
            hi = observe(geo, [r1, Point(F(10 + w), ys[1]), r3])
        except NonGeneric:
            continue
        if lo.sequence == hi.sequence and lo.labels["covering"] != hi.labels["covering"]:
            return {
                "attempt": attempt,
                "polygon": polygon,
                "a": [[str(r1.x), str(r1.y)], [str(10 + w), str(ys[0])], [str(r3.x), str(r3.y)]],
                "b": [[str(r1.x), str(r1.y)], [str(10 + w), str(ys[1])], [str(r3.x), str(r3.y)]],
                "covering": (lo.labels["covering"], hi.labels["covering"]),
            }
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tries", type=int, default=2000)
    parser.add_argument("--save", action="store_true", help="write examples/lemma1_counterexample.json")
    args = parser.parse_args()
    found = targeted()
    print("targeted:", json.dumps(found, indent=1))
    if args.save and found["same_sequence"] and found["covering"][0] != found["covering"][1]:
        doc = {"polygon": found["polygon"], "robots": found["uncovered"], "names": list(NAMES)}
        (ROOT / "examples" / "lemma1_counterexample.json").write_text(json.dumps(doc) + "\n")
        print("saved examples/lemma1_counterexample.json")
    print("random:", json.dumps(random_search(args.seed, args.tries), indent=1))


if __name__ == "__main__":
    main()
