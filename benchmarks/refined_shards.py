"""The refined shards of a sharded build on a Dask LocalCluster, after its plain shards (``plain_shards.py``).

    python benchmarks/refined_shards.py SYSTEM.json N FOLDER [WORKERS]

Runs the refined walks of `build --shards N` for the shards whose refined file is missing in FOLDER
(a rerun resumes; every plain shard must be there), prints one JSON line per shard (refined states,
CPU, wall, peak RSS) and a last line with the totals. This is the part of the build between the
plain shards and the driver's merge (docs/scale.md, "(d) with four robots").
"""
from __future__ import annotations

import json
import sys
import time

from shard_folder import complete_plan, shard_args

from lts2smv.abstraction.dask_shards import ShardCluster
from lts2smv.abstraction.refined_shards import read_part, refined_name, run_refined_shard
from lts2smv.abstraction.shard_files import ShardFileError, read_meta, shard_name
from lts2smv.abstraction.shards import shard_job


def main(argv: list[str]) -> None:
    system, ev, n, folder, workers = shard_args(argv)
    plan = complete_plan(system, ev, n, folder)
    jobs = []
    for i, intervals in enumerate(plan.shards):
        expect = {**plan.expect(i), "plain_sha256": read_meta(folder / shard_name(i)).get("sha256")}
        try:
            read_part(folder / refined_name(i), expect)
        except ShardFileError:
            jobs.append(shard_job(system, plan, folder, i))
    start = time.perf_counter()
    figures = []

    def done(got: dict) -> None:
        print(json.dumps({**got, "at": round(time.perf_counter() - start, 1)}), flush=True)

    if jobs:
        cluster = ShardCluster(None, min(workers, len(jobs)), "rerun to resume")
        try:
            figures = cluster.collect(cluster.submit(jobs, run_refined_shard, "refined"), done)
        finally:
            cluster.close()
    print(json.dumps({"shards": len(plan.shards), "run": len(jobs), "wall_this_run": round(time.perf_counter() - start, 1),
                      "cpu_this_run": round(sum(f["cpu"] for f in figures), 1),
                      "refined_this_run": sum(f["refined"] for f in figures),
                      "peak_rss_max": max((f["peak_rss"] for f in figures), default=0)}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
