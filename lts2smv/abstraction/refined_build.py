"""The LTS of a system some of whose states must be split (three robots, Lemma 1 fails).

Called by ``build_lts`` only when a reachable state's covering is not decided by its sequence,
so every LTS that builds without splitting is produced by the plain path, byte for byte.
"""
from __future__ import annotations

import shutil
import tempfile
from itertools import chain
from pathlib import Path

import numpy as np

from lts2smv.abstraction.build import (BUILTIN_MOVES, actions, bfs_transitions, idle_warning, policy_filter, propositions,
                                      with_idle)
from lts2smv.abstraction.certificates import certificate_texts, point_texts
from lts2smv.abstraction.policy import resolve_policy
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.labelarray import open_choices
from lts2smv.abstraction.labels import StateLabeler
from lts2smv.abstraction.refined import robots_of
from lts2smv.abstraction.refined_ids import RefinedIds
from lts2smv.abstraction.refined_walks import refined_walk
from lts2smv.abstraction.shard_labels import shard_labels
from lts2smv.abstraction.shard_merge import (CHUNK, Scratch, _read_sequence_ids, _renumbered, _sequence_ids, _value_id,
                                            reachable)
from lts2smv.abstraction.statetext import StateText
from lts2smv.abstraction.textarray import witness_points
from lts2smv.abstraction.space import spans
from lts2smv.geometry.exact import format_number
from lts2smv.lts import LTS, TextRows
from lts2smv.lts_npz import PieceRows, _dump
from lts2smv.workers import Background

FORK_STATES = 200_000  # from this many reachable states the plain sequence pieces are made in a second process


def bracket(ev: Events, names, config, trio, unseen: bool) -> str:
    """``[r1>p9 r2>p6 r3>p3: +]``: the triple's windows, + when their triangle is in all three pockets."""
    windows = " ".join(f"{names[r]}>p{ev.pockets[config[r][0]][idx].pivot + 1}" for r, idx in robots_of(trio))
    return f"[{windows}: {'+' if unseen else '-'}]"


def _covering(labeler: StateLabeler, cfg, bits, triples, values) -> bool:
    """Covering of a split state: with three robots uncovered iff some split triple is unseen; with
    four, decided per choice of pockets (``refined4.covering_from_values``)."""
    if labeler.k == 3:
        return not any(values)
    from lts2smv.abstraction.refined4 import covering_from_values

    return covering_from_values(labeler, [a for a, _ in cfg], [t for _, t in cfg], bits, dict(zip(triples, values)))


def _allowed_for(policy: str, names, ev: Events, acts, view_of):
    """The BFS row filter of a policy (as in ``build_lts``), on refined states."""
    if policy in BUILTIN_MOVES:
        ok = np.array([a.rsplit("_", 1)[1] in BUILTIN_MOVES[policy] for a in acts], dtype=bool)
        return lambda s, mine: mine[ok[mine[:, 1]]]
    return policy_filter(policy, resolve_policy(policy), names, ev, acts, view_of)


def _certificates(rec, ev: Events, rows: np.ndarray, old_of: list[int], plain_of: np.ndarray, idle: int) -> tuple:
    """One certificate per transition row (None for idle loops), in the order of ``rows``.

    A row between refined states has its own record; the others have the plain walk's.
    """
    plain = rec.certificates
    out: list = [None] * len(rows)
    pending = []  # (row position, plain row) of rows certified by the plain walk
    refined = []  # (row position, configuration, crossing)
    for n, (s, a, d) in enumerate(rows.tolist()):
        if a == idle:
            continue
        src, dst = old_of[s], old_of[d]
        hit = rec.found.get((src, a, dst))
        if hit is None:
            pending.append((n, (int(plain_of[src]), a, int(plain_of[dst]))))
        else:
            refined.append((n, hit))
    if pending:
        records = plain.lookup(np.array([r for _, r in pending], dtype=np.int64))
        for (n, _), text in zip(pending, certificate_texts(ev, plain, records)):
            out[n] = text
    point = point_texts(ev)
    for n, (config, (edge, u)) in refined:
        out[n] = (tuple(point(ev.intervals[b].edge, t) for b, t in config), point(edge, u))
    return tuple(out)


