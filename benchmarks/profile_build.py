"""Where `lts2smv build` spends its time: cProfile of one build and write, summed by stage.

    python benchmarks/profile_build.py SYSTEM.json OUT.lts.npz [--top N]

Labels run in one process here (so that the profile sees them); the stages are the cumulative
times of the functions that implement them.
"""
from __future__ import annotations

import cProfile
import pstats
import sys
import time
from pathlib import Path

STAGES = [
    ("walks (robot 0)", "statespace.py", "run"),
    ("role exchange", "symmetry.py", "exchange"),
    ("transition dedupe", "space.py", "transitions"),
    ("reachable part", "reach.py", "reachable"),
    ("labels", "build.py", "state_labels"),
    ("write", "lts.py", "write_npz"),
    ("write", "lts.py", "write_json"),
    ("  sequences text", "build.py", "sequence_json"),
    ("  witnesses text", "build.py", "witness_json"),
    ("  zlib", "~", "<method 'compress' of 'zlib.Compress' objects>"),
]


def main(argv: list[str]) -> None:
    from lts2smv import workers
    from lts2smv.abstraction.build import build_lts
    from lts2smv.lts import write_json, write_npz
    from lts2smv.system import load_system

    system_file, out = Path(argv[0]), Path(argv[1])
    top = int(argv[argv.index("--top") + 1]) if "--top" in argv else 0
    real_run = workers.run_chunks
    workers.run_chunks = lambda fn, chunks, ctx, n=1, progress=None: real_run(fn, chunks, ctx, 1, progress)
    import lts2smv.abstraction.build as build_module

    build_module.run_chunks = workers.run_chunks
    system = load_system(system_file)
    prof = cProfile.Profile(time.process_time)
    start = time.process_time()
    prof.enable()
    lts = build_lts(system, nudge=True)
    (write_npz if out.suffix == ".npz" else write_json)(lts, out)
    prof.disable()
    total = time.process_time() - start
    stats = pstats.Stats(prof)
    print(f"{system_file}: {lts.num_states} states, {len(lts.transitions)} transitions, {total:.1f} s CPU under cProfile")
    for label, file, name in STAGES:
        cum = sum(v[3] for (f, _, n), v in stats.stats.items() if f.endswith(file) and n == name)
        if cum:
            print(f"  {label:<22} {cum:8.2f} s  {1e6 * cum / max(1, lts.num_states):7.1f} us/state")
    if top:
        stats.sort_stats("tottime").print_stats(top)


if __name__ == "__main__":
    main(sys.argv[1:])
