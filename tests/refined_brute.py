"""Independent brute force for refined transitions: exact motion with validate's own geometry.

From a configuration, a robot moving one way passes the sequence changes at validate's exact
candidates (``validating.loop``: lines through pivots, window crossings of the others);
the first piece whose observation differs from the start is the transition's target.
"""
from __future__ import annotations

import random

from gmpy2 import mpq

from lts2smv.validating import certificates as vc
from lts2smv.validating.context import Context, coordinate, random_spot
from lts2smv.validating.geometry import NonGeneric
from lts2smv.validating.loop import Loop, Statics


def job_of(lts) -> vc._Job:
    return vc._Job(ctx=Context.of(lts), rows=[], certificates=None, actions=lts.actions, sequences=[tuple(q) for q in lts.sequences])


def next_sequence(job: vc._Job, spots, robot: int, sign: int):
    """The sequence just after the first change of state when ``robot`` moves (+1 cw, -1 ccw)."""
    if job.statics is None:
        job.statics = Statics(job.ctx)
    geo = job.ctx.geo
    loop = Loop(job.statics, spots, [geo.point(s) for s in spots], robot)
    u0 = mpq(coordinate(spots[robot]))
    start = loop.observe(u0)
    i, on = loop.index(u0)
    first = i - 1 if (on and sign < 0) else i
    for c in range(len(loop.cuts) + 1):
        seen = loop.observe(loop.midpoint(first + sign * c))
        if seen != start:
            return seen
    return None


def brute_rows(job: vc._Job, configurations, moves=None):
    """(source sequence, action, target sequence) for every robot and direction from each configuration.

    ``moves`` restricts configuration i to the actions moves[i] (for configurations that are generic
    only for one robot's motion, such as a certificate's: another robot's move from there may meet
    two events at once, a coincidence of measure zero that no transition stands for).
    """
    names = job.ctx.names
    out = set()
    for i, spots in enumerate(configurations):
        try:
            start = job.ctx.observe(spots, full=False).sequence
        except NonGeneric:
            continue
        for robot, name in enumerate(names):
            for sign, word in ((1, "cw"), (-1, "ccw")):
                if moves is not None and f"{name}_{word}" not in moves[i]:
                    continue
                target = next_sequence(job, spots, robot, sign)
                if target is not None:
                    out.add((start, f"{name}_{word}", target))
    return out


def random_configurations(job: vc._Job, count: int, seed: int):
    rng = random.Random(seed)
    k = len(job.ctx.names)
    return [[random_spot(rng, job.ctx) for _ in range(k)] for _ in range(count)]


def lts_rows(lts) -> set:
    seqs = [tuple(q) for q in lts.sequences]
    return {(seqs[s], lts.actions[a], seqs[d]) for s, a, d in lts.transitions.tolist()}
