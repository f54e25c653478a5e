"""``lts2smv validate --certificates``: replay every stored transition certificate exactly.

A certificate of (s, ri_dir, s') is a configuration and a crossing point. It is confirmed
when, with the independent geometry of ``validate_geometry`` (no builder event logic):

* the configuration is generic and its sequence is s (with the refinement tokens of a split
  state, see ``validate.refined``);
* moving ri in direction dir from there to the crossing point, the sequence stays s;
* just past the crossing point it is s'.

The middle claim is decided exactly, not by sampling: while ri moves along the boundary with
the others fixed, the sequence can change only where two of its points coincide or a window of
ri appears, vanishes or changes where it ends; every such place has ri on a line through a
reflex vertex (a pivot) and a vertex or a fixed point of the sequence, or ri on a fixed point.
For refined states the sign tokens also change where a window of ri passes the crossing of
two other robots' windows: those crossings are points of the same kind (ri on a line through a
pivot and the crossing). Those lines cut ri's path at finitely many rational *candidates* (only lines through points
the pivot sees can matter); between consecutive candidates the sequence is constant.
Observing ri at the midpoint of every piece between the start and the crossing, and of the
piece just past the crossing, therefore decides which states ri passes through. (A momentary
coincidence at a candidate with the same sequence on both sides is not a change of state.)
The start itself is observed exactly when it is a candidate, else it has its piece's sequence.

Certificates are replayed in groups: all those of one mover with the others at the same
coordinates share one ``loop.Loop`` (the candidates of the whole boundary and the observation
of each piece, computed once), which is what makes the replay fast.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from gmpy2 import mpq

from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point
from lts2smv.lts import LTS
from lts2smv.validating.context import Context, coordinate
from lts2smv.validating.geometry import ZERO, Spot
from lts2smv.validating.lean import CertificateTable
from lts2smv.validating.loop import Loop, Statics, window_crossings
from lts2smv.workers import run_chunks

__all__ = ["CertificateReport", "KINDS", "check_certificates", "window_crossings"]

KINDS = ("missing_certificate", "bad_start", "left_early", "wrong_target")
KEEP = 25
CHUNK = 2000  # certificates per chunk of work (whole groups)


@dataclass
class CertificateReport:
    transitions: int
    confirmed: int
    counts: dict[str, int]
    examples: dict[str, list[dict]]
    seconds: float
    workers: int

    @property
    def violations(self) -> int:
        return sum(self.counts.values())

    @property
    def rate(self) -> float:
        return self.transitions / self.seconds if self.seconds > 0 else float("inf")

    def to_dict(self) -> dict:
        return {
            "transitions": self.transitions,
            "confirmed": self.confirmed,
            "violations": self.violations,
            "counts": self.counts,
            "examples": self.examples,
            "seconds": round(self.seconds, 3),
            "transitions_per_second": round(self.rate, 1),
            "workers": self.workers,
        }


@dataclass
class _Job:
    ctx: Context
    rows: object  # (T, 3) transition rows: a numpy array or a list of tuples
    certificates: object  # indexable by row: (robot points, crossing) or None; e.g. a lean.CertificateTable
    actions: tuple[str, ...]
    sequences: list[tuple[str, ...]]
    statics: Statics | None = None  # set by check_certificates
    located: dict = field(default_factory=dict)  # coordinate strings -> (point, spot, coordinate)
    movers: dict = field(default_factory=dict)  # action id -> (robot, +1 clockwise / -1 counterclockwise)
    ids: list[int] = field(default_factory=list)  # state -> the id ``ctx.states`` gives its sequence

    def __post_init__(self) -> None:
        # States are compared by sequence: the loop's observations are looked up in ctx.states.
        self.ids = [self.ctx.states[q] for q in self.sequences]
        for a, action in enumerate(self.actions):
            name, direction = action.rsplit("_", 1) if "_" in action else (action, "")
            if name in self.ctx.names:
                self.movers[a] = (self.ctx.names.index(name), 1 if direction == "cw" else -1)


def _locate(job: _Job, text: tuple[str, str]) -> tuple[Point, Spot | None, object]:
    """The exact point of a coordinate pair, its boundary spot and coordinate (None off the boundary); memoised."""
    hit = job.located.get(text)
    if hit is None:
        p = Point(mpq(parse_number(text[0])), mpq(parse_number(text[1])))
        spot = job.ctx.geo.spot_of(p)
        hit = (p, spot, None if spot is None else mpq(coordinate(spot)))
        if len(job.located) > 200_000:
            job.located.clear()
        job.located[text] = hit
    return hit


def _pieces(loop: Loop, u0, sign: int, goal) -> tuple[list[int], int]:
    """The pieces the mover passes from u0 to the crossing at distance ``goal`` > 0, and the piece just past it."""
    n, m = loop.n, len(loop.cuts)
    i0, start_on = loop.index(u0)
    ug = (u0 + sign * goal) % n
    j, end_on = loop.index(ug)
    if sign > 0:
        first, last, target = i0, (j - 1 if end_on else j), j
        room = (loop.cuts[(i0 + 1) % m] - u0) % n or n  # from u0 to the end of its piece
    else:
        first = i0 - 1 if start_on else i0
        last, target = j, (j - 1 if end_on else j)
        room = (u0 - loop.cuts[first % m]) % n or n
    if goal <= room:
        count = 1
    else:
        count = ((last - first) * sign) % m + 1
        if count == 1:
            count = m  # all the way round into the first piece again
    return [first + sign * c for c in range(count)], target


def check_one(job: _Job, i: int, loop: Loop | None = None) -> tuple[str, dict] | None:
    """None when certificate i confirms its transition, else (kind, details).

    ``loop`` is the loop of i's mover with the others where i's certificate puts them (made here if not given)."""
    src, act, dst = (int(v) for v in job.rows[i])
    action = job.actions[act]
    if act not in job.movers:  # idle: not a move
        return None
    cert = job.certificates[i] if job.certificates is not None else None
    if cert is None:
        return "missing_certificate", {"transition": [src, action, dst]}
    if loop is None:
        loop, reason = _group_loop(job, i)
        bad = ("bad_start", reason, None) if loop is None else _verdict(job, i, (src, act, dst), loop)
    else:
        bad = _verdict(job, i, (src, act, dst), loop)
    if bad is None:
        return None
    kind, reason, u = bad
    detail = {"transition": [src, action, dst], "robots": [list(p) for p in cert[0]], "crossing": list(cert[1]), "reason": reason}
    if u is not None:
        seen = loop.observe(u)
        detail["sequence"] = list(seen) if seen else None
    return kind, detail


def _verdict(job: _Job, i: int, row: tuple[int, int, int], loop: Loop) -> tuple[str, str, object] | None:
    """None when certificate i (of transition ``row``) confirms it, else (kind, reason, where the wrong state was seen)."""
    src, act, dst = row
    cert = job.certificates[i]
    robot, sign = job.movers[act]
    try:
        (_, spot, u0), (_, _, uc) = _locate(job, cert[0][robot]), _locate(job, cert[1])
    except ValueError as err:
        return "bad_start", f"bad coordinate ({err})", None
    if u0 is None or uc is None:
        return "bad_start", "a point is not on the boundary", None
    i0, start_on = loop.index(u0)
    start = loop.state_at(u0) if start_on else loop.state(i0)
    src, dst = job.ids[src], job.ids[dst]
    if start != src:
        return "bad_start", "the configuration is not in the source state" if start != -2 else "the configuration is not generic", None
    if u0 == uc:
        return "left_early", "the crossing is the starting point", None
    pieces, target = _pieces(loop, u0, sign, ((uc - u0) * sign) % loop.n)
    for p in pieces:
        if loop.state(p) != src:
            return "left_early", f"the sequence changes at {float(loop.cuts[p % len(loop.cuts)]):.6g} (boundary coordinate), before the crossing", loop.midpoint(p)
    if loop.state(target) != dst:
        return "wrong_target", "just past the crossing the sequence is not the target state's", loop.midpoint(target)
    return None


def _group_loop(job: _Job, first: int) -> tuple[Loop | None, str]:
    """The loop of transition ``first``'s mover with the others where its certificate puts them."""
    robot = job.movers[int(job.rows[first][1])][0]
    try:
        located = [_locate(job, p) for p in job.certificates[first][0]]
    except ValueError as err:
        return None, f"bad coordinate ({err})"
    if any(s is None for r, (_, s, _) in enumerate(located) if r != robot):
        return None, "a point is not on the boundary"
    spots = [s if s is not None else (0, ZERO) for _, s, _ in located]
    if job.statics is None:
        job.statics = Statics(job.ctx)
    return Loop(job.statics, spots, [p for p, _, _ in located], robot), ""


