"""Plain ``build`` on all cores: the shards' walks and labels in forked local workers, then the low-memory merge.

The same partition, shard task and merge as ``build --shards`` (shards.py, shard_merge.py), so the
LTS is byte for byte the one-process build's; no Dask: the shard files go to a temporary folder,
removed afterwards. Each worker holds one shard's space at a time, and the driver the merge's
arrays (about 50 bytes per state, docs/scale.md), instead of one process holding everything.
"""
from __future__ import annotations

import shutil
import tempfile
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Callable

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.refined_shards import refined_from_shards, refined_shard_task
from lts2smv.abstraction.shard_files import shard_name
from lts2smv.abstraction.shards import ShardJob, plan_shards, shard_job, shard_task
from lts2smv.errors import ShardError
from lts2smv.lts import LTS
from lts2smv.system import RobotSystem
from lts2smv.workers import run_chunks, worker_count

# Parallel when |I|^k, a rough proxy of the state count known without any walk, reaches this:
# below it forking and the shard files cost more than the second core saves (docs/scale.md).
MIN_CELLS = 100_000
SHARDS_PER_WORKER = 4  # finishing order balances the shards' unequal times; smaller shards, smaller workers


def parallel_walks(ev: Events, k: int, policy: str, certify: bool, builtin: bool) -> int:
    """How many local workers plain ``build`` uses for the walks (1: the one-process path).

    Only the built-in policies and no certificates (what the low-memory merge serves), k >= 2.
    """
    if k < 2 or certify or not builtin or len(ev.intervals) ** k < MIN_CELLS:
        return 1
    return min(worker_count(), len(ev.intervals))


def _run(ev: Events, job: ShardJob) -> dict:
    """One shard in a worker; a failure comes back as one line naming the shard."""
    try:
        return shard_task(ev, job)
    except MemoryError:
        raise ShardError(f"{shard_name(job.index)}: out of memory in a walk worker; free memory and rerun") from None
    except Exception as err:  # noqa: BLE001  (anything a shard raises is reported, with its shard, as one line)
        raise ShardError(f"{shard_name(job.index)} (intervals {job.intervals[0]}-{job.intervals[-1]}) failed in a walk "
                         f"worker: {type(err).__name__}: {str(err)[:200]}") from None


def _run_refined(ev: Events, job: ShardJob) -> dict:
    """One shard's refined walks in a worker (states whose covering the sequence leaves open)."""
    try:
        return refined_shard_task(ev, job)
    except MemoryError:
        raise ShardError(f"{shard_name(job.index)}: out of memory in a refined walk worker; free memory and rerun") from None
    except Exception as err:  # noqa: BLE001  (as in _run)
        raise ShardError(f"{shard_name(job.index)} (intervals {job.intervals[0]}-{job.intervals[-1]}) failed in a refined "
                         f"walk worker: {type(err).__name__}: {str(err)[:200]}") from None


def local_build(system: RobotSystem, ev: Events, workers: int, policy: str = "free", nudge: bool = False,
                warn: Callable[[str], None] | None = None, progress: Callable[[int], None] | None = None) -> LTS:
    """The LTS of a built-in policy, its walks in ``workers`` forked shard workers, merged in this process;
    a system with split states has its refined walks per shard in the workers too (``refined_shards``)."""
    from lts2smv.abstraction.shard_merge import merged_lts

    plan = plan_shards(system, ev, min(len(ev.intervals), SHARDS_PER_WORKER * workers), workers)
    folder = Path(tempfile.mkdtemp(prefix="lts2smv-walks-"))
    try:
        jobs = [shard_job(system, plan, folder, i) for i in range(len(plan.shards))]
        tick = (lambda _done, job: progress(len(job.intervals))) if progress else None
        try:
            run_chunks(_run, jobs, ev, workers, tick)
            def refined(merged, start, config0, scratch) -> LTS:
                return refined_from_shards(system, ev, policy, plan, folder, merged, start, config0, scratch, warn,
                                           lambda todo: run_chunks(_run_refined, todo, ev, workers))

            return merged_lts(system, ev, plan, folder, policy, nudge, warn, None, refined, workers=workers)
        except BrokenProcessPool:
            raise ShardError("a walk or merge worker died (killed, or out of memory); no output file was written; "
                             "free memory and rerun, or build with --shards N --workers 1") from None
    finally:
        shutil.rmtree(folder, ignore_errors=True)
