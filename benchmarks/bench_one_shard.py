"""One shard of a system (robot 1's intervals), measured as a worker runs it; figures as JSON lines.

    python benchmarks/bench_one_shard.py walk SYSTEM INTERVALS            # the walks only: CPU, rows, SHA-256
    python benchmarks/bench_one_shard.py shard SYSTEM INTERVALS FOLDER    # run_shard: walks, labels, shard file
    python benchmarks/bench_one_shard.py refined SYSTEM INTERVALS SHARD N # refined task: hooked walks, N split boxes timed

INTERVALS is a comma list (``0``). The refined figures project the shard's refined-cell walks from
N of its split boxes drawn with seed 0 (all of them when N is at least their number), timed two
ways on each box: ``old``, every cell of the box's whole arrangement and a full walk from each (the
code before the per-interval cells), and ``new``, ``refined4.interval_samples4`` and walks near one
interval; each box's refined states and rows of both must be the same sets. Numbers of this
session: benchmarks/results/one_shard.md.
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
from lts2smv.abstraction.refined4 import box_samples, fixed_at, interval_samples4, split_boxes4  # noqa: E402
from lts2smv.abstraction.refined_shards import hooked_walks  # noqa: E402
from lts2smv.abstraction.shard_files import add_states, encode_values, payload, read_shard  # noqa: E402
from lts2smv.abstraction.shards import ShardJob, run_shard  # noqa: E402
from lts2smv.abstraction.space import Space, unique_rows  # noqa: E402
from lts2smv.abstraction.statespace import Walker  # noqa: E402
from lts2smv.geometry import cylindrical  # noqa: E402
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


def captured(rec, run) -> tuple[set, set]:
    """The refined states and robot-0 rows (by refined key) that run() records on an empty recorder."""
    saved = rec.ids, rec.keys, rec.configs, rec.found
    rec.ids, rec.keys, rec.configs, rec.found = {}, [], [], {}
    try:
        run()
        return set(rec.keys), {(rec.keys[s], a, rec.keys[d]) for s, a, d in rec.found}
    finally:
        rec.ids, rec.keys, rec.configs, rec.found = saved


def old_cells(walker, box, groups) -> dict:
    """One box as before: the whole arrangement's cells, a full walk from each."""
    cpu = time.process_time()
    samples = box_samples(walker.geo, box, groups)
    sampled = time.process_time() - cpu
    for sample in samples:
        walker._walked.clear()
        walker.walk(0, fixed_at(box, sample))
    return {"samples": len(samples), "sample_cpu": sampled, "cpu": time.process_time() - cpu}


def new_cells(walker, box, groups) -> dict:
    """One box per split interval: its cells and its split neighbours', walks near it."""
    cpu = time.process_time()
    per = interval_samples4(walker.geo, box, groups)
    sampled = time.process_time() - cpu
    for a, samples in per:
        for sample in samples:
            walker.walk(0, fixed_at(box, sample), only={a})
    return {"samples": sum(len(s) for _, s in per), "sample_cpu": sampled, "cpu": time.process_time() - cpu}


def refined(ev, k: int, only: list[int], shard: Path, n: int) -> None:
    data, _ = read_shard(shard, {})
    cpu = time.process_time()
    add_states(Space(ev, k), data, shard.name)
    load = time.process_time() - cpu
    cpu = time.process_time()
    walker, rec = hooked_walks(ev, k, only, data)
    out(hooked_walk_cpu=round(time.process_time() - cpu, 1), of_which_load_cpu=round(load, 1),
        states=len(walker.space.keys), refined_states=len(rec.keys), refined_rows=len(rec.found))
    boxes = sorted(split_boxes4(rec, walker.space).items())
    random.seed(0)
    chosen = sorted(random.sample(range(len(boxes)), min(n, len(boxes))))
    times: dict = {}
    sets: dict = {}
    for name, cells in (("old", old_cells), ("new", new_cells)):  # one pass each, the sampler's caches emptied first
        cylindrical._factor_cache.clear()
        cylindrical._op_cache.clear()
        times[name] = []
        for j in chosen:
            box, groups = boxes[j]
            got: dict = {}
            sets[name, j] = captured(rec, lambda: got.update(cells(walker, box, groups)))
            times[name].append(got["cpu"])
            out(method=name, box=box, robot0_intervals=len(groups), triples=sum(len(v) for v in groups.values()),
                refined_states=len(sets[name, j][0]), refined_rows=len(sets[name, j][1]),
                **{key: round(v, 3) if isinstance(v, float) else v for key, v in got.items()})
    if not chosen:
        return
    for j in chosen:
        if sets["old", j] != sets["new", j]:
            raise SystemExit(f"box {boxes[j][0]}: the per-interval cells record other refined states or rows")
    summary = {}
    for name, ts in times.items():
        ts = sorted(ts)
        summary[name] = {"mean": round(sum(ts) / len(ts), 3), "median": round(ts[len(ts) // 2], 3), "max": round(ts[-1], 3),
                         "projected_cells_cpu": round(sum(ts) / len(ts) * len(boxes))}
    out(split_boxes=len(boxes), timed=len(chosen), same_sets=True, **summary,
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
