"""CPU of the label stage (``shard_labels``) of a plain build's shards, walked in this process.

    python benchmarks/bench_labels.py SYSTEM [SHARDS]       # every shard of the plan, in order
    python benchmarks/bench_labels.py SYSTEM --only INTERVALS  # one shard: robot 1's intervals (``0``)

The shards run one after another in one process, as a forked worker runs its share: the first
meets the label facts cold, the later ones find them kept (``labelarray.label_facts``). One JSON
line per shard (states, walk and label CPU, label µs per state, SHA-256 of labels, unsure, why).
Numbers of this session: benchmarks/results/build.md.
"""
from __future__ import annotations

import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.shard_files import payload  # noqa: E402
from lts2smv.abstraction.shard_labels import shard_labels  # noqa: E402
from lts2smv.abstraction.shards import plan_shards  # noqa: E402
from lts2smv.abstraction.statespace import Walker  # noqa: E402
from lts2smv.system import load_system  # noqa: E402


def one(ev, k: int, intervals) -> dict:
    cpu = time.process_time()
    space = Walker(ev, k).run(only=list(intervals))
    data = payload(space, k)
    walk = time.process_time() - cpu
    cpu = time.process_time()
    labels, unsure, why = shard_labels(ev, k, data.keys, space.witness.__getitem__)
    spent = time.process_time() - cpu
    digest = hashlib.sha256()
    for a in (labels, unsure, why):
        digest.update(np.ascontiguousarray(a).tobytes())
    return {"states": len(data.keys), "walk_cpu": round(walk, 2), "labels_cpu": round(spent, 3),
            "labels_us_per_state": round(spent / max(1, len(data.keys)) * 1e6, 2), "unsure": len(unsure),
            "sha256": digest.hexdigest()[:16]}


def main() -> None:
    system = load_system(Path(sys.argv[1]))
    ev, k = compute_events(system), len(system.robots)
    if len(sys.argv) > 3 and sys.argv[2] == "--only":
        print(json.dumps({"intervals": sys.argv[3], **one(ev, k, [int(x) for x in sys.argv[3].split(",")])}), flush=True)
        return
    plan = plan_shards(system, ev, int(sys.argv[2]) if len(sys.argv) > 2 else 8)
    total = 0.0
    for i, intervals in enumerate(plan.shards):
        figures = one(ev, k, intervals)
        total += figures["labels_cpu"]
        print(json.dumps({"shard": i, **figures}), flush=True)
    print(json.dumps({"labels_cpu_total": round(total, 2)}))


if __name__ == "__main__":
    main()
