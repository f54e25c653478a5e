"""The driver's low-memory merge of a sharded build's plain shards, up to the reachable part.

    python benchmarks/plain_merge.py SYSTEM.json N FOLDER [WORKERS]

FOLDER holds the plain shards of `build --shards N` (``plain_shards.py``). Runs ``merged_lts``'s
merge (global ids, every row and its role images sorted on disk, on WORKERS forked processes) and
its breadth-first search, then stops where the refined build would start; prints the stage times,
the counts (walked and reachable plain states, transitions, unsure states) and the peak RSS of this
process and of its largest child, as one JSON line.
"""
from __future__ import annotations

import json
import resource
import sys
import time

from shard_folder import complete_plan, shard_args

from lts2smv.abstraction.shard_merge import merged_lts


def main(argv: list[str]) -> None:
    start = time.perf_counter()
    system, ev, n, folder, workers = shard_args(argv)
    plan = complete_plan(system, ev, n, folder)
    stages: dict = {"start": time.perf_counter()}
    cpu = time.process_time()

    def stop(*_args):
        stages["refined_would_start"] = time.perf_counter()
        return None

    merged_lts(system, ev, plan, folder, nudge=True, refined=stop, stages=stages, workers=workers)
    t0 = stages.pop("start")
    out = {key: round(v - t0, 1) if isinstance(v, float) else v for key, v in stages.items()}
    out.update(wall=round(time.perf_counter() - start, 1), driver_cpu=round(time.process_time() - cpu, 1),
               driver_peak_rss=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
               child_peak_rss=resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024)
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
