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
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

from gmpy2 import mpq

from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point, cross
from lts2smv.lts import LTS
from lts2smv.validating.context import Context, coordinate, spot_at
from lts2smv.validating.geometry import ZERO, NonGeneric, Spot
from lts2smv.workers import run_chunks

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
    seen: dict = field(default_factory=dict)  # (pivot, point key) -> the pivot sees the point
    located: dict = field(default_factory=dict)  # coordinate strings -> (point, spot)


def _line_cuts(geo, edge: int, pivot: int, points: Sequence[Point], beyond_only: bool) -> list:
    """Parameters t in [0, 1) of ``edge`` where the edge point is on the line (pivot, q), q in ``points``.

    ``beyond_only`` keeps only edge points on the far side of the pivot from q (where a window
    through the pivot ends at q).
    """
    vs, n = geo.vertices, geo.n
    a, b = vs[edge], vs[(edge + 1) % n]
    ab = b - a
    p = vs[pivot]
    out = []
    for q in points:
        if q == p:
            continue
        d = q - p
        den = cross(d, ab)
        if den == 0:
            continue  # the edge is parallel to (or lies on) the line: nothing changes along it
        t = -cross(d, a - p) / den
        if 0 <= t < 1:
            if beyond_only:
                x = Point(a.x + ab.x * t, a.y + ab.y * t)
                if (x.x - p.x) * d.x + (x.y - p.y) * d.y >= 0:
                    continue
            out.append(t)
    return out


def _seen_from(job: _Job, pivot: int, q: Point, key) -> bool:
    """Whether reflex vertex ``pivot`` sees q (closed segment); memoised by ``key``."""
    hit = job.seen.get((pivot, key))
    if hit is None:
        geo = job.ctx.geo
        hit = geo.visible(geo.vertices[pivot], (pivot, ZERO), q)
        if len(job.seen) > 200_000:
            job.seen.clear()
        job.seen[(pivot, key)] = hit
    return hit


def _static_cuts(job: _Job, edge: int) -> list:
    """Candidates of an edge that depend on the polygon only (vertices, vertex projections).

    Only points a pivot sees can matter: a window ends at a point the pivot sees, a vertex that
    blocks or ends a window is seen from the pivot at that moment, and so are its neighbours.
    """
    hit = job.static.get(edge)
    if hit is None:
        geo = job.ctx.geo
        cuts = set(s[1] for s in geo.fixed if s[0] == edge)
        for j in geo.reflex:
            verts = [v for i, v in enumerate(geo.vertices) if _seen_from(job, j, v, ("v", i))]
            fixed = [geo.point(s) for s in geo.fixed if s[1] != 0]
            fixed = [q for s, q in zip([s for s in geo.fixed if s[1] != 0], fixed) if _seen_from(job, j, q, s)]
            cuts.update(_line_cuts(geo, edge, j, verts, False))
            cuts.update(_line_cuts(geo, edge, j, fixed, True))
        hit = sorted(mpq(t) for t in cuts)
        job.static[edge] = hit
    return hit


def _candidates(job: _Job, edge: int, others: Sequence[tuple[Spot, Point]]) -> list:
    """All candidates (edge parameters) of ``edge`` for the mover, the other robots fixed.

    ``others`` are the other robots' points and window ends (with their spots): the mover's
    window can end on one of them, or the mover can stand on one.
    """
    geo = job.ctx.geo
    cuts = set(_static_cuts(job, edge))
    cuts.update(mpq(s[1]) for s, _ in others if s is not None and s[0] == edge)
    for j in geo.reflex:
        seen = [q for s, q in others if _seen_from(job, j, q, s if s is not None else ("x", q.x, q.y))]
        cuts.update(mpq(t) for t in _line_cuts(geo, edge, j, seen, True))
    return sorted(cuts)


