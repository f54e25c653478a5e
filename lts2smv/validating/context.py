"""The checking context of ``lts2smv validate``: what the LTS claims, positions, and the tally of findings.

``Context`` holds the polygon and the LTS's states, labels and transitions (read-only, shared with
worker processes); ``Tally`` counts one chunk's work and keeps a few witnesses per violation kind.
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Sequence

import numpy as np
from gmpy2 import mpq

from lts2smv.errors import InputError
from lts2smv.geometry.exact import format_number, parse_number
from lts2smv.geometry.predicates import Point, signed_area2
from lts2smv.lts import LTS
from lts2smv.validating.geometry import Boundary, Observation, Spot
from lts2smv.validating.refined import bracket, refinements
from lts2smv.sorting import unique_sorted

PRIME = 2147483647  # positions are k / PRIME: never dyadic, rarely an event point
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


class TransitionSet:
    """Membership of (source, action, target) in the LTS's transition rows, as one sorted int64
    array (a Python set of millions of tuples would take gigabytes, copied into every worker)."""

    def __init__(self, rows, num_states: int, num_actions: int) -> None:
        rows = np.asarray(rows, dtype=np.int64).reshape(-1, 3)
        self.s, self.a = max(num_states, 1), max(num_actions, 1)
        self.codes = unique_sorted((rows[:, 0] * self.a + rows[:, 1]) * self.s + rows[:, 2])

    def __contains__(self, row) -> bool:
        src, act, dst = row
        if not (0 <= src < self.s and 0 <= act < self.a and 0 <= dst < self.s):
            return False
        code = (src * self.a + act) * self.s + dst
        i = int(np.searchsorted(self.codes, code))
        return i < len(self.codes) and int(self.codes[i]) == code

    def __len__(self) -> int:
        return len(self.codes)


# --- the checking context, shared with worker processes -------------------------------------
@dataclass
class Context:
    geo: Boundary
    witnesses: object
    names: tuple[str, ...]
    states: dict[tuple[str, ...], int]
    labels: dict[str, list[bool]]  # proposition -> value per state, for the checked propositions
    transitions: TransitionSet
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
            transitions=TransitionSet(lts.transitions, lts.num_states, len(lts.actions)),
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
