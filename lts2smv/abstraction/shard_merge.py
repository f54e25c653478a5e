"""The low-memory merge of a sharded build: global ids, transitions and labels shard by shard, on disk.

The single-process build numbers the walked states by first occurrence in interval-b order,
and the shards hold disjoint, contiguous ranges of b: so a state's id is its shard's offset
plus its id in the shard, and no id is decided by the driver. What the driver needs globally
is a lookup from key to id, for the other robots' moves (robot 0's moves with the roles
exchanged): the packed key codes of all states, sorted once (8 bytes per state) with their
ids (4 or 8 bytes per state). Then, one shard at a time, every walked row and its role images
become int64 row codes, appended to one bucket file per source shard; each bucket, sorted and
deduplicated, is the next stretch of the sorted transition table (on disk). The reachable part,
the renumbered transitions (sorted chunk by chunk of new ids) and the LTS arrays are memory
mapped; the sequences and witnesses become the NPZ's id tables (``textarray``) block by block.

The result is byte-identical to ``build_lts`` without shards (tests/abstraction/test_shards.py).
Held in memory for the whole merge: the sorted codes and their ids (12 bytes per state), the
per-state row counts and offsets (16), the order, ``new_id`` and the search's ``seen`` mask (17),
its first positions (4, during the search) and the reached states' allowed row counts (4), and the
labels (one byte per proposition), about 58 bytes per state; everything else is one
shard or bucket at a time or memory-mapped temporary files (so are the sequence and witness id
tables, written a block of states at a time).
"""
from __future__ import annotations

import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from lts2smv.abstraction.build import (BUILTIN_MOVES, idle_warning, initial_configuration)
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.keyarray import KeyCodes, SortedCodes, SwapTable, exchanged_keys
from lts2smv.abstraction.labelarray import label_matrix
from lts2smv.abstraction.shard_files import ShardFileError, read_meta, read_shard, shard_name
from lts2smv.abstraction.shard_labels import shard_labels, why_trio
from lts2smv.abstraction.space import spans, unique_rows
from lts2smv.abstraction.statespace import Walker
from lts2smv.abstraction.statetext import StateText
from lts2smv.abstraction.textarray import sequence_rows, witness_points
from lts2smv.geometry.exact import format_number
from lts2smv.lts import LTS, TextRows
from lts2smv.lts_npz import PieceRows
from lts2smv.naming import actions, propositions
from lts2smv.pages import release
from lts2smv.system import RobotSystem
from lts2smv.workers import Background, ahead, run_chunks

UNSET = np.iinfo(np.int32).max
CHUNK = 1 << 17  # states per step of the search and of the renumbering (about 6 rows each: some 10 MB per temporary)


class Scratch:
    """Memory-mapped temporary arrays in one folder (unlinked at once: they vanish with the process).

    Their blocks are reserved when they are made: a sparse file on a full disk is a SIGBUS at the first
    write into a hole, with no message and no clean-up; a reservation fails at once with ENOSPC.
    """

    def __init__(self, folder: Path):
        self.folder = folder

    def array(self, dtype, shape) -> np.ndarray:
        size = int(np.prod(shape)) * np.dtype(dtype).itemsize
        if size == 0:
            return np.zeros(shape, dtype)
        handle = tempfile.TemporaryFile(dir=self.folder, prefix=".merge-")
        try:
            os.posix_fallocate(handle.fileno(), 0, size)
        except BaseException:
            handle.close()
            raise
        return np.memmap(handle, dtype=dtype, mode="r+", shape=shape)

    def file(self):
        return tempfile.TemporaryFile(dir=self.folder, prefix=".merge-")


class WordCodes:
    """Keys packed into one unsigned 64-bit word (the widths of ``KeyCodes``, 64 bits instead of 63)."""

    def __init__(self, widths):
        self.shifts = np.concatenate(([0], np.cumsum(widths)[:-1])).astype(np.uint64)

    def codes(self, matrix: np.ndarray) -> np.ndarray:
        out = np.zeros(len(matrix), np.uint64)
        for col, shift in enumerate(self.shifts):
            out |= matrix[:, col].astype(np.uint64) << shift
        return out


