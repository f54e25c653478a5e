"""The free LTS as a turn-based game and its exact fixpoints (numpy, no numbers involved).

The controller picks a choice = (state, action) with action a robot move; the geometry (the
adversary) picks any of that choice's first exits. ``cpre(Z)`` is the set of states with a choice
whose exits all lie in Z. Safety is a greatest fixpoint, reachability a ranked attractor, Buchi a
nested fixpoint; each step of each iteration is one vectorised pass over the transition array.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lts2smv.lts import LTS

NO_CHOICE = -1


def _frozen(array, dtype) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, slots=True)
class Game:
    """Choices of the controller in CSR form over the LTS's sorted transitions.

    ``choice_src[c]``, ``choice_action[c]``: the state and action of choice c, sorted by
    (state, action); its exits are ``dst[choice_start[c]:choice_start[c + 1]]``.
    """

    num_states: int
    choice_src: np.ndarray
    choice_action: np.ndarray
    choice_start: np.ndarray
    dst: np.ndarray
    angelic: bool = False

    @property
    def num_choices(self) -> int:
        return len(self.choice_src)

    def exits(self, c: int) -> np.ndarray:
        return self.dst[self.choice_start[c]:self.choice_start[c + 1]]


def game_of(lts: LTS, moves: tuple[str, ...] | None = None, angelic: bool = False) -> Game:
    """The game whose choices are the LTS transitions grouped by (state, action).

    Only actions in ``moves`` are the controller's (default: every action but ``idle``, which is
    not a robot move; a deadlock state thus has no choice and loses every goal that needs a step).
    ``angelic``: the geometry picks the exit the controller wants (a baseline for benchmarks,
    showing what assuming a cooperative geometry would wrongly claim; never used to synthesise).
    """
    moves = tuple(a for a in lts.actions if a != "idle") if moves is None else moves
    allowed = np.array([a in moves for a in lts.actions], dtype=bool)
    trans = lts.transitions
    trans = trans[allowed[trans[:, 1]]] if len(trans) else trans.reshape(0, 3)
    if len(trans):
        new = np.ones(len(trans), dtype=bool)
        new[1:] = (trans[1:, 0] != trans[:-1, 0]) | (trans[1:, 1] != trans[:-1, 1])
        starts = np.flatnonzero(new)
    else:
        starts = np.zeros(0, dtype=np.int64)
    return Game(
        num_states=lts.num_states,
        choice_src=_frozen(trans[starts, 0], np.int64),
        choice_action=_frozen(trans[starts, 1], np.int64),
        choice_start=_frozen(np.append(starts, len(trans)), np.int64),
        dst=_frozen(trans[:, 2], np.int64),
        angelic=angelic,
    )


def safe_choices(game: Game, target: np.ndarray) -> np.ndarray:
    """Boolean per choice: every exit of the choice lies in ``target`` (angelic game: some exit)."""
    if not game.num_choices:
        return np.zeros(0, dtype=bool)
    bad = (~np.asarray(target, dtype=bool)[game.dst]).astype(np.int64)
    misses = np.add.reduceat(bad, game.choice_start[:-1])
    return misses < np.diff(game.choice_start) if game.angelic else misses == 0


def cpre(game: Game, target: np.ndarray) -> np.ndarray:
    """States with a choice whose exits all lie in ``target`` (the controllable predecessor)."""
    out = np.zeros(game.num_states, dtype=bool)
    out[game.choice_src[safe_choices(game, target)]] = True
    return out


def first_choice(game: Game, good: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Per state: the lowest-action good choice of the state, for ``states`` (mask), else NO_CHOICE."""
    out = np.full(game.num_states, NO_CHOICE, dtype=np.int64)
    sel = np.flatnonzero(good & np.asarray(states, dtype=bool)[game.choice_src])
    if len(sel):
        src, first = np.unique(game.choice_src[sel], return_index=True)
        out[src] = sel[first]
    return out


