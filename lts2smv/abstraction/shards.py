"""Sharded walks: the partition of the walk work, one shard's task, and the exact merge.

``Walker.run`` walks robot 0 from every cell of the other robots, interval b of the first
other robot after interval b. Every state such a walk records has that robot in interval b
(it stays fixed), so the walks for different b record disjoint states, and the moves they
record link states of the same b. A shard is a contiguous range of b: its walks give exactly
the states with robot 1 in its range, and reading the shards in order appends their states
and rows to one Space exactly as the single-process loop fills it (same ids: first occurrence
in b order). The role exchange, the reachable part, labels and writers then run unchanged.

Shards are contiguous so that the merge is a plain concatenation, one shard at a time; they are
balanced by walk samples (the walk time is about proportional to the number of walks): for
k = 2 the cells of the one other robot in b, for k >= 3 the cells of two other robots with the
first in b (exact for k = 3; for k = 4 the third robot's cells multiply every b alike enough).
"""
from __future__ import annotations

import hashlib
import json
import os
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

import lts2smv
from lts2smv.abstraction import cells
from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.certificates import Recorder
from lts2smv.abstraction.events import Events, compute_events
from lts2smv.abstraction.shard_certificates import certificates_name, read_certificates, write_certificates
from lts2smv.abstraction.shard_labels import shard_labels
from lts2smv.abstraction.shard_files import ShardFileError, add_states, payload, read_shard, shard_name, write_shard
from lts2smv.abstraction.space import unique_rows
from lts2smv.abstraction.statespace import Walker
from lts2smv.collector import paused
from lts2smv.geometry.exact import format_number
from lts2smv.system import RobotSystem
from lts2smv.workers import run_chunks

MANIFEST = "manifest.json"


def interval_weights(ev: Events, k: int, workers: int = 1) -> list[int]:
    """Per interval b of the first other robot: the walk samples it costs (see the module docstring),
    counted on up to ``workers`` processes."""
    geo = Geometry(ev)
    if k == 2:
        return [len(cells.samples_1d(geo, b)) for b in range(geo.m)]
    spans = [range(lo, min(geo.m, lo + 8)) for lo in range(0, geo.m, 8)]
    return [w for part in run_chunks(_sample_counts, spans, geo, workers if len(spans) >= 4 * workers else 1) for w in part]


def _sample_counts(geo: Geometry, span: range) -> list[int]:
    return [sum(1 for _ in cells.samples_of_others(geo, 3, b)) for b in span]


def partition(weights: Sequence[int], n: int) -> list[tuple[int, ...]]:
    """``n`` contiguous non-empty ranges of intervals, cut where the weight prefix passes i/n of the total."""
    m = len(weights)
    if not 1 <= n <= m:
        raise ValueError(f"{n} shards for {m} intervals")
    prefix = [0]
    for w in weights:
        prefix.append(prefix[-1] + max(1, w))
    total = prefix[-1]
    cuts = [0]
    for i in range(1, n):
        target = total * i / n
        j = cuts[-1] + 1
        while j < m - (n - i) and prefix[j] < target:
            j += 1
        if j < m - (n - i) and prefix[j] - target > target - prefix[j - 1] and j - 1 > cuts[-1]:
            j -= 1
        cuts.append(j)
    cuts.append(m)
    return [tuple(range(a, b)) for a, b in zip(cuts, cuts[1:])]


def system_text(system: RobotSystem) -> str:
    """The exact system as canonical text (vertices, robots and names), for the build id."""
    pt = lambda p: [format_number(p.x), format_number(p.y)]  # noqa: E731
    return json.dumps({"vertices": [pt(v) for v in system.vertices], "robots": [pt(r) for r in system.robots],
                       "names": list(system.names)}, sort_keys=True)


@dataclass(frozen=True)
class ShardPlan:
    """A sharded build: its id (system, k, version, shard count, partition) and the shards' intervals."""

    build: str
    k: int
    shards: tuple[tuple[int, ...], ...]
    certify: bool = False  # each shard also writes its certificates (``shard_certificates``)

    def manifest(self, system: RobotSystem) -> dict:
        return {"lts2smv_shards": 1, "build": self.build, "k": self.k, "version": lts2smv.__version__,
                "system_sha256": hashlib.sha256(system_text(system).encode()).hexdigest(),
                "shards": [list(s) for s in self.shards]}

    def expect(self, i: int) -> dict:
        """What shard i's meta must say."""
        return {"build": self.build, "shard": i, "intervals": list(self.shards[i])}


def plan_shards(system: RobotSystem, ev: Events, n: int, workers: int = 1, certify: bool = False) -> ShardPlan:
    k = len(system.robots)
    shards = tuple(partition(interval_weights(ev, k, workers), n))
    ident = {"system": system_text(system), "k": k, "version": lts2smv.__version__, "n": n, "shards": [list(s) for s in shards]}
    if certify:  # another build: its folder also holds certificates
        ident["certify"] = True
    return ShardPlan(hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest(), k, shards, certify)


