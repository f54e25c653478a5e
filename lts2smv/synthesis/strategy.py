"""Winning region and a memoryless winning strategy of a goal on the free LTS (sure winning:
every first exit of every chosen move, chosen by the geometry, is accounted for)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lts2smv.lts import LTS
from lts2smv.synthesis.game import NO_CHOICE, Game, attractor, buchi, first_choice, game_of, safe_choices, safety
from lts2smv.synthesis.goals import Goal, evaluate
from lts2smv.sorting import unique_sorted


@dataclass(frozen=True, slots=True)
class Strategy:
    """``winning[s]``: the goal can be forced from s. ``action[s]``: the LTS action index the
    controller plays in s (-1: none, the controller halts there)."""

    goal: Goal
    winning: np.ndarray
    action: np.ndarray
    initial: int

    @property
    def wins(self) -> bool:
        return bool(self.winning[self.initial])


def _actions(game: Game, choice: np.ndarray) -> np.ndarray:
    return np.where(choice >= 0, game.choice_action[np.maximum(choice, 0)], -1)


def _staying(game: Game, region: np.ndarray, where: np.ndarray) -> np.ndarray:
    """Per state in ``where``: the first choice all of whose exits stay in ``region``."""
    return first_choice(game, safe_choices(game, region), where)


def solve(lts: LTS, goal: Goal, *, angelic: bool = False) -> Strategy:
    """Exact winning region of ``goal`` and one memoryless strategy winning from all of it.

    ``angelic`` (benchmarks only): pretend the geometry picks the exit the controller wants.
    """
    game = game_of(lts, angelic=angelic)
    n = lts.num_states
    everywhere = np.ones(n, dtype=bool)
    if goal.safe is not None:
        region = safety(game, evaluate(goal.safe, lts))
    else:
        region = everywhere
    choice = np.full(n, NO_CHOICE, dtype=np.int64)
    if goal.reach is not None:
        attr = attractor(game, evaluate(goal.reach, lts), region)
        win = attr.winning
        moving = attr.rank > 0
        choice[moving] = attr.choice[moving]
        # once the target is reached: with a G part, stay safe (possible everywhere in the region);
        # without one, stay in the winning region if some move allows it, else halt
        keep = region if goal.safe is not None else win
        rest = keep & ~moving
        choice[rest] = _staying(game, keep, rest)[rest]
    elif goal.recur is not None:
        win, attr = buchi(game, evaluate(goal.recur, lts), region)
        moving = attr.rank > 0
        choice[moving] = attr.choice[moving]
        rest = win & ~moving
        choice[rest] = _staying(game, win, rest)[rest]
    else:
        win = region
        choice[win] = _staying(game, win, win)[win]
    return Strategy(goal, win.copy(), _actions(game, choice), lts.initial)


def reachable_under(lts: LTS, strategy: Strategy) -> np.ndarray:
    """States reachable from the initial state when the controller plays ``strategy``."""
    trans = lts.transitions
    played = trans[strategy.action[trans[:, 0]] == trans[:, 1]]
    starts = np.searchsorted(played[:, 0], np.arange(lts.num_states + 1))
    seen = np.zeros(lts.num_states, dtype=bool)
    seen[lts.initial] = True
    frontier = np.array([lts.initial])
    while len(frontier):
        if len(frontier) * 64 > lts.num_states:  # a wide level: one pass over the played moves
            inside = np.zeros(lts.num_states, dtype=bool)
            inside[frontier] = True
            nxt = played[inside[played[:, 0]], 2]
        else:
            nxt = np.concatenate([played[starts[s]:starts[s + 1], 2] for s in frontier.tolist()])
        nxt = unique_sorted(nxt)
        nxt = nxt[~seen[nxt]]
        seen[nxt] = True
        frontier = nxt
    return seen