def window_crossings(geo, spots: Sequence[Spot], robot: int) -> list[Point]:
    """Crossing points of the windows of two distinct robots other than ``robot``."""
    chords = [c for c in geo.chords(spots) if c.robot != robot]
    out = []
    for i, c in enumerate(chords):
        for d in chords[i + 1:]:
            if d.robot == c.robot:
                continue
            r, t = c.b - c.a, d.b - d.a
            den = cross(r, t)
            if den == 0:
                continue
            u = cross(d.a - c.a, t) / den
            v = cross(d.a - c.a, r) / den
            if 0 < u < 1 and 0 < v < 1:
                out.append(Point(c.a.x + r.x * u, c.a.y + r.y * u))
    return out


def _locate(job: _Job, text: tuple[str, str]) -> tuple[Point, Spot | None]:
    """The exact point of a coordinate pair and its boundary spot (None off the boundary); memoised."""
    hit = job.located.get(text)
    if hit is None:
        p = Point(mpq(parse_number(text[0])), mpq(parse_number(text[1])))
        hit = (p, job.ctx.geo.spot_of(p))
        if len(job.located) > 200_000:
            job.located.clear()
        job.located[text] = hit
    return hit


def _observe(job: _Job, spots: list[Spot], robot: int, u) -> tuple[str, ...] | None:
    moved = list(spots)
    moved[robot] = spot_at(u, job.ctx.geo.n)
    try:
        return job.ctx.observe(moved, full=False).sequence
    except NonGeneric:
        return None


def _change_distances(job: _Job, spots: list[Spot], points: list, robot: int, u0, sign: int, goal) -> tuple[list, object]:
    """Distances along the motion where the mover's sequence may change: the sorted ones before
    the crossing at ``goal``, and the first one beyond it."""
    ctx = job.ctx
    geo, n = ctx.geo, ctx.geo.n
    dist = lambda u: ((u - u0) * sign) % n  # distance travelled from u0 to boundary coordinate u
    others = [(s, p) for r, (s, p) in enumerate(zip(spots, points)) if r != robot]
    for s, _ in list(others):
        for _, end_spot, end, _, _ in geo.projections(s):
            others.append((end_spot, end))
    if ctx.refined:
        # Refined states also change where the mover's window passes the crossing of two other
        # robots' windows (three windows concurrent).
        others.extend((None, x) for x in window_crossings(geo, spots, robot))
    # Walk the edges from the mover's one in the direction of motion, collecting candidates,
    # until one lies beyond the crossing.
    before, beyond = [], None
    e = int(u0)
    for step in range(n + 1):
        for t in _candidates(job, e, others):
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
    return sorted(set(before)), beyond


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
    n = ctx.geo.n
    name, direction = action.rsplit("_", 1)
    robot = ctx.names.index(name)
    where["robots"], where["crossing"] = [list(p) for p in cert[0]], list(cert[1])
    try:
        located = [_locate(job, p) for p in (*cert[0], cert[1])]
    except ValueError as err:
        return "bad_start", {**where, "reason": f"bad coordinate ({err})"}
    points = [p for p, _ in located[:-1]]
    spots = [s for _, s in located[:-1]]
    cross_spot = located[-1][1]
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
    before, beyond = _change_distances(job, spots, points, robot, u0, sign, goal)
    at = lambda d: u0 + sign * d
    marks = [mpq(0), *before, goal]
    for x, y in zip(marks, marks[1:]):
        seen = _observe(job, spots, robot, at((x + y) / 2))
        if seen != want:
            return "left_early", {**where, "reason": f"the sequence changes between {float(x):.6g} and {float(y):.6g} edge lengths, before the crossing",
                                  "sequence": list(seen) if seen else None}
    seen = _observe(job, spots, robot, at((goal + beyond) / 2))
    if seen != then:
        return "wrong_target", {**where, "reason": "just past the crossing the sequence is not the target state's",
                                "sequence": list(seen) if seen else None}
    return None


def _chunk(job: _Job, span: tuple[int, int]) -> tuple[int, dict[str, int], dict[str, list[dict]]]:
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
    tick = (lambda done, _span: progress(done, len(spans))) if progress else None
    results = run_chunks(_chunk, spans, job, workers, tick)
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
