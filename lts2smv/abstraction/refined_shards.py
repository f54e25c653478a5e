"""The refined build of a sharded build: refined walks per shard on the workers, merged in the driver.

Why a shard's refined work is its own (docs/refinement.md, docs/scale.md): the refinement hook
records pieces only on robot 0's walks between two states of the same walk, and every such walk has
robot 1 fixed in one interval b, so the pieces of shard (b range) link states of that shard only;
the walks from the refined cells of a split box (b, c) or (b1, b2, b3) fix robot 1 in b too. Robot 0's
refined rows of the whole system are therefore the union of the shards'. The single-process build
numbers refined states in order of creation: the plain walks' (b ascending), then the refined cells'
walks (boxes ascending, so b ascending), then the role exchange's, then the unsplit plain states.
Each shard keeps its creations in order, split at the phase boundary, and the merge lays them out
phase by phase, shard by shard: exactly the single-process order. The role exchange, the refined
ids of the unsplit states and everything after run in the driver as ``build_refined`` does.
"""
from __future__ import annotations

import hashlib
from array import array
import os
import pickle
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.keyarray import SortedCodes, SwapTable, exchanged_keys
from lts2smv.abstraction.refined import RefineRecorder, permuted
from lts2smv.abstraction.refined4 import hooked_samples
from lts2smv.abstraction.refined_walks import Hook, walk_refined_cells
from lts2smv.abstraction.shard_files import ShardData, ShardFileError, add_states, read_meta, read_shard, shard_name
from lts2smv.abstraction.shards import PeakRss, ShardJob, ShardPlan, _events, shard_job
from lts2smv.abstraction.statespace import Walker
from lts2smv.collector import paused
from lts2smv.lts import LTS


@dataclass(frozen=True)
class RefinedPart:
    """One shard's refined walk: split triples, refined states and robot 0's refined rows, local ids.

    ``keys[:n_walk]`` (and ``found[:f_walk]``) were created by the plain walks, the rest by the
    walks from the refined cells; ``found`` is in insertion order.
    """

    n_plain: int
    triples: dict
    keys: list
    configs: list
    n_walk: int
    found: list
    f_walk: int


def refined_name(i: int) -> str:
    return f"refined-{i:04d}.pkl"


