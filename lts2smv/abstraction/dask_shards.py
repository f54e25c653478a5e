"""Running a sharded build on Dask (``dask.distributed``): a LocalCluster by default, or an existing scheduler.

The same code path serves both: shards are submitted as tasks (retried by Dask when they fail;
a worker that dies is replaced and its task rescheduled), each writes its own shard file into
the shard folder, which must therefore be reachable under the same path by every worker. The
folder's manifest names the build; complete, valid shard files are kept, so rerunning the same
command resumes a partial run. One client serves the whole build, so a shard's refined walk starts
as soon as its plain shard is written, while the driver still merges (docs/refinement.md).
"""
from __future__ import annotations

import json
import logging
import os
import shutil
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Callable, Iterator, Sequence

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.shard_certificates import certificates_name, read_certificates
from lts2smv.abstraction.shard_files import ShardFileError, read_shard, shard_name, valid_shard
from lts2smv.abstraction.shards import (MANIFEST, ShardJob, ShardPlan, certificates_expect, merge_shards, plan_shards,
                                       run_shard, shard_job)
from lts2smv.abstraction.statespace import Walker
from lts2smv.errors import ShardError
from lts2smv.lts import LTS
from lts2smv.system import RobotSystem
from lts2smv.workers import worker_count

CONNECT_TIMEOUT = 5  # seconds to reach an existing scheduler
RETRIES = 2  # Dask retries of a shard task that raises
AFTER_PLAIN = 1 << 40  # subtracted from a refined shard's Dask priority: below the plain shards' 0


def check_shard_count(n: int, m: int, k: int) -> None:
    """Refuse a shard count that cannot partition the m intervals (or a one-robot system)."""
    if k < 2:
        raise ShardError(f"--shards {n}: a one-robot system has no walks to split; build it without --shards")
    if not 1 <= n <= m:
        raise ShardError(f"--shards {n}: give a number of shards between 1 and the number of intervals |I| = {m}")


def _describe(intervals: Sequence[int]) -> str:
    return f"intervals {intervals[0]}-{intervals[-1]}" if len(intervals) > 1 else f"interval {intervals[0]}"


def prepare_folder(folder: Path, plan: ShardPlan, system: RobotSystem) -> list[int]:
    """Check (or start) the shard folder of this build; the shards still to compute."""
    if folder.exists() and not folder.is_dir():
        raise ShardError(f"--shard-dir {folder}: is not a folder; give a folder name")
    if not folder.parent.is_dir():
        raise ShardError(f"--shard-dir {folder}: folder {folder.parent} does not exist; create it first")
    folder.mkdir(exist_ok=True)
    manifest = folder / MANIFEST
    if manifest.exists():
        try:
            theirs = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError, UnicodeDecodeError):
            theirs = None
        if not isinstance(theirs, dict) or theirs.get("build") != plan.build:
            raise ShardError(f"--shard-dir {folder}: holds the shards of another build (system, robots, version or "
                             f"--shards differ); give a new folder or delete this one")
    elif any(folder.iterdir()):
        raise ShardError(f"--shard-dir {folder}: is not empty and has no {MANIFEST}; give an empty or new folder")
    else:
        tmp = folder / f".{MANIFEST}.{os.getpid()}.tmp"
        tmp.write_text(json.dumps(plan.manifest(system), indent=1, sort_keys=True) + "\n", encoding="utf-8")
        os.replace(tmp, manifest)
    return [i for i in range(len(plan.shards)) if not _complete(folder, plan, i)]


def _complete(folder: Path, plan: ShardPlan, i: int) -> bool:
    """Whether shard i's files are there and valid (its certificates too, when the build makes them)."""
    if not plan.certify:
        return valid_shard(folder / shard_name(i), plan.expect(i))
    try:
        _, meta = read_shard(folder / shard_name(i), plan.expect(i))
        read_certificates(folder / certificates_name(i), certificates_expect(plan, i, meta))
    except ShardFileError:
        return False
    return True


def local_cluster(workers: int):
    """A LocalCluster of ``workers`` one-thread worker processes on this host, quiet, without dashboard
    (its HTTP server on a free local port, so that a busy port 8787 prints no warning)."""
    from dask.distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                        dashboard_address=None, scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                        silence_logs=logging.CRITICAL)


