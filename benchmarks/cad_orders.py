"""What the variable order costs the refined cells of four robots: each sampled decomposition in all six orders.

    python benchmarks/cad_orders.py SYSTEM FOLDER SHARD [--every N]

Runs the shard's refined part (``refined_shards.refined_part``, as ``refined_part.py`` does) and, for
every N-th box it samples (5 by default), makes the decomposition of the box's plain polynomials in
each of the six orders of (s1, s2, s3). Prints one JSON line: the decompositions, the points of each
order summed, those of the order ``refined4._variable_order`` picks, of the best order of each
decomposition, and of robots 2 and 3 in the order of their intervals; each also as a ratio to
(s1, s2, s3). Numbers of this session: docs/scale.md, "a better variable order".
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction import refined4, refined_shards  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.shard_files import read_shard, shard_name  # noqa: E402
from lts2smv.geometry.cylindrical import open_cell_points  # noqa: E402
from lts2smv.system import load_system  # noqa: E402
from refined_part import shard_intervals  # noqa: E402  (this folder, on sys.path when run as a script)

ORDERS = list(itertools.permutations(range(3)))


def points_per_order(geo, boxes, groups) -> dict | None:
    """The points of the box's decomposition in each variable order, and the order the builder picks."""
    polys, _, box = refined4._box_polys(geo, boxes, groups)
    plain = refined4._distinct(polys)
    if not plain:
        return None
    out = {}
    for order in ORDERS:
        renamed = refined4._distinct(refined4._renamed(p, order) for p in plain)
        out[order] = len(open_cell_points(renamed, tuple(box[o] for o in order)))
    return {"points": out, "picked": refined4._variable_order(plain, boxes),
            "swap": (0, 2, 1) if boxes[2] < boxes[1] else (0, 1, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system")
    parser.add_argument("folder")
    parser.add_argument("shard", type=int)
    parser.add_argument("--every", type=int, default=5)
    args = parser.parse_args()
    system = load_system(args.system)
    ev, folder = compute_events(system), Path(args.folder)
    data, _ = read_shard(folder / shard_name(args.shard), {})
    rows, calls = [], [0]
    inner = refined4.box_samples

    def sampled(geo, boxes, groups, cells=None, kept=None):
        calls[0] += 1
        if calls[0] % args.every == 0:
            row = points_per_order(geo, boxes, groups)
            if row is not None:
                rows.append(row)
        return inner(geo, boxes, groups, cells, kept)

    refined4.box_samples = sampled
    try:
        refined_shards.refined_part(ev, len(system.robots), shard_intervals(folder)[args.shard], data)
    finally:
        refined4.box_samples = inner
    total = {order: sum(r["points"][order] for r in rows) for order in ORDERS}
    picked = sum(r["points"][r["picked"]] for r in rows)
    best = sum(min(r["points"].values()) for r in rows)
    swap = sum(r["points"][r["swap"]] for r in rows)
    plain = max(1, total[(0, 1, 2)])
    print(json.dumps({"shard": args.shard, "decompositions": len(rows),
                      "points": {"".join(map(str, o)): n for o, n in total.items()},
                      "picked": picked, "best": best, "swap_2_3": swap,
                      "picked_ratio": round(picked / plain, 3), "best_ratio": round(best / plain, 3),
                      "swap_ratio": round(swap / plain, 3)}), flush=True)


if __name__ == "__main__":
    main()
