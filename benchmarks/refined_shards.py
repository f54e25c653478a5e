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
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.dask_shards import dask_client, prepare_folder, run_jobs  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.refined_shards import read_part, refined_name, run_refined_shard  # noqa: E402
from lts2smv.abstraction.shard_files import ShardFileError, read_meta, shard_name  # noqa: E402
from lts2smv.abstraction.shards import ShardJob, plan_shards  # noqa: E402
from lts2smv.system import load_system  # noqa: E402


def main(argv: list[str]) -> None:
    path, n, folder = argv[0], int(argv[1]), Path(argv[2])
    workers = int(argv[3]) if len(argv) > 3 else 2
    system = load_system(path)
    ev = compute_events(system)
    plan = plan_shards(system, ev, n)
    if prepare_folder(folder, plan, system):
        sys.exit(f"{folder}: some plain shards are missing; run benchmarks/plain_shards.py first")
    jobs = []
    for i, intervals in enumerate(plan.shards):
        expect = {**plan.expect(i), "plain_sha256": read_meta(folder / shard_name(i)).get("sha256")}
        try:
            read_part(folder / refined_name(i), expect)
        except ShardFileError:
            jobs.append(ShardJob(system, plan.build, i, intervals, str((folder / shard_name(i)).resolve())))
    start = time.perf_counter()
    figures = []

    def done(got: dict) -> None:
        print(json.dumps({**got, "at": round(time.perf_counter() - start, 1)}), flush=True)

    if jobs:
        with dask_client(None, min(workers, len(jobs))) as client:
            figures = run_jobs(client, jobs, done, "rerun to resume", run_refined_shard)
    print(json.dumps({"shards": len(plan.shards), "run": len(jobs), "wall_this_run": round(time.perf_counter() - start, 1),
                      "cpu_this_run": round(sum(f["cpu"] for f in figures), 1),
                      "refined_this_run": sum(f["refined"] for f in figures),
                      "peak_rss_max": max((f["peak_rss"] for f in figures), default=0)}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