@contextmanager
def dask_client(scheduler: str | None, workers: int) -> Iterator[object]:
    """A ``dask.distributed`` client: of the scheduler at ``scheduler``, or of a new LocalCluster."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise ShardError("--shards needs dask.distributed; install it: pip install 'lts2smv[shards]'") from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT}s", set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as err:
            raise ShardError(f"--scheduler {scheduler}: no Dask scheduler answered within {CONNECT_TIMEOUT} s "
                             f"({type(err).__name__}); start one ('dask scheduler') or fix the address") from None
        try:
            yield client
        finally:
            client.close()
        return
    cluster = local_cluster(workers)
    try:
        client = Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


class ShardCluster:
    """The Dask client of one sharded build, opened at its first shard job and kept until ``close``:
    a shard's refined walk can then start as soon as its plain shard is written, beside the driver's merge."""

    def __init__(self, scheduler: str | None, workers: int, resume: str):
        self.scheduler, self.workers, self.resume = scheduler, workers, resume
        self._open = ExitStack()
        self._client = None
        self._futures: list = []

    def submit(self, jobs: Sequence[ShardJob], task: Callable[[ShardJob], dict], kind: str,
               priority: int = 0) -> dict:
        """The jobs as Dask tasks (``kind`` names them; higher ``priority`` runs first): future -> job."""
        if not jobs:
            return {}
        if self._client is None:
            self._client = self._open.enter_context(dask_client(self.scheduler, self.workers))
        futures = {self._client.submit(task, job, key=f"lts2smv-{job.build[:12]}-{kind}-{shard_name(job.index)}",
                                       retries=RETRIES, pure=False, priority=priority): job for job in jobs}
        self._futures.extend(futures)
        return futures

    def collect(self, futures: dict, on_done: Callable[[dict], None]) -> list[dict]:
        """Wait for the futures; each finished shard's figures, in finishing order (a failed one: ShardError)."""
        from dask.distributed import as_completed

        done: list[dict] = []
        if not futures:
            return done
        for future in as_completed(list(futures), loop=self._client.loop):
            job = futures[future]
            if future.status != "finished":
                err = future.exception()
                raise ShardError(f"{shard_name(job.index)} ({_describe(job.intervals)}) failed after {RETRIES} retries: "
                                 f"{type(err).__name__}: {str(err)[:200]}; {self.resume}")
            figures = future.result()
            done.append(figures)
            on_done(figures)
        return done

    def close(self) -> None:
        """Cancel what still runs and close the client (and its LocalCluster): its workers' memory is freed."""
        if self._client is not None:
            self._client.cancel(self._futures)
        self._futures = []
        self._client = None
        self._open.close()


def resume_hint(folder: Path, keep: bool) -> str:
    """How to go on after a failed shard."""
    return (f"rerun the same command to resume (the complete shards in {folder} are kept)" if keep else
            "rerun with --shard-dir DIR to keep complete shards for a resume")


def planned_folder(system: RobotSystem, ev: Events, n: int, folder: Path, on_plan: Callable[[int, int], None] | None,
                   certify: bool = False) -> tuple[ShardPlan, list[int]]:
    """Plan the shards and check (or start) the folder; the plan and the shards still to compute
    (``on_plan(shards, still to compute)`` is told)."""
    check_shard_count(n, len(ev.intervals), len(system.robots))
    plan = plan_shards(system, ev, n, certify=certify)
    todo = prepare_folder(folder, plan, system)
    if on_plan:
        on_plan(len(plan.shards), len(todo))
    return plan, todo


def run_plain_shards(jobs: list[ShardJob], cluster: ShardCluster, on_shard: Callable[[dict], None],
                     task: Callable[[ShardJob], dict], figures: list | None) -> None:
    """Run the plain shard jobs on ``cluster``, ahead of any refined one; their figures to ``figures``."""
    got = cluster.collect(cluster.submit(jobs, task, "plain"), on_shard)
    if figures is not None:
        figures.extend(got)


def sharded_walk(system: RobotSystem, n: int, folder: Path, keep: bool = True, scheduler: str | None = None,
                 workers: int | None = None, on_shard: Callable[[dict], None] | None = None,
                 on_merge: Callable[[int], None] | None = None, task: Callable[[ShardJob], dict] = run_shard,
                 figures: list | None = None, on_plan: Callable[[int, int], None] | None = None,
                 certify: bool = False) -> Callable[[Events, int, object], Walker]:
    """The ``walk`` hook of ``build_lts`` for a sharded build: run the missing shards, then merge into one Space.

    (The in-memory merge, for policies other than the built-in ones; ``sharded_build`` is the
    low-memory one.) The shard folder is kept and reused (resume) unless ``keep`` is false (a
    temporary folder: removed afterwards, also on failure). Each finished shard's figures go to
    ``on_shard`` and are appended to ``figures``; ``on_plan(shards, still to compute)`` is called once before.
    ``certify``: the shards record certificates too and the merged walker carries them (``build --witnesses``).
    """

    def walk(ev: Events, k: int, _progress) -> Walker:
        try:
            plan, todo = planned_folder(system, ev, n, folder, on_plan, certify)
            cluster = ShardCluster(scheduler, cluster_size(workers, len(todo)), resume_hint(folder, keep))
            try:
                run_plain_shards([shard_job(system, plan, folder, i) for i in todo], cluster, on_shard or (lambda _f: None),
                                 task, figures)
            finally:
                cluster.close()
            try:
                return merge_shards(ev, plan, folder, on_merge)
            except ShardFileError as err:
                raise ShardError(f"--shard-dir {folder}: {err}; rerun the same command to recompute that shard") from None
        finally:
            if not keep:
                shutil.rmtree(folder, ignore_errors=True)

    return walk


