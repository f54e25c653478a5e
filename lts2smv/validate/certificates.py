"""``lts2smv validate --certificates``: replay every stored transition certificate exactly.

A certificate of (s, ri_dir, s') is a configuration and a crossing point. It is confirmed
when, with the independent geometry of ``validate_geometry`` (no builder event logic):

* the configuration is generic and its sequence is s;
* moving ri in direction dir from there to the crossing point, the sequence stays s;
* just past the crossing point it is s'.

The middle claim is decided exactly, not by sampling: while ri moves along the boundary with
the others fixed, the sequence can change only where two of its points coincide or a window of
ri appears, vanishes or changes where it ends; every such place has ri on a line through a
reflex vertex (a pivot) and a vertex or a fixed point of the sequence, or ri on a fixed point.
Those lines cut ri's path at finitely many rational *candidates*; between consecutive
candidates the sequence is constant. Observing ri at every candidate before the crossing and
at the midpoint of every piece between them therefore decides what ri passes through.
"""
from __future__ import annotations

import multiprocessing
import os
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, Sequence

from gmpy2 import mpq

from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point, cross
from lts2smv.lts import LTS
from lts2smv.validate.sampling import Context, coordinate, spot_at
from lts2smv.validate.geometry import NonGeneric, Spot

KINDS = ("missing_certificate", "bad_start", "left_early", "wrong_target")
KEEP = 25
CHUNK = 500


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
    rows: list[tuple[int, int, int]]
    certificates: tuple
    actions: tuple[str, ...]
    sequences: list[tuple[str, ...]]
    static: dict = field(default_factory=dict)  # edge -> candidates from fixed lines only


_JOB: _Job | None = None


def _init(job: _Job) -> None:
    global _JOB
    _JOB = job


def _line_cuts(geo, edge: int, points: Sequence[Point]) -> list:
    """Parameters t in [0, 1) of ``edge`` on a line through a pivot and one of ``points``."""
    vs, n = geo.vertices, geo.n
    a, b = vs[edge], vs[(edge + 1) % n]
    ab = b - a
    out = []
    for j in geo.reflex:
        p = vs[j]
        for q in points:
            if q == p:
                continue
            d = q - p
            den = cross(d, ab)
            if den == 0:
                continue  # the edge is parallel to (or lies on) the line: nothing changes along it
            t = -cross(d, a - p) / den
            if 0 <= t < 1:
                out.append(t)
    return out


def _static_cuts(job: _Job, edge: int) -> list:
    """Candidates of an edge that depend on the polygon only (vertices, vertex projections)."""
    hit = job.static.get(edge)
    if hit is None:
        geo = job.ctx.geo
        fixed_points = [geo.point(s) for s in geo.fixed]
        cuts = set(_line_cuts(geo, edge, [*geo.vertices, *fixed_points]))
        cuts.update(s[1] for s in geo.fixed if s[0] == edge)
        hit = sorted(mpq(t) for t in cuts)
        job.static[edge] = hit
    return hit


def _candidates(job: _Job, edge: int, others: Sequence[Point], other_spots: Sequence[Spot]) -> list:
    """All candidates (edge parameters) of ``edge`` for the mover, the other robots fixed."""
    cuts = set(_static_cuts(job, edge))
    cuts.update(mpq(t) for t in _line_cuts(job.ctx.geo, edge, others))
    cuts.update(mpq(s[1]) for s in other_spots if s[0] == edge)
    return sorted(cuts)


def _observe(job: _Job, spots: list[Spot], robot: int, u) -> tuple[str, ...] | None:
    moved = list(spots)
    moved[robot] = spot_at(u, job.ctx.geo.n)
    try:
        return job.ctx.observe(moved, full=False).sequence
    except NonGeneric:
        return None


