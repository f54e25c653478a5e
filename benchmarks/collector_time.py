"""Seconds spent in Python's cyclic collector during one shard task, as a worker runs it; one JSON line.

    python benchmarks/collector_time.py plain SYSTEM INTERVAL SCRATCH     # run_shard's task, its file in SCRATCH
    python benchmarks/collector_time.py refined SYSTEM SHARD FOLDER       # the refined task of shard SHARD of FOLDER

The refined task reads the plain shard file from FOLDER (a sharded build's folder) and makes its part
without writing it. Both end with a few allocations, as a worker's next steps make: the first one
after a pause is where a young collection over everything the pause made would run. The collector's
time comes from ``gc.callbacks`` and does not depend on how fast the machine is this hour, unlike the
CPU seconds. Numbers of this session: docs/scale.md, "the collector after a pause".
"""
from __future__ import annotations

import gc
import json
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.refined_shards import refined_part  # noqa: E402
from lts2smv.abstraction.shard_files import read_shard, shard_name  # noqa: E402
from lts2smv.abstraction.shards import MANIFEST, ShardJob, shard_task  # noqa: E402
from lts2smv.collector import paused  # noqa: E402
from lts2smv.system import load_system  # noqa: E402


class CollectorClock:
    """The collector's seconds, collections and longest collection, from its start and stop callbacks."""

    def __init__(self):
        self.seconds, self.collections, self.longest, self._start = 0.0, 0, 0.0, 0.0

    def __call__(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._start = time.perf_counter()
            return
        spent = time.perf_counter() - self._start
        self.seconds += spent
        self.collections += 1
        self.longest = max(self.longest, spent)


def main(what: str, system_path: str, shard: str, folder: str) -> None:
    system = load_system(system_path)
    ev, k, i = compute_events(system), len(system.robots), int(shard)
    clock = CollectorClock()
    gc.callbacks.append(clock)
    cpu = time.process_time()
    if what == "plain":
        Path(folder).mkdir(parents=True, exist_ok=True)
        shard_task(ev, ShardJob(system, "bench" + "0" * 59, 0, (i,), str(Path(folder) / shard_name(i))))
    elif what == "refined":
        plan = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))["shards"]
        with paused():  # as refined_shard_task does, without writing the part
            data, _ = read_shard(Path(folder) / shard_name(i), {})
            part = refined_part(ev, k, plan[i], data)
        del part, data
    else:
        raise SystemExit(__doc__)
    after = [[] for _ in range(2000)]
    cpu = time.process_time() - cpu
    gc.callbacks.remove(clock)
    print(json.dumps({"task": what, "shard": i, "cpu": round(cpu, 2), "collector_seconds": round(clock.seconds, 3),
                      "collections": clock.collections, "longest": round(clock.longest, 3), "made_after": len(after),
                      "max_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024}))


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
