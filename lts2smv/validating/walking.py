"""Motion checking for ``lts2smv validate``: walk one robot in exact steps and bisect to each change.

At every change of the boundary sequence the observed ``(s, action, s')`` must be a transition of
the LTS; a missing one is confirmed at a much finer precision before it is reported.
"""
from __future__ import annotations

import random
from fractions import Fraction
from typing import NamedTuple

from gmpy2 import mpq

from lts2smv.validating.context import PRIME, Context, Tally, check_state, config_record, coordinate, random_spot, spot_at
from lts2smv.validating.geometry import NonGeneric, Observation, Spot

WALK_STEPS = 24  # steps per walk (one robot, one direction)
WALKS_PER_CHUNK = 4
TOLERANCE = mpq(1, 2**30)  # bisection stops when the bracket is this short (in edge units)
FINE = mpq(1, 2**100)  # a missing transition is confirmed at this precision before it is reported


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


class Mover(NamedTuple):
    """The walking robot, its direction (+1 clockwise) and its action: name and LTS id (None if absent)."""

    robot: int
    direction: int
    action: str
    act: int | None


def walk_chunk(ctx: Context, task: tuple[int, int, int]) -> Tally:
    """``count`` walks: random configuration, random robot and direction, exact steps."""
    seed, chunk, count = task
    rng = random.Random(f"lts2smv-validate:{seed}:walks:{chunk}")
    tally = Tally()
    for _ in range(count):
        _walk(ctx, rng, tally)
    return tally


def _generic_start(ctx: Context, rng: random.Random, tally: Tally) -> tuple[list[Spot], Observation]:
    """A random generic configuration and its observation; non-generic draws are counted and redrawn."""
    k = len(ctx.names)
    while True:
        spots = [random_spot(rng, ctx) for _ in range(k)]
        try:
            return spots, ctx.observe(spots)
        except NonGeneric:
            tally.nongeneric += 1


def _walk(ctx: Context, rng: random.Random, tally: Tally) -> None:
    """One walk: a random generic configuration, then one robot takes WALK_STEPS exact steps one way."""
    spots, obs = _generic_start(ctx, rng, tally)
    robot = rng.randrange(len(ctx.names))
    direction = rng.choice((1, -1))
    action = f"{ctx.names[robot]}_{'cw' if direction > 0 else 'ccw'}"
    mover = Mover(robot, direction, action, ctx.actions.get(action))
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
        u, obs, state = _cross_event(ctx, spots, mover, u, where, obs, state, tally)


def _cross_event(ctx: Context, spots: list[Spot], mover: Mover, u: Fraction, where: Fraction, obs: Observation,
                 state: int | None, tally: Tally) -> tuple[Fraction, Observation, int | None]:
    """Move the robot from u to just past the event at ``where`` (``spots`` is updated); check the transition."""
    robot = mover.robot
    before_spots = list(spots)
    before_spots[robot] = spot_at(u, ctx.geo.n)
    spots[robot] = spot_at(where, ctx.geo.n)
    after = ctx.observe(spots)
    new = check_state(ctx, spots, after, tally)
    if ctx.check_transitions and state is not None and new is not None:
        if mover.act is None or (state, mover.act, new) not in ctx.transitions:
            where, after, new = _refine(ctx, spots, robot, u, where, obs, after, new, tally)
        if mover.act is None or (state, mover.act, new) not in ctx.transitions:
            _report_missing(ctx, mover, state, new, before_spots, spots, obs, after, tally)
    return where, after, new


def _refine(ctx: Context, spots: list[Spot], robot: int, u: Fraction, where: Fraction, obs: Observation,
            after: Observation, new: int, tally: Tally) -> tuple[Fraction, Observation, int]:
    """Confirm a suspicious step at a much finer precision: were two events closer than TOLERANCE?"""
    fine_at, fine = first_change(ctx, spots_before(spots, robot, u, ctx), robot, u, where, obs.sequence, FINE)
    fine_state = ctx.states.get(fine.sequence)
    if fine_state is not None and fine.sequence != after.sequence:
        where, new = fine_at, fine_state
        spots[robot] = spot_at(where, ctx.geo.n)
        after = ctx.observe(spots)
        check_state(ctx, spots, after, tally)
    return where, after, new


def _report_missing(ctx: Context, mover: Mover, state: int, new: int, before_spots: list[Spot], spots: list[Spot],
                    obs: Observation, after: Observation, tally: Tally) -> None:
    """Record the step ``state --action--> new`` that the LTS lacks, with both configurations."""
    have = sorted(a for a, i in ctx.actions.items() if (state, i, new) in ctx.transitions)
    key = ("missing_transition", state, mover.action, new)
    tally.violation("missing_transition", key, {
        "key": repr(key),
        "source": state,
        "action": mover.action,
        "target": new,
        "actions_present": have,
        "before": {"robots": config_record(ctx, before_spots), "sequence": list(obs.sequence)},
        "after": {"robots": config_record(ctx, spots), "sequence": list(after.sequence)},
    })
