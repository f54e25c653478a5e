"""What the sharded-build benchmarks share: their arguments ``SYSTEM.json N FOLDER [WORKERS]``
and the plan of a folder whose plain shards are all there."""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.dask_shards import prepare_folder  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.abstraction.shards import plan_shards  # noqa: E402
from lts2smv.system import load_system  # noqa: E402


def shard_args(argv: list[str]):
    """(system, its events, shard count, folder, workers: 2 by default)."""
    system = load_system(argv[0])
    return system, compute_events(system), int(argv[1]), Path(argv[2]), int(argv[3]) if len(argv) > 3 else 2


def complete_plan(system, ev, n: int, folder: Path):
    """The plan of ``build --shards n`` for a folder holding all its plain shards (else exit with a hint)."""
    plan = plan_shards(system, ev, n)
    if prepare_folder(folder, plan, system):
        sys.exit(f"{folder}: some plain shards are missing; run benchmarks/plain_shards.py first")
    return plan