def safety(game: Game, safe: np.ndarray) -> np.ndarray:
    """The greatest fixpoint Z = safe & cpre(Z): states from which ``safe`` can hold forever."""
    z = np.asarray(safe, dtype=bool).copy()
    while True:
        nz = z & cpre(game, z)
        if np.array_equal(nz, z):
            return z
        z = nz


@dataclass(frozen=True, slots=True)
class Attractor:
    """States that can force a visit to the target (inside a region), with ranks and moves.

    ``rank[s]``: 0 on the target, i > 0 when s can force the target within i steps, -1 outside.
    ``choice[s]``: for rank > 0, the choice that decreases the rank (all its exits have a lower
    rank); NO_CHOICE elsewhere.
    """

    winning: np.ndarray
    rank: np.ndarray
    choice: np.ndarray


def _ranges(starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """The concatenation of ``arange(starts[i], ends[i])`` over i, without a Python loop."""
    lengths = ends - starts
    total = int(lengths.sum())
    if not total:
        return np.zeros(0, dtype=np.int64)
    offsets = np.repeat(starts - np.concatenate(([0], np.cumsum(lengths)[:-1])), lengths)
    return np.arange(total, dtype=np.int64) + offsets


def attractor(game: Game, target: np.ndarray, region: np.ndarray | None = None) -> Attractor:
    """The least fixpoint A = target | (region & cpre(A)), one layer per iteration.

    Each choice keeps a count of its exits outside A; a layer touches only the transitions into
    the states added by the previous layer, so the whole computation is linear in the number of
    transitions (as the classical counter algorithm), however many layers there are.
    """
    n = game.num_states
    region = np.ones(n, dtype=bool) if region is None else np.asarray(region, dtype=bool)
    won = np.asarray(target, dtype=bool) & region
    rank = np.where(won, 0, -1).astype(np.int64)
    choice = np.full(n, NO_CHOICE, dtype=np.int64)
    lengths = np.diff(game.choice_start)
    trans_choice = np.repeat(np.arange(game.num_choices, dtype=np.int64), lengths)
    by_dst = np.argsort(game.dst, kind="stable")
    dst_start = np.searchsorted(game.dst[by_dst], np.arange(n + 1))
    if game.angelic:  # a choice is good as soon as one exit is in A
        missing = np.ones(game.num_choices, dtype=np.int64)
    else:
        missing = lengths.astype(np.int64).copy()
    added = np.flatnonzero(won)
    level = 0
    while len(added):
        hits = trans_choice[by_dst[_ranges(dst_start[added], dst_start[added + 1])]]
        touched, counts = np.unique(hits, return_counts=True)
        before = missing[touched] > 0
        missing[touched] = np.maximum(missing[touched] - counts, 0)
        good_now = touched[before & (missing[touched] == 0)]
        src = game.choice_src[good_now]
        keep = region[src] & ~won[src]
        good_now, src = good_now[keep], src[keep]
        if not len(good_now):
            break
        level += 1
        # choices are sorted by (state, action): the first good one of each state is the lowest action
        states, first = np.unique(src, return_index=True)
        choice[states] = good_now[first]
        rank[states] = level
        won[states] = True
        added = states
    return Attractor(_frozen(won, bool), _frozen(rank, np.int64), _frozen(choice, np.int64))


def buchi(game: Game, recur: np.ndarray, region: np.ndarray) -> tuple[np.ndarray, Attractor]:
    """States inside ``region`` that can force infinitely many visits to ``recur`` staying in it.

    Z = nu Z. Attr_Z(recur & Z & cpre(Z)); returns Z and the attractor of the last round (whose
    choices lead to the recurrent states; at those, any choice staying in Z continues the play).
    """
    z = np.asarray(region, dtype=bool).copy()
    while True:
        target = np.asarray(recur, dtype=bool) & z & cpre(game, z)
        attr = attractor(game, target, z)
        if np.array_equal(attr.winning, z):
            return z, attr
        z = attr.winning.copy()