@dataclass(frozen=True)
class ShardJob:
    """What a worker needs for one shard: the system, the shard's intervals and where to write."""

    system: RobotSystem
    build: str
    index: int
    intervals: tuple[int, ...]
    path: str
    certify: bool = False


def shard_job(system: RobotSystem, plan: ShardPlan, folder: Path, i: int) -> ShardJob:
    """Shard i's job: its intervals and the absolute path of its plain shard file in ``folder``."""
    return ShardJob(system, plan.build, i, plan.shards[i], str((folder / shard_name(i)).resolve()), plan.certify)


_EVENTS: dict[str, Events] = {}


def _events(job: ShardJob) -> Events:
    """The system's events, computed once per worker process and build."""
    ev = _EVENTS.get(job.build)
    if ev is None:
        _EVENTS.clear()
        ev = _EVENTS[job.build] = compute_events(job.system)
    return ev


class PeakRss:
    """Peak resident memory of this process while the block runs (sampled every 20 ms from /proc)."""

    def __enter__(self):
        self.peak = self._rss()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    @staticmethod
    def _rss() -> int:
        try:
            with open("/proc/self/statm") as handle:
                return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        except (OSError, ValueError):
            return 0

    def _sample(self):
        while not self._stop.wait(0.02):
            self.peak = max(self.peak, self._rss())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, self._rss())


def run_shard(job: ShardJob) -> dict:
    """One shard on a worker: its walks, written to its shard file; its counts and figures."""
    return shard_task(_events(job), job)


def shard_task(ev: Events, job: ShardJob) -> dict:
    """The walks and labels of one shard on the system's events, written to its shard file; its figures."""
    start = time.perf_counter()
    cpu = time.process_time()
    with PeakRss() as rss, paused():
        k = len(job.system.robots)
        walker = Walker(ev, k)
        if job.certify:
            walker.recorder = Recorder()
        space = walker.run(only=job.intervals)
        data = payload(space, k)
        data = replace(data, rows=unique_rows(data.rows, max(1, len(data.keys))))  # walks repeat moves: far fewer rows to store
        witness = space.witness
        labels, unsure, why = shard_labels(ev, k, data.keys, witness.__getitem__)
        data = replace(data, labels=labels, unsure=unsure, why=why)
        expect = {"build": job.build, "shard": job.index, "intervals": list(job.intervals)}
        meta = write_shard(Path(job.path), data, expect)
        if job.certify:
            write_certificates(Path(job.path).with_name(certificates_name(job.index)), walker.recorder,
                               {**expect, "plain_sha256": meta["sha256"]})
    return {"shard": job.index, "intervals": list(job.intervals), "states": meta["states"], "rows": meta["rows"], "sha256": meta["sha256"],
            "unsure": int(len(unsure)), "seconds": time.perf_counter() - start, "cpu": time.process_time() - cpu, "peak_rss": rss.peak,
            "pid": os.getpid()}


def certificates_expect(plan: ShardPlan, i: int, meta: dict) -> dict:
    """What shard i's certificate file must say: this build and shard, and its shard file's checksum."""
    return {**plan.expect(i), "plain_sha256": meta.get("sha256")}


def merge_shards(ev: Events, plan: ShardPlan, folder: Path, progress: Callable[[int], None] | None = None) -> Walker:
    """The walked free space of all shards, read one at a time in shard order, roles exchanged.

    Every shard must be present and pass its checks; the states of different shards must be
    distinct (they are, by the partition), so the result is never a silently smaller space.
    """
    walker = Walker(ev, plan.k)
    space = walker.space
    if plan.certify:
        walker.recorder = Recorder()
    for i, intervals in enumerate(plan.shards):
        data, meta = read_shard(folder / shard_name(i), plan.expect(i))
        if data.keys.size and not set(data.keys[:, 1].tolist()) <= set(intervals):
            raise ShardFileError(f"{shard_name(i)} holds states outside its intervals")
        offset = len(space.keys)
        add_states(space, data, shard_name(i))
        rows = data.rows
        space.src.frombytes((rows[:, 0] + offset).astype(np.int64).tobytes())
        space.act.frombytes(rows[:, 1].astype(np.int64).tobytes())
        space.dst.frombytes((rows[:, 2] + offset).astype(np.int64).tobytes())
        if plan.certify:
            walker.recorder.extend(*read_certificates(folder / certificates_name(i), certificates_expect(plan, i, meta)), offset)
        if progress:
            progress(len(intervals))
    if plan.k > 1:
        walker.roles.exchange(space, walker.recorder)
    return walker
