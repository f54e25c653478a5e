"""Full free state space (states, all transitions, labels) for k = 2 and 3 robots.

Each cell runs in its own process so its peak memory is its own. Writes
benchmarks/results/statespace.md.

    python benchmarks/bench_statespace.py [--polygons fig1a fig1c] [--max-k 3]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent


def cell(polygon: str, k: int) -> dict:
    from lts2smv.abstraction.events import compute_events
    import numpy as np

    from lts2smv.abstraction.build import state_labels
    from lts2smv.abstraction.statespace import Walker
    from lts2smv.system import parse_system

    data = json.loads((HERE / "polygons" / f"{polygon}.json").read_text())
    system = parse_system({"polygon": data["polygon"]}, polygon, require_robots=False)
    t0 = time.perf_counter()
    ev = compute_events(system)
    t1 = time.perf_counter()
    c1 = time.process_time()
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    walker = Walker(ev, k)
    space = walker.run()
    t2 = time.perf_counter()
    rows = space.transitions()
    t3 = time.perf_counter()
    labels, undecided = state_labels(space, ev, k, np.arange(len(space.keys)))
    unsure = len(undecided)
    t4 = time.perf_counter()
    c4 = time.process_time()
    done = resource.getrusage(resource.RUSAGE_CHILDREN)  # the label workers (forked, joined)
    children = (done.ru_utime + done.ru_stime) - (kids.ru_utime + kids.ru_stime)
    return {
        "polygon": polygon,
        "k": k,
        "events": len(ev.events),
        "states": len(space.keys),
        "transitions": int(len(rows)),
        "unsure": unsure,
        "t_events": t1 - t0,
        "t_walks": t2 - t1,
        "t_transitions": t3 - t2,
        "t_labels": t4 - t3,
        "t_total": t4 - t1,
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "cpu_total": c4 - c1 + children,
        "cpu_children": children,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--polygons", nargs="+", default=["fig1a", "fig1c"])
    parser.add_argument("--max-k", type=int, default=3)
    parser.add_argument("--out", type=Path, default=HERE / "results" / "statespace.md")
    args = parser.parse_args()
    jobs = [(p, k) for k in range(2, args.max_k + 1) for p in args.polygons]
    results = []
    with ProcessPoolExecutor(max_workers=1) as pool:
        for (p, k), res in zip(jobs, pool.map(cell, *zip(*jobs))):
            results.append(res)
            print(json.dumps(res), file=sys.stderr)
    lines = [
        "# Full free state space: states, all transitions, labels",
        "",
        f"`python benchmarks/bench_statespace.py {' '.join(sys.argv[1:])}`".replace(" `", "`"),
        f"(one cell at a time, load average at the end {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores).",
        "Stage times are wall seconds; CPU is the cell's CPU time over them, its label workers' included (labels fork two workers",
        "when over 200,000 states need the per-state covering); times exclude the one-robot events (computed once per polygon).",
        "states/s is over wall (total) and over CPU; bytes/state is the cell's peak RSS per state. `unsure` = states whose",
        "covering the sequence does not decide (three windows can turn concurrent); `build` splits those (refined states, docs/refinement.md).",
        "",
        "| polygon | \\|I\\| | k | states | transitions | unsure | walks | dedupe | labels | total | CPU | states/s (wall) | states/s (CPU) | peak RSS | bytes/state |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        lines.append(
            f"| {r['polygon']} | {r['events']} | {r['k']} | {r['states']:,} | {r['transitions']:,} | {r['unsure']:,} | "
            f"{r['t_walks']:.1f} s | {r['t_transitions']:.1f} s | {r['t_labels']:.1f} s | {r['t_total']:.1f} s | "
            f"{r['cpu_total']:.1f} s | {r['states'] / r['t_total']:,.0f} | {r['states'] / r['cpu_total']:,.0f} | {r['peak_mib']:.0f} MiB | {r['peak_mib'] * 2**20 / r['states']:,.0f} |"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
