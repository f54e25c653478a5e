"""The open CAD on the decompositions one refined shard really makes: captured from its run, then replayed.

    python benchmarks/cad_replay.py SYSTEM FOLDER SHARD [--first N] [--save FILE | --load FILE]

Runs the shard's refined part (``refined_shards.refined_part``, as ``refined_part.py`` does) with
``cylindrical.open_cell_points`` wrapped to keep each call's polynomials and box, then replays the
first N calls (all by default) with the CAD's caches emptied first. Prints one JSON line: the calls,
the points, the replay's CPU seconds and the SHA-256 of the points' list, so two versions of the code
can be compared on the same inputs (``--save`` keeps the inputs, ``--load`` replays them without the
shard). The synthetic boxes of ``bench_cylindrical.py`` have mostly nonlinear factors; (d)'s nearly
all linear ones (docs/scale.md, "the refined shards' cell samples cheaper").
"""
from __future__ import annotations

import argparse
import hashlib
import json
import pickle
import sys
import time
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flint import fmpq, fmpq_mpoly_ctx  # noqa: E402

from lts2smv.abstraction import refined4, refined_shards  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.shard_files import read_shard, shard_name  # noqa: E402
from lts2smv.geometry import cylindrical  # noqa: E402
from lts2smv.system import load_system  # noqa: E402
from refined_part import shard_intervals  # noqa: E402  (this folder, on sys.path when run as a script)


def _fraction(x) -> Fraction:
    """A rational (Fraction, gmpy2 or flint) as a Fraction of Python ints, which gmpy2 reads back."""
    return Fraction(int(x.numerator), int(x.denominator))


def capture(system_path: str, folder: str, shard: int) -> list[tuple]:
    """(variable names, polynomials as {exponents: (p, q)}, box as Fractions) of each CAD the shard runs."""
    calls = []
    inner = refined4.open_cell_points

    def recorded(polys, box):
        polys = list(polys)
        calls.append((polys[0].context().names(),
                      [{e: (int(c.p), int(c.q)) for e, c in p.to_dict().items()} for p in polys],
                      [(_fraction(lo), _fraction(hi)) for lo, hi in box]))
        return inner(polys, box)

    system = load_system(system_path)
    data, _ = read_shard(Path(folder) / shard_name(shard), {})
    refined4.open_cell_points = recorded
    try:
        refined_shards.refined_part(compute_events(system), len(system.robots), shard_intervals(Path(folder))[shard], data)
    finally:
        refined4.open_cell_points = inner
    return calls


def replay(calls: list[tuple]) -> dict:
    """The CAD of each call with fresh caches: CPU seconds, points and their SHA-256."""
    cylindrical._factor_cache.clear()
    cylindrical._op_cache.clear()
    inputs = []
    for names, polys, box in calls:
        ctx = fmpq_mpoly_ctx.get(names)
        inputs.append(([ctx.from_dict({e: fmpq(p, q) for e, (p, q) in d.items()}) for d in polys], box))
    cpu = time.process_time()
    out = [cylindrical.open_cell_points(polys, box) for polys, box in inputs]
    cpu = time.process_time() - cpu
    return {"calls": len(calls), "points": sum(map(len, out)), "cpu": round(cpu, 2),
            "sha256": hashlib.sha256(str(out).encode()).hexdigest()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system", nargs="?")
    parser.add_argument("folder", nargs="?")
    parser.add_argument("shard", nargs="?", type=int)
    parser.add_argument("--first", type=int, default=0, help="replay only the first N calls (0: all)")
    parser.add_argument("--save", type=Path, help="keep the captured calls in this file")
    parser.add_argument("--load", type=Path, help="replay the calls kept in this file (no shard run)")
    args = parser.parse_args()
    if args.load is not None:
        with open(args.load, "rb") as handle:
            calls = pickle.load(handle)
    elif None in (args.system, args.folder, args.shard):
        parser.error("SYSTEM FOLDER SHARD, or --load FILE")
    else:
        calls = capture(args.system, args.folder, args.shard)
        if args.save is not None:
            with open(args.save, "wb") as handle:
                pickle.dump(calls, handle, protocol=pickle.HIGHEST_PROTOCOL)
    print(json.dumps(replay(calls[:args.first] if args.first else calls)))


if __name__ == "__main__":
    main()