def check_one(job: _Job, i: int) -> tuple[str, dict] | None:
    """None when certificate i confirms its transition, else (kind, details)."""
    src, act, dst = job.rows[i]
    action = job.actions[act]
    if action == "idle":
        return None
    cert = job.certificates[i] if job.certificates is not None else None
    where = {"transition": [src, action, dst]}
    if cert is None:
        return "missing_certificate", where
    ctx = job.ctx
    geo, n = ctx.geo, ctx.geo.n
    name, direction = action.rsplit("_", 1)
    robot = ctx.names.index(name)
    where["robots"], where["crossing"] = [list(p) for p in cert[0]], list(cert[1])
    try:
        points = [Point(mpq(parse_number(x)), mpq(parse_number(y))) for x, y in cert[0]]
        target = Point(mpq(parse_number(cert[1][0])), mpq(parse_number(cert[1][1])))
    except ValueError as err:
        return "bad_start", {**where, "reason": f"bad coordinate ({err})"}
    spots = [geo.spot_of(p) for p in points]
    cross_spot = geo.spot_of(target)
    if any(s is None for s in spots) or cross_spot is None:
        return "bad_start", {**where, "reason": "a point is not on the boundary"}
    want, then = job.sequences[src], job.sequences[dst]
    start = _observe(job, spots, robot, coordinate(spots[robot]))
    if start != want:
        return "bad_start", {**where, "reason": "the configuration is not in the source state" if start else "the configuration is not generic"}
    sign = 1 if direction == "cw" else -1
    u0 = mpq(coordinate(spots[robot]))
    dist = lambda u: ((u - u0) * sign) % n  # distance travelled from u0 to boundary coordinate u
    goal = dist(mpq(coordinate(cross_spot)))
    if goal == 0:
        return "left_early", {**where, "reason": "the crossing is the starting point"}
    others = [p for r, p in enumerate(points) if r != robot]
    other_spots = [s for r, s in enumerate(spots) if r != robot]
    for s in list(other_spots):
        for _, end_spot, end, _, _ in geo.projections(s):
            others.append(end)
            other_spots.append(end_spot)
    # Walk the edges from the mover's one in the direction of motion, collecting candidates,
    # until one lies beyond the crossing.
    before, beyond = [], None
    e = int(u0)
    for step in range(n + 1):
        for t in _candidates(job, e, others, other_spots):
            u = e + t
            if step == 0 and (u - u0) * sign <= 0:
                continue  # behind the mover on its own edge
            d = dist(u)
            if d < goal:
                before.append(d)
            elif d > goal:
                beyond = d if beyond is None else min(beyond, d)
        if beyond is not None:
            break
        e = (e + sign) % n
    before = sorted(set(before))
    at = lambda d: u0 + sign * d
    marks = [mpq(0), *before, goal]
    for x, y in zip(marks, marks[1:]):
        for d in ((x + y) / 2, y) if y != goal else ((x + y) / 2,):
            seen = _observe(job, spots, robot, at(d))
            if seen != want:
                return "left_early", {**where, "reason": f"the sequence changes after {float(d):.6g} edge lengths, before the crossing",
                                      "sequence": list(seen) if seen else None}
    seen = _observe(job, spots, robot, at((goal + beyond) / 2))
    if seen != then:
        return "wrong_target", {**where, "reason": "just past the crossing the sequence is not the target state's",
                                "sequence": list(seen) if seen else None}
    return None


def _chunk(span: tuple[int, int]) -> tuple[int, dict[str, int], dict[str, list[dict]]]:
    job = _JOB
    assert job is not None
    counts = {k: 0 for k in KINDS}
    examples: dict[str, list[dict]] = {k: [] for k in KINDS}
    ok = 0
    for i in range(*span):
        bad = check_one(job, i)
        if bad is None:
            ok += 1
            continue
        kind, detail = bad
        counts[kind] += 1
        if len(examples[kind]) < KEEP:
            examples[kind].append(detail)
    return ok, counts, examples


def check_certificates(lts: LTS, workers: int | None = None, progress: Callable[[int, int], None] | None = None) -> CertificateReport:
    """Replay every certificate of ``lts``; transitions without one are reported as missing."""
    job = _Job(
        ctx=Context.of(lts),
        rows=[(int(a), int(b), int(c)) for a, b, c in lts.transitions],
        certificates=lts.certificates,
        actions=tuple(lts.actions),
        sequences=[tuple(q) for q in lts.sequences],
    )
    total = len(job.rows)
    spans = [(lo, min(total, lo + CHUNK)) for lo in range(0, total, CHUNK)]
    workers = max(1, min(workers or os.cpu_count() or 1, len(spans) or 1))
    start = time.perf_counter()
    results = []
    if workers == 1:
        _init(job)
        for n, span in enumerate(spans, 1):
            results.append(_chunk(span))
            if progress:
                progress(n, len(spans))
    else:
        method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
        with multiprocessing.get_context(method).Pool(workers, initializer=_init, initargs=(job,)) as pool:
            for n, res in enumerate(pool.imap(_chunk, spans), 1):
                results.append(res)
                if progress:
                    progress(n, len(spans))
    counts = {k: 0 for k in KINDS}
    examples: dict[str, list[dict]] = {k: [] for k in KINDS}
    ok = 0
    for good, c, ex in results:
        ok += good
        for k in KINDS:
            counts[k] += c[k]
            examples[k].extend(ex[k][: KEEP - len(examples[k])])
    idle = sum(1 for r in job.rows if job.actions[r[1]] == "idle")
    return CertificateReport(
        transitions=total - idle,
        confirmed=ok - idle,
        counts=counts,
        examples={k: v for k, v in examples.items() if v},
        seconds=time.perf_counter() - start,
        workers=workers,
    )