def key_coder(ev: Events, k: int):
    """Codes wide enough for every key of the system (any interval, any pair bits): one uint64 word
    when they fit in 64 bits (fig1d with four robots needs exactly 64), else ``KeyCodes``' words."""
    comparisons = max((len(v) for v in ev.comparisons.values()), default=0)
    pairs = k * (k - 1) // 2
    widest = np.array([[len(ev.intervals) - 1] * k + [(1 << comparisons) - 1] * pairs], np.int64)
    coder = KeyCodes(widest, k)
    if sum(coder.widths) <= 64:
        return WordCodes(coder.widths)
    return coder


class IdLookup(SortedCodes):
    """Key code -> global id, by binary search in the sorted codes of all states."""

    def ids(self, queries: np.ndarray) -> np.ndarray:
        try:
            return self.positions(queries)
        except KeyError:
            raise ShardFileError("a state's image under a role exchange is in no shard (a shard is missing states)") from None


class Merged:
    """The walked free space of all shards, on disk: keys, witness indices, labels, sorted transitions."""

    def __init__(self, ev: Events, k: int, plan, folder: Path, scratch: Scratch, progress=None, workers: int = 1):
        self.ev, self.k, self.plan, self.folder = ev, k, plan, folder
        metas = [read_meta(folder / shard_name(i)) for i in range(len(plan.shards))]
        sizes = [int(m.get("states", -1)) for m in metas]
        self.offsets = np.concatenate(([0], np.cumsum(sizes))).astype(np.int64)
        self.n = n = int(self.offsets[-1])
        self.width = k + k * (k - 1) // 2
        self.acts = 2 * k
        self.coder = key_coder(ev, k)
        self.keys = scratch.array(_key_dtype(ev), (n, self.width))
        self.witness = scratch.array(np.int32, (n, k))
        self.labels = scratch.array(np.bool_, (n, 3 + self.width - k))
        codes = np.zeros(n, np.uint64) if isinstance(self.coder, WordCodes) else None
        code_parts = []
        table: dict = {}
        self.values: list = []
        unsure, why = [], []
        for i, intervals in enumerate(plan.shards):
            data, meta = read_shard(folder / shard_name(i), plan.expect(i))
            lo, hi = int(self.offsets[i]), int(self.offsets[i + 1])
            if len(data.keys) != hi - lo:
                raise ShardFileError(f"{shard_name(i)} changed while it was read")
            if len(data.keys) and not np.isin(data.keys[:, 1], np.array(intervals)).all():
                raise ShardFileError(f"{shard_name(i)} holds states outside its intervals")
            self.keys[lo:hi] = data.keys
            c = self.coder.codes(data.keys)
            if codes is not None:
                codes[lo:hi] = c
            else:
                code_parts.append(c)
            remap = np.array([_value_id(table, self.values, v) for v in data.values], np.int32)
            self.witness[lo:hi] = remap[data.witness] if len(remap) else data.witness
            if data.labels is None:  # a shard written without labels: label it here
                got = shard_labels(ev, k, data.keys, lambda r, d=data: tuple(d.values[j] for j in d.witness[r]))
            else:
                got = (data.labels, data.unsure, data.why)
            self.labels[lo:hi] = got[0]
            unsure.append(got[1] + lo)
            why.append(got[2])
            if progress:
                progress(len(intervals))
        self.unsure = np.concatenate(unsure) if unsure else np.zeros(0, np.int64)
        self.why = np.concatenate(why) if why else np.zeros((0, 6), np.int64)
        self.lookup = IdLookup(codes if codes is not None else np.concatenate(code_parts))
        del codes, code_parts
        twice = self.lookup.repeated()
        if twice is not None:
            a, b = (self.shard_of(x) for x in twice)
            raise ShardFileError(f"{shard_name(b)} repeats states of {shard_name(a)}")
        self._transitions(scratch, workers)

    def shard_of(self, state: int) -> int:
        return int(np.searchsorted(self.offsets, state, side="right")) - 1

    def shard_rows(self, i: int) -> np.ndarray:
        """Shard i's robot-0 rows (local ids), as checked when the shard was read."""
        with np.load(self.folder / shard_name(i), allow_pickle=False) as z:
            return z["rows"]

    def _transitions(self, scratch: Scratch, workers: int) -> None:
        """All rows (robot 0's and their role images), sorted without repeats, as int64 codes on disk.

        Two passes over the shards, each on up to ``workers`` forked processes: every shard's rows
        and role images as codes grouped by the source's shard (``_shard_codes``), then each
        source shard's codes from all shards sorted without repeats (``_bucket_codes``).
        """
        parts = Path(tempfile.mkdtemp(dir=self.folder, prefix=".merge-"))
        try:
            shards = range(len(self.plan.shards))
            cuts = run_chunks(_shard_codes, shards, (self, parts), workers)
            counts = run_chunks(_bucket_codes, shards, (self, parts, cuts), workers)
            self.count = np.concatenate(counts).astype(np.int64) if counts else np.zeros(0, np.int64)
            del counts
            out = scratch.file()
            for b in shards:
                with open(parts / f"sorted-{b}", "rb") as handle:
                    shutil.copyfileobj(handle, out, 1 << 22)
            out.flush()
        finally:
            shutil.rmtree(parts, ignore_errors=True)
        total = int(self.count.sum())
        self.rows = np.memmap(out, dtype=np.int64, mode="r", shape=(total,)) if total else np.zeros(0, np.int64)
        self.starts = np.concatenate(([0], np.cumsum(self.count))).astype(np.int64)

    def drop_rows(self) -> None:
        """Free the transition codes, per-state counts and the key lookup once the rows are renumbered."""
        self.rows = self.starts = self.count = self.lookup = None

    def gather(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(index into ``states``, action, destination) of every row of the given states, in order."""
        sizes = self.count[states]
        code = np.asarray(self.rows[spans(self.starts[states], sizes)])
        release(self.rows)  # the search and the renumbering read every row once: keep none resident
        which = np.repeat(np.arange(len(states)), sizes)
        return which, (code // self.n) % self.acts, code % self.n


def _shard_codes(context: tuple, i: int) -> np.ndarray:
    """Shard i's robot-0 rows and their role images as row codes, ordered by the source's shard,
    written to ``parts/codes-i``; the cut of each source shard in that file."""
    merged, parts = context
    k, n, acts = merged.k, merged.n, merged.acts
    lo, hi = int(merged.offsets[i]), int(merged.offsets[i + 1])
    rows = unique_rows(merged.shard_rows(i), max(hi - lo, 1))
    codes = [((rows[:, 0] + lo) * acts + rows[:, 1]) * n + rows[:, 2] + lo]
    sources = [np.full(len(rows), i, np.int64)]
    keys = np.asarray(merged.keys[lo:hi], np.int64)
    for m, images in exchanged_keys(keys, k, SwapTable(Walker(merged.ev, k).geo)):
        mapped = merged.lookup.ids(merged.coder.codes(images))
        src, dst = mapped[rows[:, 0]], mapped[rows[:, 2]]
        codes.append((src * acts + rows[:, 1] + 2 * m) * n + dst)
        sources.append(np.searchsorted(merged.offsets, src, side="right") - 1)
    code, where = np.concatenate(codes), np.concatenate(sources)
    del codes, sources
    sort = np.argsort(where, kind="stable")
    code, where = code[sort], where[sort]
    code.tofile(parts / f"codes-{i}")
    return np.searchsorted(where, np.arange(len(merged.plan.shards) + 1))


def _bucket_codes(context: tuple, b: int) -> np.ndarray:
    """The codes from every shard whose source is in shard b, sorted without repeats, written to
    ``parts/sorted-b``; the row count of each of shard b's states (int32)."""
    merged, parts, cuts = context
    pieces = []
    for i, cut in enumerate(cuts):
        if cut[b + 1] > cut[b]:
            with open(parts / f"codes-{i}", "rb") as handle:
                handle.seek(8 * int(cut[b]))
                pieces.append(np.fromfile(handle, np.int64, int(cut[b + 1] - cut[b])))
    code = np.sort(np.concatenate(pieces)) if pieces else np.zeros(0, np.int64)
    del pieces
    if len(code):
        code = code[np.concatenate(([True], code[1:] != code[:-1]))]
    code.tofile(parts / f"sorted-{b}")
    lo, hi = int(merged.offsets[b]), int(merged.offsets[b + 1])
    return np.bincount(code // (merged.acts * merged.n) - lo, minlength=hi - lo).astype(np.int32)


def _key_dtype(ev: Events):
    """The narrowest unsigned type holding every interval and pair-bit value of the system's keys."""
    comparisons = max((len(v) for v in ev.comparisons.values()), default=0)
    largest = max(len(ev.intervals) - 1, (1 << comparisons) - 1, 0)
    return next(t for t in (np.uint8, np.uint16, np.uint32, np.int64) if largest <= np.iinfo(t).max)


def _value_id(table: dict, values: list, v) -> int:
    """The global index of an exact parameter (by type too: mpq(1, 2) == Fraction(1, 2))."""
    j = table.get((type(v), v))
    if j is None:
        j = table[(type(v), v)] = len(values)
        values.append(v)
    return j


@dataclass(frozen=True)
class Reached:
    """The states reached from the start, in breadth-first order; each one's count of allowed rows;
    and, when kept, those rows as codes ``act * n + destination`` in the same order, on disk."""

    order: np.ndarray
    allowed: np.ndarray
    n: int
    rows: np.ndarray | None


def reachable(space, start: int, ok: np.ndarray, scratch: Scratch | None = None) -> Reached:
    """Breadth-first order from ``start`` over the allowed rows, as ``reach.reachable`` numbers it; the
    rows are kept (in ``scratch``) so that the renumbering need not gather every state's rows again.

    A layer is taken in chunks of its states; marking a chunk's new states seen before the next
    chunk keeps exactly the first occurrences in the layer's order. The next two chunks' rows are
    gathered in threads meanwhile (``ahead``): numpy lets go of the GIL in the copies and sorts.
    """
    n = space.n
    seen = np.zeros(n, dtype=bool)
    seen[start] = True
    frontier = np.array([start], np.int64)
    layers, counts = [frontier], []
    first = np.full(n, UNSET, np.int32)  # 4 bytes per state: 4 times faster than np.unique's sort
    spill = scratch.file() if scratch is not None else None
    while len(frontier):
        found = []
        chunks = [frontier[lo:lo + CHUNK] for lo in range(0, len(frontier), CHUNK)]
        for chunk, (which, act, dst) in zip(chunks, ahead(space.gather, chunks, 2)):
            mine = ok[act]
            which, act, dst = which[mine], act[mine], dst[mine]
            counts.append(np.bincount(which, minlength=len(chunk)).astype(np.int32))
            if spill is not None:
                spill.write((act * n + dst).tobytes())
            dst = dst[~seen[dst]]
            at = np.arange(len(dst), dtype=np.int32)
            np.minimum.at(first, dst, at)  # each new state's first position (set once: it is seen next)
            new = dst[first[dst] == at]
            seen[new] = True
            found.append(new)
        frontier = np.concatenate(found) if found else np.zeros(0, np.int64)
        if len(frontier):
            layers.append(frontier)
    allowed = np.concatenate(counts)
    rows = None
    if spill is not None:
        spill.flush()
        total = int(allowed.sum(dtype=np.int64))
        rows = np.memmap(spill, dtype=np.int64, mode="r", shape=(total,)) if total else np.zeros(0, np.int64)
    return Reached(np.concatenate(layers), allowed, n, rows)


def merged_lts(system: RobotSystem, ev: Events, plan, folder: Path, policy: str = "free", nudge: bool = False,
               warn: Callable[[str], None] | None = None, progress: Callable[[int], None] | None = None,
               refined: Callable[[Merged, int, tuple, Scratch], LTS] | None = None, stages: dict | None = None, workers: int = 1,
               searched: Callable[[bool], None] | None = None) -> LTS:
    """The LTS of a sharded build from its shard files, without holding all transitions at once.

    Only the built-in policies (``BUILTIN_MOVES``). ``refined(merged, start, config0, scratch)`` builds the
    LTS when some reachable state's covering is unsure and k = 3 or 4 (as ``build_lts`` does); by default the
    shards' refined walks run in this process (``refined_shards``); ``searched(refining)`` is told, after the
    plain search, whether that refined build follows. ``stages``, if given,
    gets the time at the end of each step and the counts (for benchmarks).
    """

    def mark(name: str) -> None:
        if stages is not None:
            stages[name] = time.perf_counter()

    k = plan.k
    names = system.names
    acts = actions(names)
    ok = np.array([a.rsplit("_", 1)[1] in BUILTIN_MOVES[policy] for a in acts], dtype=bool)
    intervals0, params0 = initial_configuration(system, ev, nudge, warn)
    scratch = Scratch(folder)
    merged = Merged(ev, k, plan, folder, scratch, progress, workers)
    start_key = Walker(ev, k).key_of(intervals0, params0)
    start = int(merged.lookup.ids(merged.coder.codes(np.array([start_key], np.int64)))[0])

    mark("merged")
    # The rows are kept for the renumbering unless a refined build (which renumbers its own) may follow.
    reached = reachable(merged, start, ok, None if len(merged.unsure) else scratch)
    order = reached.order
    size = len(order)
    new_id = np.full(merged.n, -1, np.int64)
    new_id[order] = np.arange(size)
    dead = reached.allowed == 0
    idle = len(acts)
    if dead.any() and warn:
        warn(idle_warning(int(dead.sum()), policy))
    mark("searched")

    labels = np.asarray(merged.labels[order])
    start_row, start_unsure = label_matrix(ev, k, np.asarray(merged.keys[start:start + 1], np.int64), lambda r: params0)
    labels[0] = start_row[0]
    labels[:, -1] = dead
    unsure_new = new_id[merged.unsure]
    keep = (unsure_new >= 0) & (merged.unsure != start)
    unsure = sorted(zip(unsure_new[keep].tolist(), map(why_trio, merged.why[keep].tolist())))
    if start_unsure:
        unsure = sorted(unsure + [(0, start_unsure[0][1])])
    if stages is not None:
        stages.update(walked=merged.n, reachable=size, transitions_walked=len(merged.rows), unsure=len(unsure))
    if searched is not None:
        searched(bool(unsure))
    if unsure:  # some covering is not decided by the sequence: the refined build splits those states
        del order, new_id, reached, labels, dead
        config0 = tuple(zip(intervals0, params0))
        if refined is None:  # the shards' refined walks, run in this process
            from lts2smv.abstraction.refined_shards import refined_from_shards

            return refined_from_shards(system, ev, policy, plan, folder, merged, start, config0, scratch, warn)
        return refined(merged, start, config0, scratch)
    text = StateText(ev, names)
    spill = Path(tempfile.mkdtemp(dir=folder, prefix=".merge-"))
    try:  # the sequence ids in a second process while this one renumbers the rows and makes the witnesses
        sequences = Background(_sequence_ids, spill, (text, merged.keys, order), workers > 1)
        if reached.rows is None:  # no unsure state is reachable: search again, keeping the rows
            reached = reachable(merged, start, ok, scratch)
        trans = _renumbered(reached, new_id, dead, idle, scratch)
        del new_id, reached
        merged.drop_rows()
        mark("renumbered")
        acts_out = acts + (("idle",) if dead.any() else ())
        return _assembled(system, ev, merged, order, start, params0, policy, acts_out, labels, trans, scratch, text,
                          sequences)
    finally:
        shutil.rmtree(spill, ignore_errors=True)


def _renumbered(reached: Reached, new_id: np.ndarray, dead: np.ndarray, idle: int, scratch: Scratch) -> np.ndarray:
    """The reachable rows in new ids with idle loops on dead states, sorted: chunk by chunk of new
    sources, the next chunk's codes sorted in a thread while this one's rows are written."""
    order, n = reached.order, reached.n
    size = len(order)
    total = int(reached.allowed.sum(dtype=np.int64)) + int(dead.sum())
    out = scratch.array(np.int64, (total, 3))
    width = idle + 1
    bounds = list(range(0, size, CHUNK))
    reads = np.concatenate(([0], np.cumsum(np.add.reduceat(reached.allowed, bounds, dtype=np.int64))))  # size >= 1

    def codes(c: int) -> np.ndarray:
        lo, hi = bounds[c], min(size, bounds[c] + CHUNK)
        read, count = int(reads[c]), int(reads[c + 1] - reads[c])
        rows = np.asarray(reached.rows[read:read + count])
        release(reached.rows[read:read + count])
        src = np.repeat(np.arange(lo, hi), reached.allowed[lo:hi])
        code = (src * width + rows // n) * size + new_id[rows % n]
        loops = np.flatnonzero(dead[lo:hi]) + lo
        return np.sort(np.concatenate((code, (loops * width + idle) * size + loops)))

    at = 0
    for code in ahead(codes, range(len(bounds))):
        rest = code // size
        out[at:at + len(code)] = np.stack([rest // width, rest % width, code % size], axis=1)
        release(out[at:at + len(code)])
        at += len(code)
    if at != total:
        raise AssertionError(f"{at} transitions renumbered, {total} expected")
    return out


def _assembled(system: RobotSystem, ev: Events, merged: Merged, order: np.ndarray, start: int, params0: Sequence,
               policy: str, acts, labels: np.ndarray, trans: np.ndarray, scratch: Scratch, text: StateText,
               sequences: Background) -> LTS:
    """The LTS over memory-mapped arrays; sequences and witnesses as piece rows (``textarray``), as ``build_lts`` makes them."""
    names = system.names
    k, size = len(names), len(order)
    intervals = scratch.array(np.int32, (size, k))
    edges = scratch.array(np.int32, (size, k))
    edge_of = np.array([iv.edge for iv in ev.intervals], dtype=np.int32)
    for lo in range(0, size, CHUNK):
        rows = np.asarray(merged.keys[order[lo:lo + CHUNK], :k], np.int32)
        intervals[lo:lo + len(rows)] = rows
        edges[lo:lo + len(rows)] = edge_of[rows]
    values = merged.values

    def key(i: int) -> tuple:
        return tuple(merged.keys[order[i]].tolist())

    def params(old: int, row) -> tuple:
        return tuple(params0) if old == start else tuple(values[j] for j in row)

    def witness(i: int):
        old = int(order[i])
        return text.witness(key(i)[:k], params(old, merged.witness[old].tolist()))

    numbers = _WitnessNumbers(merged.witness, order, start, len(values))
    wit_rows = witness_points(text, intervals, numbers, list(values) + list(params0), scratch.array(np.int32, (size, k)))
    seq_rows = _read_sequence_ids(sequences.result(), size)
    return LTS(
        polygon=tuple(tuple(format_number(c) for c in v) for v in system.vertices),
        robots=witness(0),
        names=tuple(names),
        policy=policy,
        actions=acts,
        propositions=propositions(names),
        sequences=TextRows(size, lambda i: text.sequence(key(i)), seq_rows.text, seq_rows.texts, table=seq_rows),
        labels=labels,
        robot_edges=edges,
        robot_intervals=intervals,
        witnesses=TextRows(size, witness, wit_rows.text, wit_rows.texts, table=wit_rows),
        initial=0,
        transitions=trans,
    )


def _sequence_ids(context: tuple, folder: Path) -> tuple[list[str], Path, Path]:
    """The sequence id rows of the merged keys in the new order: the piece table, and the files of
    the flat ids and the offsets (written in ``folder``, read back by ``_read_sequence_ids``)."""
    text, keys, order = context
    with open(folder / "sequence-ids", "w+b") as spill:
        rows = sequence_rows(text, _KeyRows(keys, order), spill=spill)
    np.asarray(rows.offsets, np.int64).tofile(folder / "sequence-offsets")
    return rows.texts_table, folder / "sequence-ids", folder / "sequence-offsets"


def _read_sequence_ids(made: tuple[list[str], Path, Path], size: int) -> PieceRows:
    """``_sequence_ids``' result as piece rows over memory-mapped ids (its files may go at once)."""
    pieces, ids, offsets = made
    offsets = np.fromfile(offsets, np.int64)
    if len(offsets) != size + 1:
        raise AssertionError(f"{len(offsets) - 1} sequence rows for {size} states")
    total = int(offsets[-1])
    flat = np.memmap(ids, dtype=np.int32, mode="r", shape=(total,)) if total else np.zeros(0, np.int32)
    return PieceRows(pieces, flat, offsets)


class _KeyRows:
    """The merged keys in the new state order, a block of rows at a time (what ``sequence_rows`` reads)."""

    def __init__(self, keys: np.ndarray, order: np.ndarray):
        self.keys, self.order = keys, order

    def __len__(self) -> int:
        return len(self.order)

    def __getitem__(self, rows: slice) -> np.ndarray:
        return np.asarray(self.keys[self.order[rows]])


class _WitnessNumbers:
    """Each state's witness value indices in the new order; the start state's parameters are the
    values after the merged ones (``params0`` appended)."""

    def __init__(self, witness: np.ndarray, order: np.ndarray, start: int, base: int):
        self.witness, self.order, self.start, self.base = witness, order, start, base

    def __len__(self) -> int:
        return len(self.order)

    def __getitem__(self, rows: slice) -> np.ndarray:
        olds = self.order[rows]
        out = np.asarray(self.witness[olds], np.int64)
        out[olds == self.start] = np.arange(self.base, self.base + out.shape[1])
        return out
