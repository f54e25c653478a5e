"""Per-box time of the open-CAD sampler in three parameters -> benchmarks/results/cylindrical.md.

    python benchmarks/bench_cylindrical.py [--boxes 40] [--seed 1]

Realistic inputs for four robots: robot 0 walks, robots 1..3 are fixed at edge parameters (s, u, v) in
a box. Window lines pass through a fixed pivot and a robot moving linearly on its edge (random rational
geometry), so a concurrency determinant D of three lines is multilinear. Per box the curves are those
of the refined arrangement (docs/refinement.md): for triples with robot 0, D = A t + B gives A,
B + A lo, B + A hi, the Moebius threshold meetings B den + A num and the root meetings B1 A2 - B2 A1;
triples of three fixed robots give D(s, u, v) itself; plus plain Moebius curves between two fixed
robots. Reports samples and CPU seconds per box (projection + lifting, caches cleared per box).
"""
from __future__ import annotations

import argparse
import random
import statistics
import time
from fractions import Fraction as F
from itertools import combinations
from pathlib import Path

from flint import fmpq, fmpq_mpoly_ctx

from lts2smv.geometry import cylindrical
from lts2smv.geometry.cylindrical import open_cell_samples

CTX = fmpq_mpoly_ctx.get(("t", "s", "u", "v"))
CTX3 = fmpq_mpoly_ctx.get(("s", "u", "v"))
OUT = Path(__file__).parent / "results" / "cylindrical.md"


def rat(rnd: random.Random) -> fmpq:
    return fmpq(rnd.randint(-12, 12), rnd.randint(1, 4))


def line(rnd: random.Random, var):
    """The line through a random pivot and a robot at a + (b - a) var on a random edge."""
    ax, ay, bx, by, px, py = (rat(rnd) for _ in range(6))
    rx, ry = ax + (bx - ax) * var, ay + (by - ay) * var
    return (py - ry, rx - px, px * ry - py * rx)


def det3(l1, l2, l3):
    return (l1[0] * (l2[1] * l3[2] - l2[2] * l3[1]) - l1[1] * (l2[0] * l3[2] - l2[2] * l3[0])
            + l1[2] * (l2[0] * l3[1] - l2[1] * l3[0]))


def to3(p):
    """A polynomial of CTX free of t, in CTX3."""
    return CTX3.from_dict({e[1:]: c for e, c in p.to_dict().items()})


def box_polys(rnd: random.Random, triples_with_0: int, triples_fixed: int):
    t, s, u, v = CTX.gens()
    fixed = (s, u, v)
    parts = []
    for _ in range(triples_with_0):
        a, b = rnd.sample(range(3), 2)
        d = det3(line(rnd, t), line(rnd, fixed[a]), line(rnd, fixed[b]))
        parts.append((to3(d.derivative("t")), to3(d.subs({"t": 0}))))
    polys = []
    lo, hi = fmpq(0), fmpq(1)
    for n, (a, b) in enumerate(parts):
        polys += [a, b + a * lo, b + a * hi]
        x = CTX3.gens()[rnd.randrange(3)]
        a0, a1, b0, b1 = (rat(rnd) for _ in range(4))
        polys.append(b * (b0 + b1 * x) + a * (a0 + a1 * x))  # the root meets a threshold
        polys += [b * a2 - b2 * a for a2, b2 in parts[n + 1:]]
    for _ in range(triples_fixed):
        polys.append(to3(det3(line(rnd, s), line(rnd, u), line(rnd, v))))
    for x, y in combinations(CTX3.gens(), 2):  # plain curves y = f(x)
        a0, a1, b0, b1 = (rat(rnd) for _ in range(4))
        polys.append(y * (b0 + b1 * x) - (a0 + a1 * x))
    return [p for p in polys if not p.is_constant()]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--boxes", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rows = []
    for shape in ((1, 0), (2, 0), (2, 1), (3, 1)):
        rnd = random.Random(args.seed)
        times, counts = [], []
        for _ in range(args.boxes):
            polys = box_polys(rnd, *shape)
            box = [(F(rnd.randint(0, 3), 4), F(rnd.randint(4, 8), 8)) for _ in range(3)]
            box = [(lo, hi) if lo < hi else (F(0), F(1)) for lo, hi in box]
            cylindrical._factor_cache.clear()
            cylindrical._op_cache.clear()
            t0 = time.process_time()
            samples = open_cell_samples(polys, box)
            times.append(time.process_time() - t0)
            counts.append(len(samples))
        rows.append((shape, len(polys), statistics.median(counts), max(counts),
                     statistics.mean(times), statistics.median(times), max(times)))
    lines = ["# Open-CAD sampler in three parameters (geometry/cylindrical.py)", "",
             f"`python benchmarks/bench_cylindrical.py --boxes {args.boxes} --seed {args.seed}`; CPU seconds per box,"
             " caches cleared per box.", "",
             "| split triples with robot 0 | triples of fixed robots | input polys (last box) | samples median | samples max"
             " | mean s | median s | max s |", "|---|---|---|---|---|---|---|---|"]
    for (w0, wf), npolys, cmed, cmax, tmean, tmed, tmax in rows:
        lines.append(f"| {w0} | {wf} | {npolys} | {cmed:g} | {cmax} | {tmean:.3f} | {tmed:.3f} | {tmax:.3f} |")
    OUT.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
