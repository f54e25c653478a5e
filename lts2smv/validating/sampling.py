"""``lts2smv validate``: check an LTS against the geometry it claims to abstract.

Two checks, both with the independent exact code of ``validate_geometry``:

* states and labels: random generic configurations (exact rationals, uniform on the boundary
  by length), each one's boundary sequence must be a state and its labels must agree;
* motion: from random configurations every robot walks in each direction in exact steps; at
  every change of the sequence a bisection on exact positions finds the first change, and the
  observed ``(s, action, s')`` must be a transition of the LTS.

The work is cut into chunks whose random streams depend only on the seed and the chunk number,
so the report is the same for any number of worker processes. This module draws the samples and
drives the chunks; ``walking`` does the motion, ``context`` the bookkeeping, ``report`` the report.
"""
from __future__ import annotations

import os
import random
import time
from typing import Callable

from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point
from lts2smv.lts import LTS
from lts2smv.validating.context import Context, Tally, boundary_of, check_state, config_record, coordinate, random_spot, spot_at
from lts2smv.validating.geometry import NonGeneric
from lts2smv.validating.report import Report, witness_systems, write_witnesses
from lts2smv.validating.walking import WALK_STEPS, WALKS_PER_CHUNK, walk_chunk
from lts2smv.workers import run_chunks

__all__ = ["Context", "Report", "boundary_of", "coordinate", "spot_at", "validate", "witness_systems", "write_witnesses"]

SAMPLE_CHUNK = 200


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


def batched_chunk(ctx: Context, task: tuple[int, int, int, int]) -> Tally:
    """``count`` random configurations drawn in batches of ``batch``: in a batch one random robot
    takes ``batch`` independent uniform positions while the others stay at theirs.

    Every configuration is still uniform (each robot uniform on the boundary by length); the
    others' windows and mutual visibility are computed once per batch (memoised by spot)."""
    seed, chunk, count, batch = task
    rng = random.Random(f"lts2smv-validate:{seed}:batches:{chunk}")
    tally = Tally()
    k = len(ctx.names)
    done = 0
    while done < count:
        spots = [random_spot(rng, ctx) for _ in range(k)]
        mover = rng.randrange(k)
        for _ in range(min(batch, count - done)):
            spots[mover] = random_spot(rng, ctx)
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
    batch: int = 1,
) -> Report:
    """Check states, labels and (for policy free) transitions of ``lts`` against the geometry.

    ``witness_states`` > 0 also checks the LTS's own witness configuration of that many states
    (the first ones, in id order): each must have exactly the state's sequence and labels.
    ``batch`` > 1 draws the samples in batches (``batched_chunk``): faster, other random draws.
    """
    ctx = Context.of(lts)
    walks = (steps + WALK_STEPS - 1) // WALK_STEPS
    jobs: list[tuple[Callable, tuple[int, int, int]]] = []
    count = min(witness_states, lts.num_states)
    jobs += [(witness_chunk, (0, start, min(SAMPLE_CHUNK, count - start))) for start in range(0, count, SAMPLE_CHUNK)]
    if batch > 1:
        jobs += [(batched_chunk, (*t, batch)) for t in _tasks(seed, samples, SAMPLE_CHUNK)]
    else:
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
