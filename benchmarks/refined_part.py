"""Refined parts of some shards of a sharded build, recomputed and checked against the folder's files.

    python benchmarks/refined_part.py SYSTEM FOLDER SHARDS      # SHARDS: a comma list (0,17,24)

For each shard: the CPU seconds of ``refined_shards.refined_part`` (the refined task without reading
and writing files, on the shard's intervals from the folder's manifest) with the code of this checkout, and whether the part equals the refined shard file
already in FOLDER field by field (a file written by another version, the reference). One JSON line
per shard. Numbers of this session: benchmarks/results/refined.md.
"""
from __future__ import annotations

import json
import pickle
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction import refined_shards  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.shard_files import read_shard, shard_name  # noqa: E402
from lts2smv.abstraction.shards import MANIFEST  # noqa: E402
from lts2smv.system import load_system  # noqa: E402

FIELDS = ("n_plain", "triples", "keys", "configs", "n_walk", "found", "f_walk")


def shard_intervals(folder: Path) -> list[list[int]]:
    """Each shard's intervals of robot 1, from the folder's manifest (a shard can hold several)."""
    return json.loads((folder / MANIFEST).read_text(encoding="utf-8"))["shards"]


def main(system_path: str, folder: str, shards: str) -> None:
    system = load_system(system_path)
    ev, k, folder_path = compute_events(system), len(system.robots), Path(folder)
    plan = shard_intervals(folder_path)
    for i in map(int, shards.split(",")):
        data, _ = read_shard(folder_path / shard_name(i), {})
        cpu = time.process_time()
        part = refined_shards.refined_part(ev, k, plan[i], data)
        cpu = time.process_time() - cpu
        with open(folder_path / refined_shards.refined_name(i), "rb") as handle:
            _, body = pickle.load(handle)
        reference = pickle.loads(body)
        same = all(getattr(part, f) == getattr(reference, f) for f in FIELDS)
        print(json.dumps({"shard": i, "cpu": round(cpu, 1), "same_as_file": same, "refined": len(part.keys),
                          "found": len(part.found)}), flush=True)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