def _chunk(job: _Job, groups: list[list[int]]) -> tuple[int, list[tuple[int, str, dict]]]:
    """Replay the certificates of some groups (one mover, the others placed alike); the failures by index."""
    ok, bad = 0, []
    for members in groups:
        loop, reason = _group_loop(job, members[0])
        rows = np.asarray(job.rows)[members].tolist() if isinstance(job.rows, np.ndarray) else [job.rows[i] for i in members]
        for i, row in zip(members, rows):
            if loop is None:
                src, act, dst = row
                bad.append((i, "bad_start", {"transition": [src, job.actions[act], dst], "reason": reason}))
            elif _verdict(job, i, tuple(row), loop) is None:
                ok += 1
            else:
                bad.append((i, *check_one(job, i, loop)))
    return ok, bad


def _groups(job: _Job, table: CertificateTable) -> tuple[list[list[int]], list[int]]:
    """Certificates grouped by mover and the others' coordinates (ordered by key), and the
    transitions without a certificate."""
    rows = np.asarray(job.rows, dtype=np.int64).reshape(-1, 3)
    k = len(job.ctx.names)
    robot = np.full(len(job.actions), -1, dtype=np.int64)
    for a, (r, _) in job.movers.items():
        robot[a] = r
    mover = robot[rows[:, 1]]
    moving = mover >= 0  # idle loops have no certificate to replay
    ids = table.ids
    missing = np.flatnonzero(moving & (ids[:, -1] < 0)).tolist()
    live = np.flatnonzero(moving & (ids[:, -1] >= 0))
    if len(live) == 0:
        return [], missing
    m = mover[live]
    pts = ids[live, :k].astype(np.int64)
    cols = np.arange(k)
    # the others' pair ids in robot order, the mover's column dropped
    others = np.stack([pts[np.arange(len(live)), np.where(cols[j] < m, j, j + 1)] for j in range(k - 1)], axis=1) if k > 1 else np.zeros((len(live), 0), np.int64)
    keys = np.concatenate([m[:, None], others], axis=1)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = group.reshape(-1)
    order = np.argsort(group, kind="stable")
    cuts = np.flatnonzero(np.diff(group[order])) + 1
    return [live[part].tolist() for part in np.split(order, cuts)], missing


