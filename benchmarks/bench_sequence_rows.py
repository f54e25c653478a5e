"""CPU time of the NPZ's sequence id rows (``textarray.sequence_rows``) on one system's keys.

    python benchmarks/bench_sequence_rows.py SYSTEM.json [KEYS.npy] [--repeat N] [--old]

The keys are walked in one process (and saved to KEYS.npy if it does not exist, so later runs
skip the walk) or read from KEYS.npy. Prints the fastest of N runs (default 3), the piece count
and the flat length; ``--old`` also times the previous implementation (tests/old_sequence_rows.py)
and checks that both give the same table, ids and offsets.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _keys(system, ev, path: Path | None) -> np.ndarray:
    if path is not None and path.exists():
        return np.load(path)
    from lts2smv.abstraction.shards import payload
    from lts2smv.abstraction.statespace import Walker

    k = len(system.robots)
    keys = payload(Walker(ev, k).run(), k).keys
    if path is not None:
        np.save(path, keys)
    return keys


def _fastest(run, repeat: int):
    times, out = [], None
    for _ in range(repeat):
        start = time.process_time()
        out = run()
        times.append(time.process_time() - start)
    return min(times), times, out


def main(argv: list[str]) -> None:
    from lts2smv.abstraction.build import compute_events
    from lts2smv.abstraction.statetext import StateText
    from lts2smv.abstraction.textarray import sequence_rows
    from lts2smv.system import load_system

    parser = argparse.ArgumentParser(description="CPU time of sequence_rows on one system's keys")
    parser.add_argument("system")
    parser.add_argument("keys", nargs="?")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--old", action="store_true")
    args = parser.parse_args(argv)
    old, repeat = args.old, args.repeat
    system = load_system(Path(args.system))
    ev = compute_events(system)
    keys = _keys(system, ev, Path(args.keys) if args.keys else None)
    best, times, rows = _fastest(lambda: sequence_rows(StateText(ev, system.names), keys), repeat)
    print(f"sequence_rows: {best:.2f} s CPU (runs {', '.join(f'{t:.2f}' for t in times)}), "
          f"{len(keys):,} states, {len(rows.texts_table):,} pieces, {len(rows.flat):,} ids")
    if old:
        sys.path.insert(0, str(ROOT / "tests"))
        from old_sequence_rows import sequence_rows as old_rows

        best, times, ref = _fastest(lambda: old_rows(StateText(ev, system.names), keys), repeat)
        same = ref.texts_table == rows.texts_table and np.array_equal(ref.flat, rows.flat) and np.array_equal(ref.offsets, rows.offsets)
        print(f"previous:      {best:.2f} s CPU (runs {', '.join(f'{t:.2f}' for t in times)}), same rows: {same}")


if __name__ == "__main__":
    main(sys.argv[1:])
