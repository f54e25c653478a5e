"""``lts2smv validate``: check an LTS against the geometry it claims to abstract.

Two checks, both with the independent exact code of ``validate_geometry``:

* states and labels: random generic configurations (exact rationals, uniform on the boundary
  by length), each one's boundary sequence must be a state and its labels must agree;
* motion: from random configurations every robot walks in each direction in exact steps; at
  every change of the sequence a bisection on exact positions finds the first change, and the
  observed ``(s, action, s')`` must be a transition of the LTS.

The work is cut into chunks whose random streams depend only on the seed and the chunk number,
so the report is the same for any number of worker processes.
"""
from __future__ import annotations

import json
import os
import random
import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Callable, Iterable, Sequence

from gmpy2 import mpq

from lts2smv.errors import InputError
from lts2smv.geometry.exact import format_number, parse_number
from lts2smv.geometry.predicates import Point, signed_area2
from lts2smv.lts import LTS
from lts2smv.validating.geometry import Boundary, NonGeneric, Observation, Spot
from lts2smv.validating.refined import bracket, refinements
from lts2smv.workers import run_chunks

PRIME = 2147483647  # positions are k / PRIME: never dyadic, rarely an event point
SAMPLE_CHUNK = 200
WALK_STEPS = 24  # steps per walk (one robot, one direction)
WALKS_PER_CHUNK = 4
TOLERANCE = mpq(1, 2**30)  # bisection stops when the bracket is this short (in edge units)
FINE = mpq(1, 2**100)  # a missing transition is confirmed at this precision before it is reported
KEEP = 25  # witnesses kept per violation kind

KINDS = ("unknown_state", "label", "missing_transition", "witness_sequence", "witness_nongeneric")


def boundary_of(lts: LTS) -> Boundary:
    """The polygon of the LTS, clockwise from p1 (the first vertex listed)."""
    try:
        given = [Point(parse_number(x), parse_number(y)) for x, y in lts.polygon]
    except ValueError as err:
        raise InputError(f"the LTS polygon has a bad coordinate ({err}); rebuild it with 'lts2smv build'") from err
    if signed_area2(given) > 0:
        given = [given[0], *reversed(given[1:])]
    return Boundary.of(given)


# --- the checking context, shared with worker processes -------------------------------------
@dataclass
class Context:
    geo: Boundary
    witnesses: object
    names: tuple[str, ...]
    states: dict[tuple[str, ...], int]
    labels: dict[str, list[bool]]  # proposition -> value per state, for the checked propositions
    transitions: set[tuple[int, int, int]]
    actions: dict[str, int]
    check_transitions: bool
    weights: tuple[float, ...] = field(default=())
    refined: dict = field(default_factory=dict)  # plain sequence -> window triples of its refined states

    @classmethod
    def of(cls, lts: LTS) -> "Context":
        geo = boundary_of(lts)
        names = tuple(lts.names)
        checked = [p for p in lts.propositions if p in ("connectivity", "covering") or p.startswith("see_")]
        labels = {p: [bool(v) for v in lts.holds(p)] for p in checked}
        return cls(
            geo=geo,
            witnesses=lts.witnesses,
            names=names,
            states={tuple(q): s for s, q in enumerate(lts.sequences)},
            labels=labels,
            transitions={(int(a), int(b), int(c)) for a, b, c in lts.transitions},
            actions={a: i for i, a in enumerate(lts.actions)},
            check_transitions=lts.policy == "free",
            weights=geo.lengths,
            refined=refinements(lts.sequences),
        )

    def observe(self, spots: Sequence[Spot], full: bool = True) -> Observation:
        obs = self.geo.observe(spots, self.names, covering="covering" in self.labels, full=full)
        triples = self.refined.get(obs.sequence) if self.refined else None
        if triples:  # a split state: add the refinement tokens, decided by validate's own windows
            obs = obs._replace(sequence=(*obs.sequence, *(bracket(self.geo, spots, self.names, w) for w in triples)))
        return obs

    def label_diff(self, state: int, obs: Observation) -> dict[str, dict[str, bool]]:
        diff = {}
        for prop, values in self.labels.items():
            mine = obs.labels.get(prop)  # the geometry names see_<ri>_<rj> exactly as the builder does
            if mine is not None and mine != values[state]:
                diff[prop] = {"lts": values[state], "geometry": mine}
        return diff