def cluster_size(workers: int | None, n: int) -> int:
    """Workers of the LocalCluster: ``--workers``, else one per core, at most one per shard job."""
    return min(workers or os.cpu_count() or 1, n)


def merge_workers(workers: int | None) -> int:
    """Processes of the driver's merge on this machine: two when it has two cores (each holds one shard's
    or bucket's rows), one with ``--workers 1``."""
    return min(2, workers or worker_count())


def sharded_build(system: RobotSystem, ev: Events, n: int, folder: Path, keep: bool = True, scheduler: str | None = None,
                  workers: int | None = None, policy: str = "free", nudge: bool = False,
                  warn: Callable[[str], None] | None = None, on_shard: Callable[[dict], None] | None = None,
                  on_merge: Callable[[int], None] | None = None, task: Callable[[ShardJob], dict] = run_shard,
                  figures: list | None = None, on_plan: Callable[[int, int], None] | None = None,
                  stages: dict | None = None, refined_task: Callable[[ShardJob], dict] | None = None,
                  on_refined: Callable[[dict], None] | None = None) -> LTS:
    """The LTS of a sharded build under a built-in policy: shards on Dask, then the low-memory merge.

    When some reachable state's covering is undecided, the shards' refined walks run on Dask too
    (``refined_task``, by default ``run_refined_shard``) and ``refined_shards`` merges them. Same
    folder handling and callbacks as ``sharded_walk``, and ``on_refined`` gets each refined shard's figures
    as the driver collects them (after its plain search); the LTS's big arrays are memory-mapped
    temporary files (already unlinked, so removing the folder does not touch them).
    """
    from lts2smv.abstraction.refined_shards import refined_from_shards, run_refined_shard
    from lts2smv.abstraction.shard_merge import merged_lts

    refined_task = refined_task or run_refined_shard
    cluster = ShardCluster(scheduler, cluster_size(workers, n), resume_hint(folder, keep))
    ahead: dict = {}  # future -> job of the refined walks started once their plain shard was written

    def refined_jobs(jobs: list[ShardJob]) -> None:
        """The shards' refined walks, on Dask like the shards; all those started ahead are awaited too (a
        finished one's file may already have been read), so that ``figures`` gets every refined shard's."""
        started = {job.index for job in ahead.values()}
        futures = {**ahead, **cluster.submit([job for job in jobs if job.index not in started], refined_task, "refined")}
        ahead.clear()
        got = cluster.collect(futures, on_refined or (lambda _f: None))
        cluster.close()  # the assembly follows: the workers' memory is freed first
        if figures is not None:
            figures.extend(got)

    try:
        plan, todo = planned_folder(system, ev, n, folder, on_plan)

        def plain_done(done: dict) -> None:
            if on_shard:
                on_shard(done)
            if done.get("unsure"):  # its refined walk is needed when any unsure state is reachable: start it now,
                # after every plain shard, the shards with most unsure states (the longest walks) first
                ahead.update(cluster.submit([shard_job(system, plan, folder, done["shard"])], refined_task, "refined",
                                            priority=done["unsure"] - AFTER_PLAIN))

        run_plain_shards([shard_job(system, plan, folder, i) for i in todo], cluster, plain_done, task, figures)

        def refined(merged, start, config0, scratch) -> LTS:
            return refined_from_shards(system, ev, policy, plan, folder, merged, start, config0, scratch, warn,
                                       refined_jobs)

        def searched(refining: bool) -> None:
            if not refining:  # the refined walks started ahead are not needed
                cluster.close()

        try:
            return merged_lts(system, ev, plan, folder, policy, nudge, warn, on_merge, refined, stages,
                              workers=merge_workers(workers), searched=searched)
        except ShardFileError as err:
            raise ShardError(f"--shard-dir {folder}: {err}; rerun the same command to recompute that shard") from None
    finally:
        cluster.close()
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)