def _chunks(groups: list[list[int]], size: int) -> list[list[list[int]]]:
    out, current, count = [], [], 0
    for g in groups:
        current.append(g)
        count += len(g)
        if count >= size:
            out.append(current)
            current, count = [], 0
    if current:
        out.append(current)
    return out


def table_of(certificates) -> CertificateTable:
    """The certificate table of an LTS's certificate tuple (None entries: no certificate)."""
    pairs: dict[tuple[str, str], int] = {}
    width = next((len(c[0]) + 1 for c in certificates if c is not None), 1)
    ids = np.full((len(certificates), width), -1, dtype=np.int32)
    for i, c in enumerate(certificates):
        if c is not None:
            ids[i] = [pairs.setdefault(tuple(p), len(pairs)) for p in (*c[0], c[1])]
    return CertificateTable(tuple(pairs), ids)


def check_certificates(lts: LTS, workers: int | None = None, progress: Callable[[int, int], None] | None = None,
                       certificates=None) -> CertificateReport:
    """Replay every certificate of ``lts`` (or the given ones, aligned with its rows: a
    ``CertificateTable`` or a tuple like ``LTS.certificates``); transitions without one are reported as missing."""
    given = certificates if certificates is not None else lts.certificates
    table = given if isinstance(given, CertificateTable) else table_of(given or [None] * len(lts.transitions))
    if len(table) != len(lts.transitions):
        raise ValueError(f"{len(table)} certificates for {len(lts.transitions)} transitions")
    job = _Job(
        ctx=Context.of(lts),
        rows=np.asarray(lts.transitions, dtype=np.int64),
        certificates=table,
        actions=tuple(lts.actions),
        sequences=lts.sequences,
    )
    start = time.perf_counter()
    job.statics = Statics(job.ctx)  # before the workers fork, so that they share it
    groups, missing = _groups(job, table)
    chunks = _chunks(groups, CHUNK)
    workers = max(1, min(workers or os.cpu_count() or 1, len(chunks) or 1))
    tick = (lambda done, _chunk: progress(done, len(chunks))) if progress else None
    results = run_chunks(_chunk, chunks, job, workers, tick)
    failures = [(i, *check_one(job, i)) for i in missing]
    ok = 0
    for good, bad in results:
        ok += good
        failures.extend(bad)
    failures.sort(key=lambda f: f[0])  # examples in transition order, whatever the chunking
    counts = {k: 0 for k in KINDS}
    examples: dict[str, list[dict]] = {k: [] for k in KINDS}
    for _, kind, detail in failures:
        counts[kind] += 1
        if len(examples[kind]) < KEEP:
            examples[kind].append(detail)
    idle = int(np.isin(job.rows[:, 1], [a for a, name in enumerate(job.actions) if a not in job.movers]).sum())
    return CertificateReport(
        transitions=len(job.rows) - idle,
        confirmed=ok,
        counts=counts,
        examples={k: v for k, v in examples.items() if v},
        seconds=time.perf_counter() - start,
        workers=workers,
    )