# --- positions --------------------------------------------------------------------------
def random_spot(rng: random.Random, ctx: Context) -> Spot:
    e = rng.choices(range(ctx.geo.n), weights=ctx.weights)[0]
    return (e, mpq(rng.randrange(1, PRIME), PRIME))


def spot_at(u: Fraction, n: int) -> Spot:
    u %= n
    e = int(u)
    return (e, u - e)


def coordinate(spot: Spot) -> Fraction:
    return spot[0] + spot[1]


def config_record(ctx: Context, spots: Sequence[Spot]) -> list[list[str]]:
    return [[format_number(p.x), format_number(p.y)] for p in (ctx.geo.point(s) for s in spots)]


class Tally:
    """Counts and capped witnesses of one chunk of work."""

    def __init__(self) -> None:
        self.samples = 0
        self.nongeneric = 0
        self.steps = 0
        self.events = 0
        self.states: set[int] = set()
        self.counts = {k: 0 for k in KINDS}
        self.witnesses: dict[str, list[dict]] = {k: [] for k in KINDS}
        self.seen: set = set()

    def violation(self, kind: str, key, record: dict) -> None:
        self.counts[kind] += 1
        if key in self.seen or len(self.witnesses[kind]) >= KEEP:
            return
        self.seen.add(key)
        self.witnesses[kind].append(record)

    def merge(self, other: "Tally") -> None:
        self.samples += other.samples
        self.nongeneric += other.nongeneric
        self.steps += other.steps
        self.events += other.events
        self.states |= other.states
        for k in KINDS:
            self.counts[k] += other.counts[k]
            for rec in other.witnesses[k]:
                key = rec["key"]
                if key not in self.seen and len(self.witnesses[k]) < KEEP:
                    self.seen.add(key)
                    self.witnesses[k].append(rec)


def check_state(ctx: Context, spots: Sequence[Spot], obs: Observation, tally: Tally) -> int | None:
    """The state of an observed configuration, recording unknown states and wrong labels."""
    state = ctx.states.get(obs.sequence)
    if state is None:
        tally.violation("unknown_state", ("unknown_state", obs.sequence), {
            "key": repr(("unknown_state", obs.sequence)),
            "robots": config_record(ctx, spots),
            "sequence": list(obs.sequence),
            "labels": obs.labels,
        })
        return None
    tally.states.add(state)
    diff = ctx.label_diff(state, obs)
    if diff:
        tally.violation("label", ("label", state, tuple(sorted(diff))), {
            "key": repr(("label", state, tuple(sorted(diff)))),
            "state": state,
            "robots": config_record(ctx, spots),
            "sequence": list(obs.sequence),
            "labels": diff,
        })
    return state


def sample_chunk(ctx: Context, task: tuple[int, int, int]) -> Tally:
    """``count`` random configurations of chunk ``chunk`` under ``seed``."""
    seed, chunk, count = task
    rng = random.Random(f"lts2smv-validate:{seed}:samples:{chunk}")
    tally = Tally()
    k = len(ctx.names)
    done = 0
    while done < count:
        spots = [random_spot(rng, ctx) for _ in range(k)]
        try:
            obs = ctx.observe(spots)
        except NonGeneric:
            tally.nongeneric += 1
            continue
        done += 1
        tally.samples += 1
        check_state(ctx, spots, obs, tally)
    return tally


def witness_chunk(ctx: Context, task: tuple[int, int, int]) -> Tally:
    """The LTS's own witness configurations of states ``task[1]``..: same sequence, same labels?"""
    _, first, count = task
    tally = Tally()
    sequences = {s: q for q, s in ctx.states.items()}
    for state in range(first, first + count):
        try:
            pts = [Point(parse_number(x), parse_number(y)) for x, y in ctx.witnesses[state]]
        except (ValueError, IndexError, TypeError):
            continue
        spots = [ctx.geo.spot_of(p) for p in pts]
        if len(spots) != len(ctx.names) or any(t is None for t in spots):
            continue
        key = (state,)
        try:
            obs = ctx.observe(spots)
        except NonGeneric as err:
            tally.violation("witness_nongeneric", ("wn",) + key, {"key": repr(("wn",) + key), "state": state, "robots": config_record(ctx, spots), "reason": str(err)})
            continue
        tally.samples += 1
        if obs.sequence != sequences[state]:
            tally.violation("witness_sequence", ("ws",) + key, {
                "key": repr(("ws",) + key), "state": state, "robots": config_record(ctx, spots),
                "sequence": list(obs.sequence), "lts_sequence": list(sequences[state]),
            })
            continue
        check_state(ctx, spots, obs, tally)
    return tally