def write_part(path: Path, part: RefinedPart, meta: dict) -> None:
    """Pickle the part with its meta and the SHA-256 of its bytes; temporary name, then renamed."""
    body = pickle.dumps(part, protocol=pickle.HIGHEST_PROTOCOL)
    meta = {**meta, "sha256": hashlib.sha256(body).hexdigest()}
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as handle:
        pickle.dump((meta, body), handle, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(tmp, path)


def read_part(path: Path, expect: dict) -> RefinedPart:
    """The part of a refined shard file written by this build, or ShardFileError."""
    try:
        with open(path, "rb") as handle:
            meta, body = pickle.load(handle)
    except (OSError, EOFError, pickle.UnpicklingError, ValueError, TypeError) as err:
        raise ShardFileError(f"{path.name} is missing or unreadable ({type(err).__name__})") from None
    if not isinstance(meta, dict) or any(meta.get(k) != v for k, v in expect.items()):
        raise ShardFileError(f"{path.name} belongs to another build or shard")
    if hashlib.sha256(body).hexdigest() != meta.get("sha256"):
        raise ShardFileError(f"{path.name} fails its checksum")
    with paused():
        return pickle.loads(body)


def run_refined_shard(job: ShardJob) -> dict:
    """A shard's refined walk on a worker (its plain shard file must exist): written next to it."""
    return refined_shard_task(_events(job), job)


def refined_shard_task(ev: Events, job: ShardJob) -> dict:
    """``run_refined_shard`` on the system's events; its figures."""
    start, cpu = time.perf_counter(), time.process_time()
    plain_path = Path(job.path)
    expect = {"build": job.build, "shard": job.index, "intervals": list(job.intervals)}
    with PeakRss() as rss, paused():
        data, meta = read_shard(plain_path, expect)
        part = refined_part(ev, len(job.system.robots), job.intervals, data)
        write_part(plain_path.with_name(refined_name(job.index)), part, {**expect, "plain_sha256": meta["sha256"]})
    return {"shard": job.index, "intervals": list(job.intervals), "refined": len(part.keys), "found": len(part.found),
            "seconds": time.perf_counter() - start, "cpu": time.process_time() - cpu, "peak_rss": rss.peak,
            "pid": os.getpid()}


def refined_part(ev: Events, k: int, intervals: Sequence[int], data: ShardData) -> RefinedPart:
    """The refined walk of the shard's intervals from its plain shard file ``data``; only the states
    ``data.unsure`` (covering left undecided by the labels) can have split triples."""
    n_plain = len(data.keys)
    if len(data.unsure) == 0:  # no split state: no piece is recorded and no split box exists
        return RefinedPart(n_plain, {}, [], [], 0, [], 0)
    walker, rec = hooked_walks(ev, k, intervals, data)
    n_walk, f_walk = len(rec.keys), len(rec.found)
    triples = {x: t for x in sorted(rec.candidates) if (t := rec.triples_of(x))}
    walk_refined_cells(walker, rec, k)
    space = walker.space
    if len(space.keys) != n_plain or not _within(space.walked_rows(), data.rows, n_plain):
        raise ShardFileError(f"intervals {intervals[0]}-{intervals[-1]}: the refined walks found plain states or "
                             f"moves the plain walks missed")
    return RefinedPart(n_plain, triples, rec.keys, rec.configs, n_walk, list(rec.found.items()), f_walk)


def hooked_walks(ev: Events, k: int, intervals: Sequence[int], data: ShardData) -> tuple[Walker, RefineRecorder]:
    """Robot 0's plain walks of the shard that can meet split states, with the refinement hook.

    A walk meets split states only if its fixed robots' box (intervals of robots 1..k-1) is one of
    the unsure states' boxes; other walks record no refined state and no piece, and inside a box
    only the moves near the unsure states' intervals can (``near_unsure``). The Space starts as the
    file's (its ids), and those boxes' samples are walked in ``Walker.run``'s order, so the refined
    states and pieces come out as the whole shard's hooked walk makes them.
    """
    walker = Walker(ev, k)
    add_states(walker.space, data, f"the plain shard file of intervals {intervals[0]}-{intervals[-1]}")
    rec = RefineRecorder(ev, k, walker.space)
    rec.candidates = frozenset(data.unsure.tolist())
    walker.recorder = Hook(rec)
    near = near_unsure(data.keys[data.unsure, :k], len(ev.intervals))
    groups = walked_groups(rec, data, near, k) if k == 4 else None
    others = range(1, k)
    for b in intervals:
        samples = walker.samples_of_others(b, within=near)
        if groups is not None:
            samples = hooked_samples(walker, groups, samples)
        for sample in samples:
            walker.walk(0, dict(zip(others, sample)), within=near[tuple(c for c, _ in sample)])
    return walker, rec


def walked_groups(rec: RefineRecorder, data: ShardData, near: dict, k: int) -> dict:
    """Box -> {robot 0's interval walked there: the split triples of the box's states in it}."""
    groups = {box: {a: set() for a in sorted(within)} for box, within in near.items()}
    for x, (a, *box) in zip(data.unsure.tolist(), data.keys[data.unsure, :k].tolist()):
        groups[tuple(box)][a].update(rec.triples_of(x))
    return groups


def near_unsure(keys: np.ndarray, count: int) -> dict[tuple[int, ...], frozenset[int]]:
    """Box of the others -> robot 0's intervals of the unsure states in it, with their neighbours.

    Robot 0's walk in a box records pieces only on moves with an unsure end, and each such move has
    both ends in those intervals: ``walk(..., within=...)`` walks them alone, in the full walk's order.
    """
    near: dict[tuple[int, ...], set[int]] = {}
    for a, *box in keys.tolist():
        near.setdefault(tuple(box), set()).update(((a - 1) % count, a, (a + 1) % count))
    return {box: frozenset(v) for box, v in near.items()}


def _within(rows: np.ndarray, known: np.ndarray, n: int) -> bool:
    """Whether every (src, act, dst) row of ``rows`` is one of ``known`` (ids below n)."""
    acts = 1 + int(max(rows[:, 1].max(initial=0), known[:, 1].max(initial=0)))
    want, have = ((r[:, 0] * acts + r[:, 1]) * n + r[:, 2] for r in (rows, known))
    try:  # sorted once, then a binary search per row (np.isin, sorting both together, is 6 to 13 times slower)
        SortedCodes(have).positions(want)
    except KeyError:
        return False
    return True


def refined_recorder(ev: Events, k: int, n_plain: int, parts: Sequence[RefinedPart]) -> RefineRecorder:
    """The single-process build's recorder after the walks, from the shards' parts (module docstring)."""
    rec = RefineRecorder(ev, k, None)
    offsets, at = [], 0
    for part in parts:
        offsets.append(at)
        at += part.n_plain
    if at != n_plain:
        raise ShardFileError(f"the refined shards hold {at} plain states, the shards {n_plain}")
    for part, off in zip(parts, offsets):
        rec.triples.update((x + off, t) for x, t in part.triples.items())
    rec.candidates = frozenset(rec.triples)
    first, second = [], []  # per part: global id of its first state of each phase
    n0 = sum(p.n_walk for p in parts)
    at0, at1 = 0, n0
    for part in parts:
        first.append(at0)
        second.append(at1)
        at0 += part.n_walk
        at1 += len(part.keys) - part.n_walk
    for phase in (0, 1):
        for part, off in zip(parts, offsets):
            span = range(part.n_walk) if phase == 0 else range(part.n_walk, len(part.keys))
            for r in span:
                x, values = part.keys[r]
                rec.ids[(x + off, values)] = len(rec.keys)
                rec.keys.append((x + off, values))
                rec.configs.append(part.configs[r])
    for phase in (0, 1):
        for i, part in enumerate(parts):
            def g(r: int, i=i, part=part) -> int:
                return first[i] + r if r < part.n_walk else second[i] + r - part.n_walk

            span = part.found[:part.f_walk] if phase == 0 else part.found[part.f_walk:]
            for (s, a, d), value in span:
                rec.found[(g(s), a, g(d))] = value
    return rec


def refined_from_shards(system, ev: Events, policy: str, plan: ShardPlan, folder: Path, merged, start_plain: int,
                        config0, scratch, warn=None, run: Callable[[list[ShardJob]], None] | None = None) -> LTS:
    """The refined LTS of a sharded build from its merged plain arrays ``merged`` (``shard_merge.Merged``):
    the refined shard files missing are made by ``run(jobs)`` (in this process by default; called once, also
    with no job, before the assembly), their
    records laid out in creation order, roles exchanged, then assembled; byte for byte ``build_refined``'s LTS."""
    from lts2smv.abstraction.refined_build import refined_lts

    expects, parts, jobs = [], [], []
    for i, intervals in enumerate(plan.shards):
        plain = read_meta(folder / shard_name(i))
        expects.append({"build": plan.build, "shard": i, "intervals": list(intervals), "plain_sha256": plain.get("sha256")})
        try:
            parts.append(read_part(folder / refined_name(i), expects[i]))
        except ShardFileError:
            parts.append(None)
            jobs.append(shard_job(system, plan, folder, i))
    if run is None:
        for job in jobs:
            run_refined_shard(job)
    else:
        run(jobs)
    with paused():
        for job in jobs:
            parts[job.index] = read_part(folder / refined_name(job.index), expects[job.index])
        k = plan.k
        rec = refined_recorder(ev, k, merged.n, parts)
        del parts  # the recorder holds what the rest needs: the parts' lists would stay beside it to the end
        found = exchange_roles(rec, ev, merged)
        split = np.zeros(merged.n, bool)
        split[np.fromiter(rec.triples, np.int64, len(rec.triples))] = True
        return refined_lts(system, ev, policy, merged, rec, split, start_plain, config0, scratch, False, warn, found)


def exchange_roles(rec: RefineRecorder, ev: Events, merged) -> np.ndarray:
    """Every refined row: robot 0's (the recorder's, whose configurations are then dropped) and the
    other robots' (robot 0's with roles exchanged, ``refined.permuted``), each plain state's image
    looked up among the merged keys, only for the states robot 0's refined rows touch."""
    k = rec.k
    rows = array("q", (v for row in rec.found for v in row))
    xs = sorted({rec.keys[rid][0] for (s, a, d) in rec.found for rid in (s, d)})
    if xs:
        keys = np.asarray(merged.keys[np.array(xs, np.int64)], np.int64)
        for m, exchanged in exchanged_keys(keys, k, SwapTable(Walker(ev, k).geo)):
            images = merged.lookup.ids(merged.coder.codes(exchanged))
            permuted(rec, k, m, dict(zip(xs, images.tolist())), lambda row, _c, _x: rows.extend(row))
    rec.found.clear()
    return np.frombuffer(rows, np.int64).reshape(-1, 3)
