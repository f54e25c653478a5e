"""Transition certificates: for every transition, one exact configuration and the crossing.

A certificate of (s, ri_dir, s') is a configuration in s (every robot's interval and edge
parameter) and the boundary point where robot ri, moving in direction dir from there with
the others fixed, leaves s; just past that point the sequence is s'. The walker knows both:
the sample of the arc it stands on and the cut between that arc and the next.
"""
from __future__ import annotations

from array import array
from fractions import Fraction
from typing import Callable, Sequence

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.geometry.exact import format_number

Config = tuple[tuple[int, Fraction], ...]  # (interval, parameter) per robot
Crossing = tuple[int, Fraction]  # (edge, parameter in [0, 1])


class Recorder:
    """Keeps the first certificate found for each raw transition (src, action, dst) of a walk.

    A record is one int32 row: src, action, dst, the crossing's id, then every robot's interval
    and parameter id (exact values in tables of distinct ones, which walks reuse). The first
    record of each transition wins, as a dict that never overwrites would keep it.
    """

    def __init__(self) -> None:
        self._rows = array("i")
        self._width = 0
        self._param_ids: dict[Fraction, int] = {}
        self.params: list[Fraction] = []
        self._crossing_ids: dict[Crossing, int] = {}
        self.crossings: list[Crossing] = []
        self._index: tuple[np.ndarray, np.ndarray, int, int] | None = None
        self._compacted = 1 << 20  # records kept at the last compaction (at least this many before the next)

    @staticmethod
    def _id(table: dict, values: list, value) -> int:
        hit = table.get(value)
        if hit is None:
            hit = table[value] = len(values)
            values.append(value)
        return hit

    def link(self, m: int, intervals: Sequence[int], params: Sequence[Fraction], x: int, y: int,
             before: tuple[int, Fraction], after: tuple[int, Fraction], crossing: Crossing) -> None:
        """Robot m's arc x (sample ``before``) is followed clockwise by arc y (sample ``after``)."""
        self._width = 4 + 2 * len(intervals)
        ids = [self._id(self._param_ids, self.params, t) for t in params]
        c = self._id(self._crossing_ids, self.crossings, crossing)
        for src, act, dst, (a, t) in ((x, 2 * m, y, before), (y, 2 * m + 1, x, after)):
            ivs, pids = list(intervals), list(ids)
            ivs[m], pids[m] = a, self._id(self._param_ids, self.params, t)
            self._rows.extend((src, act, dst, c, *ivs, *pids))
        self._index = None
        if len(self._rows) > 2 * self._width * self._compacted:
            self._compact()

    def add_permuted(self, k: int, m: int, mapped: np.ndarray) -> None:
        """Certificates of robot m's moves: robot 0's, with the roles of robots 0 and m exchanged."""
        rows = self._table()
        mine = rows[rows[:, 1] < 2]  # a copy: the array can grow once the view is gone
        del rows
        mine[:, 0], mine[:, 2] = mapped[mine[:, 0]], mapped[mine[:, 2]]
        mine[:, 1] += 2 * m
        for base in (4, 4 + k):
            mine[:, [base, base + m]] = mine[:, [base + m, base]]
        self._rows.frombytes(np.ascontiguousarray(mine, dtype=np.int32).tobytes())
        del mine
        self._index = None
        self._compact()

    def tables(self) -> tuple[np.ndarray, list[Fraction], list[Crossing]]:
        """The first records in order, and the parameters and crossings they index (a shard's certificates)."""
        self._compact()
        return self._table().copy(), self.params, self.crossings

    def extend(self, records: np.ndarray, params: Sequence[Fraction], crossings: Sequence[Crossing], offset: int) -> None:
        """Append another walk's ``tables()``, its states numbered from ``offset`` here, its ids remapped."""
        if not len(records):
            return
        k = (records.shape[1] - 4) // 2
        pid = np.array([self._id(self._param_ids, self.params, t) for t in params], dtype=np.int32)
        cid = np.array([self._id(self._crossing_ids, self.crossings, c) for c in crossings], dtype=np.int32)
        rows = np.array(records, dtype=np.int32)
        rows[:, [0, 2]] += offset
        rows[:, 3] = cid[rows[:, 3]]
        rows[:, 4 + k:] = pid[rows[:, 4 + k:]]
        self._width = rows.shape[1]
        self._rows.frombytes(np.ascontiguousarray(rows).tobytes())
        self._index = None

    def _firsts(self) -> tuple[np.ndarray, np.ndarray, int, int]:
        """Sorted codes of the distinct transitions, the position of each one's first record, and the code's radices."""
        table = self._table()
        if not len(table):
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), 1, 1
        n = int(max(table[:, 0].max(), table[:, 2].max())) + 1
        acts = int(table[:, 1].max()) + 1
        code = (table[:, 0].astype(np.int64) * acts + table[:, 1]) * n + table[:, 2]
        del table
        order = np.argsort(code, kind="stable")
        code = code[order]
        first = np.concatenate(([True], code[1:] != code[:-1]))
        return code[first], order[first], acts, n

    def _compact(self) -> None:
        """Drop the records that a first one already covers, keeping the rest in order."""
        _, at, _, _ = self._firsts()
        kept = self._table()[np.sort(at)]
        self._rows = array("i", kept.tobytes())
        del kept
        self._compacted = max(1 << 20, len(self._rows) // max(self._width, 1))
        self._index = None

    def _table(self) -> np.ndarray:
        return np.frombuffer(self._rows, dtype=np.int32).reshape(-1, max(self._width, 1))

    def lookup(self, rows: np.ndarray) -> np.ndarray:
        """The first record (a row as described above) of each (src, action, dst) row."""
        if self._index is None:
            self._index = self._firsts()
        codes, at, acts, n = self._index
        rows = np.asarray(rows, dtype=np.int64).reshape(-1, 3)
        if not len(rows):
            return np.zeros((0, self._width), dtype=np.int32)
        want = (rows[:, 0] * acts + rows[:, 1]) * n + rows[:, 2]
        pos = np.minimum(np.searchsorted(codes, want), max(len(codes) - 1, 0))
        bad = (rows[:, 0] >= n) | (rows[:, 2] >= n) | (rows[:, 1] >= acts)
        if len(codes) == 0 or bool(np.any(bad | (codes[pos] != want))):
            raise KeyError("a transition without a certificate")
        return self._table()[at[pos]]


def point_strings(ev: Events, edge: int, t: Fraction) -> tuple[str, str]:
    p = ev.point_at(edge, t)
    return (format_number(p.x), format_number(p.y))


def point_texts(ev: Events) -> Callable[[int, Fraction], tuple[str, str]]:
    """``point_strings`` with one shared result per distinct (edge, parameter): walks reuse few points."""
    cache: dict[tuple[int, Fraction], tuple[str, str]] = {}

    def point(edge: int, t: Fraction) -> tuple[str, str]:
        key = (edge, t)
        hit = cache.get(key)
        if hit is None:
            hit = cache[key] = point_strings(ev, edge, t)
        return hit

    return point


def for_rows(ev: Events, recorder: Recorder, rows: np.ndarray, old_of: Sequence[int], idle: int) -> tuple:
    """Certificates aligned with the LTS's transition rows (new ids); None for ``idle`` loops.

    Each is ``(robots, crossing)``: the robots' exact coordinates and the crossing point, as strings.
    """
    rows = np.asarray(rows, dtype=np.int64).reshape(-1, 3)
    moving = rows[:, 1] != idle
    old = np.asarray(old_of, dtype=np.int64)
    records = recorder.lookup(np.stack([old[rows[moving, 0]], rows[moving, 1], old[rows[moving, 2]]], axis=1))
    out: list = [None] * len(rows)
    for at, text in zip(np.flatnonzero(moving).tolist(), certificate_texts(ev, recorder, records)):
        out[at] = text
    return tuple(out)


def certificate_texts(ev: Events, recorder: Recorder, records: np.ndarray) -> list:
    """``(robot point texts, crossing point text)`` per record of ``recorder.lookup``, texts shared."""
    point = point_texts(ev)
    k = (records.shape[1] - 4) // 2
    params, crossings = recorder.params, recorder.crossings
    robot_of: dict[tuple[int, int], tuple[str, str]] = {}
    crossing_of: dict[int, tuple[str, str]] = {}
    out = []
    for row in records.tolist():
        robots = []
        for a, pid in zip(row[4:4 + k], row[4 + k:]):
            hit = robot_of.get((a, pid))
            if hit is None:
                hit = robot_of[(a, pid)] = point(ev.intervals[a].edge, params[pid])
            robots.append(hit)
        cross = crossing_of.get(row[3])
        if cross is None:
            cross = crossing_of[row[3]] = point(*crossings[row[3]])
        out.append((tuple(robots), cross))
    return out
