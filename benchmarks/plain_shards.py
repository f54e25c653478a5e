"""The plain shards of a sharded build on a Dask LocalCluster, their states summed and compared with `count`.

    python benchmarks/plain_shards.py SYSTEM.json N FOLDER [WORKERS]

Runs the walks and labels of `build --shards N` (the shards still missing in FOLDER: a rerun resumes),
prints one JSON line per shard (states, rows, CPU, wall, peak RSS, file bytes) and a last line with
the total. Every state has robot 1 in one interval, and a shard holds robot 0's walks with robot 1
in its intervals, so the shards' states are disjoint and together the free system's: their sum must
be `lts2smv count SYSTEM -k K`'s number. For a system with split states this is the plain part of
the build only (its refined shards and the merge are not run): docs/scale.md, "(d) with four robots".
"""
from __future__ import annotations

import json
import sys
import time

from shard_folder import shard_args

from lts2smv.abstraction.count import count_states
from lts2smv.abstraction.dask_shards import ShardCluster, cluster_size, planned_folder, run_plain_shards
from lts2smv.abstraction.shards import shard_job
from lts2smv.abstraction.shard_files import read_meta, shard_name


def main(argv: list[str]) -> None:
    system, ev, n, folder, workers = shard_args(argv)
    k = len(system.robots)
    folder.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    def done(figures: dict) -> None:
        shown = {key: v for key, v in figures.items() if key != "sha256"}
        print(json.dumps({**shown, "at": round(time.perf_counter() - start, 1)}), flush=True)

    plan, todo = planned_folder(system, ev, n, folder, None)
    cluster = ShardCluster(None, cluster_size(workers, n), "rerun to resume")
    try:
        run_plain_shards([shard_job(system, plan, folder, i) for i in todo], cluster, done, _task(), None)
    finally:
        cluster.close()
    wall = time.perf_counter() - start
    metas = [read_meta(folder / shard_name(i)) for i in range(len(plan.shards))]
    states = sum(int(m["states"]) for m in metas)
    files = sum((folder / shard_name(i)).stat().st_size for i in range(len(plan.shards)))
    counted = count_states(ev, k, workers=workers)
    print(json.dumps({"shards": len(plan.shards), "states": states, "count": counted, "equal": states == counted,
                      "wall_this_run": round(wall, 1), "shard_bytes": files,
                      "bytes_per_state": round(files / max(1, states), 1)}), flush=True)


def _task():
    from lts2smv.abstraction.shards import run_shard

    return run_shard


if __name__ == "__main__":
    main(sys.argv[1:])