class SpacePlain:
    """A walked Space as the plain arrays the refined assembly reads (those ``shard_merge.Merged`` holds)."""

    def __init__(self, space, ev: Events, k: int):
        self.n = n = len(space.keys)
        self.keys = space.key_matrix()
        table: dict = {}
        self.values: list = []
        self.witness = np.array([[_value_id(table, self.values, v) for v in w] for w in space.witness],
                                np.int32).reshape(n, k)
        self.labels, self.unsure, _ = shard_labels(ev, k, self.keys, space.witness.__getitem__)
        self.rows = space.transitions()
        self.count = np.bincount(self.rows[:, 0], minlength=n)
        self.starts = np.concatenate(([0], np.cumsum(self.count))).astype(np.int64)

    def gather(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(index into ``states``, action, destination) of every row of the given states, in order."""
        sizes = self.count[states]
        at = spans(self.starts[states], sizes)
        return np.repeat(np.arange(len(states)), sizes), self.rows[at, 1], self.rows[at, 2]

    def drop_rows(self) -> None:
        self.rows = self.starts = self.count = None


def build_refined(system, ev: Events, policy: str, config0, certify: bool = False, warn=None, progress=None,
                  complete: bool = True) -> LTS:
    """Walk again with the refinement hook (every plain state and refined piece, in this process), then assemble."""
    k = len(system.robots)
    walker, rec = refined_walk(ev, k, certify, progress, complete)
    plain = SpacePlain(walker.space, ev, k)
    split = np.array([bool(rec.triples_of(x)) for x in range(plain.n)], dtype=bool)
    start_plain = walker.space.index[walker.key_of([a for a, _ in config0], [t for _, t in config0])]
    return refined_lts(system, ev, policy, plain, rec, split, start_plain, config0, Scratch(Path(tempfile.gettempdir())),
                       certify, warn)


def refined_lts(system, ev: Events, policy: str, plain, rec, split: np.ndarray, start_plain: int, config0,
                scratch: Scratch, certify: bool = False, warn=None, found: np.ndarray | None = None) -> LTS:
    """The refined LTS from the plain states' arrays ``plain`` (a ``SpacePlain`` or a sharded build's
    ``Merged``) and the recorder after the role exchange (its rows ``found``, if not the recorder's):
    search, labels, sequences, witnesses."""
    k = len(system.robots)
    names = system.names
    ids = RefinedIds(plain, rec, split, start_plain, config0, found)
    labeler = StateLabeler(ev, k)

    def config(rid: int):
        cfg = ids.config_of(rid)
        if cfg is None:
            x = int(ids.plain_of[rid])
            cfg = tuple(zip(plain.keys[x][:k].tolist(), (plain.values[j] for j in plain.witness[x].tolist())))
        return cfg

    def covering_of(rid: int) -> bool:
        x = int(ids.plain_of[rid])
        return _covering(labeler, config(rid), tuple(plain.keys[x][k:].tolist()), rec.triples_of(x), ids.values_of(rid))

    def labels_of(rid: int):
        cfg = config(rid)
        lab = labeler.labels([a for a, _ in cfg], [t for _, t in cfg], tuple(plain.keys[int(ids.plain_of[rid])][k:].tolist()))
        if ids.values_of(rid) or lab.unsure:
            lab = lab._replace(covering=covering_of(rid), unsure=())
        return lab

    def view_of(rid: int):
        cfg = config(rid)
        return [a for a, _ in cfg], [t for _, t in cfg], labels_of(rid)

    acts = actions(names)
    idle = len(acts)
    order, trans, dead = _search(ids, policy, acts, names, ev, view_of, scratch, warn)
    plain.drop_rows()  # nothing reads the plain rows or looks keys up after the search
    acts_out = acts + (("idle",) if dead.any() else ())
    xs = ids.plain_of[order]
    text = StateText(ev, names)
    spill = Path(tempfile.mkdtemp(dir=scratch.folder, prefix=".refined-"))
    try:  # the plain sequence pieces in a second process while this one makes witnesses and labels
        pieces = Background(_sequence_ids, spill, (text, plain.keys, xs), len(order) >= FORK_STATES)
        numbers, values = _witness_numbers(plain, ids, order, xs, scratch)
        intervals = scratch.array(np.int32, (len(order), k))
        for lo in range(0, len(order), CHUNK):
            intervals[lo:lo + CHUNK] = np.asarray(plain.keys[xs[lo:lo + CHUNK], :k], np.int32)
        wit_rows = witness_points(text, intervals, numbers, values, scratch.array(np.int32, (len(order), k)))
        labels = _label_rows(plain, order, xs, lambda rids: split_coverings(ev, k, plain, rec, ids, rids), dead)
        seq_rows = _sequence_rows(ev, names, _read_sequence_ids(pieces.result(), len(order)), rec, ids, order, xs,
                                  config, scratch)
    finally:
        shutil.rmtree(spill, ignore_errors=True)
    edge_of = np.array([iv.edge for iv in ev.intervals], dtype=np.int32)

    def witness(i: int):
        cfg = config(int(order[i]))
        return text.witness([a for a, _ in cfg], [t for _, t in cfg])

    return LTS(
        polygon=tuple(tuple(format_number(c) for c in v) for v in system.vertices),
        robots=witness(0),
        names=tuple(names),
        policy=policy,
        actions=acts_out,
        propositions=propositions(names),
        sequences=TextRows(len(order), seq_rows.value, seq_rows.text, seq_rows.texts, table=seq_rows),
        labels=labels,
        robot_edges=edge_of[intervals],
        robot_intervals=intervals,
        witnesses=TextRows(len(order), witness, wit_rows.text, wit_rows.texts, table=wit_rows),
        initial=0,
        transitions=trans,
        certificates=_certificates(rec, ev, trans, order.tolist(), ids.plain_of, idle) if certify else None,
    )


def _search(ids: RefinedIds, policy: str, acts, names, ev: Events, view_of, scratch: Scratch, warn):
    """(BFS order of refined ids, the reachable rows in new ids with idle loops, sorted; dead states)."""
    idle = len(acts)
    if policy in BUILTIN_MOVES:  # on arrays, a chunk of states at a time (as the plain sharded merge)
        ok = np.array([a.rsplit("_", 1)[1] in BUILTIN_MOVES[policy] for a in acts], dtype=bool)
        reached = reachable(ids, ids.start, ok, scratch)
        order = reached.order
        new_id = np.full(ids.n, -1, np.int64)
        new_id[order] = np.arange(len(order))
        dead = reached.allowed == 0
        if dead.any() and warn:
            warn(idle_warning(int(dead.sum()), policy))
        return order, _renumbered(reached, new_id, dead, idle, scratch), dead
    parts = []  # a policy of the user's: every row, then the policy's choice per reached state
    for lo in range(0, ids.n, CHUNK):
        which, act, dst = ids.gather(np.arange(lo, min(ids.n, lo + CHUNK)))
        parts.append(np.stack([which + lo, act, dst], axis=1))
    rows = np.concatenate(parts) if parts else np.zeros((0, 3), np.int64)
    offsets = np.searchsorted(rows[:, 0], np.arange(ids.n + 1))
    order, kept, dead = bfs_transitions(ids.start, rows, offsets, _allowed_for(policy, names, ev, acts, view_of), ids.n)
    trans, _ = with_idle(kept, dead, idle, policy, warn)
    return np.asarray(order, np.int64), LTS.sorted_rows(trans), dead


def _label_rows(plain, order: np.ndarray, xs: np.ndarray, coverings, dead: np.ndarray) -> np.ndarray:
    """The label matrix of the reachable refined states, in BFS order: a state's labels are its plain
    state's (labelled once per pair cell by the shards), except covering where the sequence leaves
    it open: those states (the split ones) get it from their values (``coverings`` of their ids)."""
    labels = np.asarray(plain.labels[xs]).copy()
    at = np.flatnonzero(np.isin(xs, plain.unsure))
    labels[at, 1] = coverings(order[at])
    labels[:, -1] = dead
    return labels


def split_coverings(ev: Events, k: int, plain, rec, ids: RefinedIds, rids: np.ndarray) -> np.ndarray:
    """Covering of the refined states ``rids`` from their split triples' values.

    Three robots: uncovered iff some split triple is unseen. Four: per plain state, once, the
    choices only its undecided triples leave open (``labelarray.open_choices``, at its witness:
    a decided triple's verdict is the same at every configuration of the state); a refined state
    is uncovered iff all the triples of one of them have the value +.
    """
    out = np.ones(len(rids), dtype=bool)
    if k == 3:
        for n, rid in enumerate(rids.tolist()):
            out[n] = not any(ids.values_of(rid))
        return out
    xs = ids.plain_of[rids]
    by_plain = np.argsort(xs, kind="stable")
    for lo in range(0, len(rids), CHUNK):
        part = by_plain[lo:lo + CHUNK]
        uniq, inv = np.unique(xs[part], return_inverse=True)
        witness = plain.witness[uniq]
        opens = open_choices(ev, k, np.asarray(plain.keys[uniq]),
                             lambda r: [plain.values[j] for j in witness[r].tolist()])
        for n, u, rid in zip(part.tolist(), inv.reshape(-1).tolist(), rids[part].tolist()):
            choices = opens[u]
            if choices is None:
                out[n] = False
            elif choices:
                values = dict(zip(rec.triples_of(int(uniq[u])), ids.values_of(rid)))
                out[n] = not any(all(values[t] for t in choice) for choice in choices)
    return out


def _witness_numbers(plain, ids: RefinedIds, order: np.ndarray, xs: np.ndarray, scratch: Scratch):
    """Each reachable refined state's witness as value numbers: its plain state's witness, or, for a
    state with its own configuration (met by a refined walk, or the initial one), that configuration's
    parameters appended to the plain values."""
    k = ids.rec.k
    numbers = scratch.array(np.int32, (len(order), k))
    for lo in range(0, len(order), CHUNK):
        numbers[lo:lo + CHUNK] = plain.witness[xs[lo:lo + CHUNK]]
    values = list(plain.values)
    table = {(type(v), v): j for j, v in enumerate(values)}
    own = np.flatnonzero((order < ids.created) | (order == ids.start))
    mine = [_value_id(table, values, t) for i in own.tolist() for _, t in ids.config_of(int(order[i]))]
    numbers[own] = np.array(mine, np.int32).reshape(len(own), k)  # at once: a row at a time is a call per row
    return numbers, values


def _sequence_rows(ev: Events, names, base: PieceRows, rec, ids: RefinedIds, order: np.ndarray, xs: np.ndarray,
                   config, scratch: Scratch) -> PieceRows:
    """Each refined state's sequence text as pieces: its plain state's (``base``: ``sequence_rows`` of the
    keys), and for a split state one piece per split triple's bracket before the closing ``]``."""
    split_rows = np.flatnonzero(ids.split[xs])
    if not len(split_rows):
        return base
    pieces = list(base.texts_table)
    number = {p: j for j, p in enumerate(pieces)}

    def piece(p: str) -> int:
        j = number.get(p)
        if j is None:
            j = number[p] = len(pieces)
            pieces.append(p)
        return j

    marks_of: dict = {}

    def mark(cfg, trio, v) -> int:
        """The piece of a triple's bracket: it depends on the triple, its value and its robots' intervals."""
        key = (trio, v, *(cfg[r][0] for r, _ in robots_of(trio)))
        hit = marks_of.get(key)
        if hit is None:
            hit = marks_of[key] = piece("," + _dump(bracket(ev, names, cfg, trio, v)))
        return hit

    old = base.offsets
    tails = []  # per split row: the pieces that replace its last one
    for i in split_rows.tolist():
        rid = int(order[i])
        last = pieces[int(base.flat[old[i + 1] - 1])]
        head = [piece(last[:-1])] if last != "]" else []
        cfg = config(rid)
        marks = [mark(cfg, trio, v) for trio, v in zip(rec.triples_of(int(xs[i])), ids.values_of(rid))]
        tails.append(head + marks + [piece("]")])
    lengths = np.fromiter(map(len, tails), np.int64, len(tails))
    sizes = np.diff(old)
    sizes[split_rows] += lengths - 1
    offsets = np.zeros(len(sizes) + 1, np.int64)
    np.cumsum(sizes, out=offsets[1:])
    flat = scratch.array(np.int32, (int(offsets[-1]),))
    shift = offsets[:-1] - old[:-1]
    # Every piece moves by its row's shift; a split row's last one lands where its tail starts, written over after.
    for lo in range(0, len(sizes), CHUNK):
        hi = min(len(sizes), lo + CHUNK)
        a, b = int(old[lo]), int(old[hi])
        flat[np.arange(a, b) + np.repeat(shift[lo:hi], np.diff(old[lo:hi + 1]))] = base.flat[a:b]
    flat[spans(offsets[split_rows + 1] - lengths, lengths)] = np.fromiter(chain.from_iterable(tails), np.int32,
                                                                          int(lengths.sum()))
    return PieceRows(pieces, flat, offsets)
