"""One shard of a system (robot 1's intervals), measured as a worker runs it; figures as JSON lines.

    python benchmarks/bench_one_shard.py walk SYSTEM INTERVALS            # the walks only: CPU, rows, SHA-256
    python benchmarks/bench_one_shard.py shard SYSTEM INTERVALS FOLDER    # run_shard: walks, labels, shard file
    python benchmarks/bench_one_shard.py refined SYSTEM INTERVALS SHARD N # refined task: hooked walks, N split boxes timed

INTERVALS is a comma list (``0``). The refined figures project the shard's refined-cell walks from
N of its split boxes drawn with seed 0 (all of them when N is at least their number). Numbers of
this session: benchmarks/results/one_shard.md.
"""
from __future__ import annotations

import hashlib
import json
import random
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.refined4 import box_samples, split_boxes4  # noqa: E402
from lts2smv.abstraction.refined_shards import hooked_walks  # noqa: E402
from lts2smv.abstraction.shard_files import add_states, encode_values, payload, read_shard  # noqa: E402
from lts2smv.abstraction.shards import ShardJob, run_shard  # noqa: E402
from lts2smv.abstraction.space import Space, unique_rows  # noqa: E402
from lts2smv.abstraction.statespace import Walker  # noqa: E402
from lts2smv.system import load_system  # noqa: E402


def out(**figures) -> None:
    print(json.dumps(figures), flush=True)


def walk(ev, k: int, only: list[int]) -> None:
    walker = Walker(ev, k)
    cpu = time.process_time()
    space = walker.run(only=only)
    cpu = time.process_time() - cpu
    data = payload(space, k)
    rows = unique_rows(data.rows, max(1, len(data.keys)))
    digest = hashlib.sha256()
    for a in (data.keys, data.witness, encode_values(data.values), rows):
        digest.update(np.ascontiguousarray(a).tobytes())
    out(states=len(data.keys), raw_rows=len(data.rows), rows=len(rows), walk_cpu=round(cpu, 2),
        us_per_state=round(cpu / max(1, len(data.keys)) * 1e6, 1),
        max_rss_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024, sha256=digest.hexdigest())


def refined(ev, k: int, only: list[int], shard: Path, n: int) -> None:
    data, _ = read_shard(shard, {})
    cpu = time.process_time()
    add_states(Space(ev, k), data)
    load = time.process_time() - cpu
    cpu = time.process_time()
    walker, rec = hooked_walks(ev, k, only, data)
    out(hooked_walk_cpu=round(time.process_time() - cpu, 1), of_which_load_cpu=round(load, 1),
        states=len(walker.space.keys), refined_states=len(rec.keys), refined_rows=len(rec.found))
    boxes = sorted(split_boxes4(rec, walker.space).items())
    random.seed(0)
    times = []
    for j in sorted(random.sample(range(len(boxes)), min(n, len(boxes)))):
        box, groups = boxes[j]
        cpu = time.process_time()
        samples = box_samples(walker.geo, box, groups)
        for s1, s2, s3 in samples:
            walker._walked.clear()
            walker.walk(0, {1: (box[0], s1), 2: (box[1], s2), 3: (box[2], s3)})
        times.append(time.process_time() - cpu)
        out(box=box, robot0_intervals=len(groups), triples=sum(len(v) for v in groups.values()), samples=len(samples),
            cpu=round(times[-1], 2))
    if not times:
        return
    times.sort()
    out(split_boxes=len(boxes), timed=len(times), mean=round(sum(times) / len(times), 3), median=round(times[len(times) // 2], 3),
        max=round(times[-1], 3), projected_cells_cpu=round(sum(times) / len(times) * len(boxes)),
        max_rss_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024)


def main() -> None:
    what, path, only = sys.argv[1], sys.argv[2], [int(x) for x in sys.argv[3].split(",")]
    system = load_system(path)
    ev, k = compute_events(system), len(system.robots)
    if what == "walk":
        walk(ev, k, only)
    elif what == "shard":
        folder = Path(sys.argv[4])
        folder.mkdir(parents=True, exist_ok=True)
        job = ShardJob(system, "bench" + "0" * 59, 0, tuple(only), str(folder / f"shard-{only[0]:04d}.npz"))
        figures = run_shard(job)
        out(**{key: v for key, v in figures.items() if key != "sha256"}, file_bytes=Path(job.path).stat().st_size)
    elif what == "refined":
        refined(ev, k, only, Path(sys.argv[4]), int(sys.argv[5]))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