def _classify(ctx: Context, spots: list[Spot], robot: int, u: Fraction) -> Observation | None:
    moved = list(spots)
    moved[robot] = spot_at(u, ctx.geo.n)
    try:
        return ctx.observe(moved, full=False)
    except NonGeneric:
        return None


def first_change(ctx: Context, spots: list[Spot], robot: int, lo: Fraction, hi: Fraction, before: tuple[str, ...], tol: Fraction = TOLERANCE) -> tuple[Fraction, Observation]:
    """Bisect [lo, hi] (lo has sequence ``before``, hi not) to just past the first change."""
    sign = 1 if hi > lo else -1
    while abs(hi - lo) > tol:
        mid = (lo + hi) / 2
        obs = _classify(ctx, spots, robot, mid)
        if obs is not None and obs.sequence == before:
            lo = mid
        else:
            hi = mid
    obs = _classify(ctx, spots, robot, hi)
    nudge = tol
    while obs is None:
        hi = hi + sign * nudge  # hi sits on the event point itself: step just past it
        obs = _classify(ctx, spots, robot, hi)
        nudge /= 2
    return hi, obs  # obs.sequence == before only if the event left the sequence unchanged


def spots_before(spots: list[Spot], robot: int, u: Fraction, ctx: Context) -> list[Spot]:
    moved = list(spots)
    moved[robot] = spot_at(u, ctx.geo.n)
    return moved


def walk_chunk(ctx: Context, task: tuple[int, int, int]) -> Tally:
    """``count`` walks: random configuration, random robot and direction, exact steps."""
    seed, chunk, count = task
    rng = random.Random(f"lts2smv-validate:{seed}:walks:{chunk}")
    tally = Tally()
    k = len(ctx.names)
    for _ in range(count):
        while True:
            spots = [random_spot(rng, ctx) for _ in range(k)]
            try:
                obs = ctx.observe(spots)
                break
            except NonGeneric:
                tally.nongeneric += 1
        robot = rng.randrange(k)
        direction = rng.choice((1, -1))
        action = f"{ctx.names[robot]}_{'cw' if direction > 0 else 'ccw'}"
        act = ctx.actions.get(action)
        step = mpq(rng.randrange(PRIME // 2, PRIME), PRIME) / 16
        u = coordinate(spots[robot])
        state = check_state(ctx, spots, obs, tally)
        for _ in range(WALK_STEPS):
            tally.steps += 1
            target = u + direction * step
            after = _classify(ctx, spots, robot, target)
            if after is not None and after.sequence == obs.sequence:
                u = target
                continue
            where, after = first_change(ctx, spots, robot, u, target, obs.sequence)
            if after.sequence == obs.sequence:
                u = where
                continue
            tally.events += 1
            before_spots = list(spots)
            before_spots[robot] = spot_at(u, ctx.geo.n)
            spots[robot] = spot_at(where, ctx.geo.n)
            after = ctx.observe(spots)
            new = check_state(ctx, spots, after, tally)
            if ctx.check_transitions and state is not None and new is not None:
                if act is None or (state, act, new) not in ctx.transitions:
                    # confirm at a much finer precision: two events closer than TOLERANCE?
                    fine_at, fine = first_change(ctx, spots_before(spots, robot, u, ctx), robot, u, where, obs.sequence, FINE)
                    fine_state = ctx.states.get(fine.sequence)
                    if fine_state is not None and fine.sequence != after.sequence:
                        where, new = fine_at, fine_state
                        spots[robot] = spot_at(where, ctx.geo.n)
                        after = ctx.observe(spots)
                        check_state(ctx, spots, after, tally)
                if act is None or (state, act, new) not in ctx.transitions:
                    have = sorted(a for a, i in ctx.actions.items() if (state, i, new) in ctx.transitions)
                    key = ("missing_transition", state, action, new)
                    tally.violation("missing_transition", key, {
                        "key": repr(key),
                        "source": state,
                        "action": action,
                        "target": new,
                        "actions_present": have,
                        "before": {"robots": config_record(ctx, before_spots), "sequence": list(obs.sequence)},
                        "after": {"robots": config_record(ctx, spots), "sequence": list(after.sequence)},
                    })
            u, obs, state = where, after, new
    return tally


# --- the driver ---------------------------------------------------------------------------
@dataclass
class Report:
    samples: int
    steps: int
    events: int
    nongeneric: int
    num_states: int
    states_hit: int
    counts: dict[str, int]
    witnesses: dict[str, list[dict]]
    checked: list[str]
    transitions_checked: bool
    seconds: float
    workers: int

    @property
    def violations(self) -> int:
        return sum(self.counts.values())

    def to_dict(self) -> dict:
        return {
            "samples": self.samples,  # random configurations and checked state witnesses
            "steps": self.steps,
            "events": self.events,
            "nongeneric_draws": self.nongeneric,
            "num_states": self.num_states,
            "states_hit": self.states_hit,
            "states_hit_fraction": self.states_hit / self.num_states if self.num_states else 0.0,
            "checked_propositions": self.checked,
            "transitions_checked": self.transitions_checked,
            "violations": self.violations,
            "violations_by_kind": self.counts,
            "witnesses": {k: [{x: v for x, v in rec.items() if x != "key"} for rec in recs] for k, recs in self.witnesses.items() if recs},
            "seconds": round(self.seconds, 3),
            "workers": self.workers,
        }


def _tasks(seed: int, total: int, chunk: int) -> list[tuple[int, int, int]]:
    return [(seed, i, min(chunk, total - i * chunk)) for i in range((total + chunk - 1) // chunk)]


def validate(
    lts: LTS,
    samples: int = 10_000,
    steps: int = 10_000,
    seed: int = 0,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    witness_states: int = 0,
) -> Report:
    """Check states, labels and (for policy free) transitions of ``lts`` against the geometry.

    ``witness_states`` > 0 also checks the LTS's own witness configuration of that many states
    (the first ones, in id order): each must have exactly the state's sequence and labels.
    """
    ctx = Context.of(lts)
    walks = (steps + WALK_STEPS - 1) // WALK_STEPS
    jobs: list[tuple[Callable, tuple[int, int, int]]] = []
    count = min(witness_states, lts.num_states)
    jobs += [(witness_chunk, (0, start, min(SAMPLE_CHUNK, count - start))) for start in range(0, count, SAMPLE_CHUNK)]
    jobs += [(sample_chunk, t) for t in _tasks(seed, samples, SAMPLE_CHUNK)]
    jobs += [(walk_chunk, t) for t in _tasks(seed, walks, WALKS_PER_CHUNK)]
    workers = max(1, min(workers or os.cpu_count() or 1, len(jobs) or 1))
    start = time.perf_counter()
    report = (lambda done, job: progress(done, len(jobs))) if progress else None
    results = run_chunks(_run, jobs, ctx, workers, report)
    total = Tally()
    for tally in results:
        assert tally is not None
        total.merge(tally)
    return Report(
        samples=total.samples,
        steps=total.steps,
        events=total.events,
        nongeneric=total.nongeneric,
        num_states=lts.num_states,
        states_hit=len(total.states),
        counts=total.counts,
        witnesses=total.witnesses,
        checked=sorted(ctx.labels),
        transitions_checked=ctx.check_transitions,
        seconds=time.perf_counter() - start,
        workers=workers,
    )


def _run(ctx: Context, job: tuple[Callable, tuple[int, int, int]]) -> Tally:
    fn, task = job
    return fn(ctx, task)


def witness_systems(lts: LTS, report: Report) -> Iterable[tuple[str, dict]]:
    """(file stem, system document) for every kept witness; loadable by ``lts2smv info``."""
    polygon = [list(p) for p in lts.polygon]
    names = list(lts.names)
    number = 0
    for kind in KINDS:
        for rec in report.witnesses[kind]:
            number += 1
            stem = f"violation-{number:03d}-{kind}"
            if "before" in rec:
                yield stem + "-before", {"polygon": polygon, "robots": rec["before"]["robots"], "names": names}
                yield stem + "-after", {"polygon": polygon, "robots": rec["after"]["robots"], "names": names}
            else:
                yield stem, {"polygon": polygon, "robots": rec["robots"], "names": names}


def write_witnesses(lts: LTS, report: Report, folder: Path) -> list[Path]:
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        written = []
        for stem, doc in witness_systems(lts, report):
            path = folder / f"{stem}.json"
            path.write_text(json.dumps(doc, indent=1) + "\n")
            written.append(path)
    except OSError as err:
        raise InputError(f"{folder}: cannot write witness files ({err.strerror}); choose another --witness-dir") from err
    return written
