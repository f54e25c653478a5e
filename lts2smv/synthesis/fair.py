"""Fair synthesis: besides the goal, every robot must move infinitely often.

``G p & G F q`` plus ``G F (ri moves)`` for every robot is a generalized Buchi goal. The game is
expanded by a counter j in 0..k (the next obligation: j = 0 waits for q, j = i + 1 for a move of
robot i); the counter advances by one when its obligation is met in a step, and it returns to 0
only after all are met, so visiting {j = 0, q} infinitely often is the whole goal (a plain Buchi
game on the expanded states). The winning strategy is memoryless on (state, j): j becomes the
controller's mode, and the next mode depends only on the state and the move, never on the exit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lts2smv.lts import LTS
from lts2smv.synthesis.game import NO_CHOICE, Game, buchi, first_choice, game_of, safe_choices, safety
from lts2smv.synthesis.goals import Goal, evaluate


@dataclass(frozen=True, slots=True)
class FairStrategy:
    """On expanded states e = s * layers + j: ``winning[e]``, ``action[e]`` (LTS action or -1)
    and ``next_layer[e]`` (the counter after the move)."""

    goal: Goal
    layers: int
    winning: np.ndarray
    action: np.ndarray
    next_layer: np.ndarray
    initial: int

    @property
    def wins(self) -> bool:
        return bool(self.winning[self.initial * self.layers])

    def free_winning(self) -> np.ndarray:
        """Free states from which the goal can be forced with the counter at 0 (a fresh start)."""
        return self.winning[0::self.layers].copy()


def robot_of_action(lts: LTS) -> np.ndarray:
    """Robot index of each LTS action (-1 for idle)."""
    out = np.full(len(lts.actions), -1, dtype=np.int64)
    for r, name in enumerate(lts.names):
        for move in ("cw", "ccw"):
            if f"{name}_{move}" in lts.actions:
                out[lts.actions.index(f"{name}_{move}")] = r
    return out


def expanded_game(lts: LTS, recur: np.ndarray) -> tuple[Game, np.ndarray]:
    """The game on (state, counter); returns it and the counter after each expanded choice."""
    base = game_of(lts)
    layers = len(lts.names) + 1
    robot = robot_of_action(lts)[base.choice_action]
    c = np.repeat(np.arange(base.num_choices), layers)
    j = np.tile(np.arange(layers), base.num_choices)
    order = np.lexsort((c, base.choice_src[c] * layers + j))
    c, j = c[order], j[order]
    src = base.choice_src[c]
    met = np.where(j == 0, np.asarray(recur, dtype=bool)[src], robot[c] == j - 1)
    nxt = np.where(met, (j + 1) % layers, j)
    lengths = np.diff(base.choice_start)[c]
    starts = np.concatenate(([0], np.cumsum(lengths)))
    # exits of expanded choice x: base exits of c[x], in the layer nxt[x]
    pos = np.arange(starts[-1]) - np.repeat(starts[:-1], lengths) + np.repeat(base.choice_start[c], lengths)
    dst = base.dst[pos] * layers + np.repeat(nxt, lengths)
    game = Game(num_states=lts.num_states * layers, choice_src=src * layers + j, choice_action=base.choice_action[c],
                choice_start=starts.astype(np.int64), dst=dst.astype(np.int64))
    return game, nxt


def solve_fair(lts: LTS, goal: Goal) -> FairStrategy:
    """Goal ``G p``, ``G F q`` or ``G p & G F q`` with every robot moving infinitely often."""
    if goal.reach is not None:
        raise ValueError("fair synthesis takes G p, G F q or G p & G F q")
    n, layers = lts.num_states, len(lts.names) + 1
    recur = evaluate(goal.recur, lts) if goal.recur is not None else np.ones(n, dtype=bool)
    safe = evaluate(goal.safe, lts) if goal.safe is not None else np.ones(n, dtype=bool)
    game, nxt = expanded_game(lts, recur)
    layer = np.tile(np.arange(layers), n)
    region = safety(game, np.repeat(safe, layers))
    win, attr = buchi(game, np.repeat(recur, layers) & (layer == 0), region)
    choice = np.full(game.num_states, NO_CHOICE, dtype=np.int64)
    moving = attr.rank > 0
    choice[moving] = attr.choice[moving]
    rest = win & ~moving
    choice[rest] = first_choice(game, safe_choices(game, win), rest)[rest]
    ok = choice >= 0
    action = np.full(game.num_states, -1, dtype=np.int64)
    action[ok] = game.choice_action[choice[ok]]
    next_layer = np.full(game.num_states, -1, dtype=np.int64)
    next_layer[ok] = nxt[choice[ok]]
    return FairStrategy(goal, layers, win.copy(), action, next_layer, lts.initial)


def reachable_fair(lts: LTS, strategy: FairStrategy) -> np.ndarray:
    """Expanded states reachable from (initial, 0) under the strategy."""
    layers = strategy.layers
    trans = lts.transitions
    starts = np.searchsorted(trans[:, 0] * (len(lts.actions) + 1) + trans[:, 1],
                             np.arange(lts.num_states * (len(lts.actions) + 1) + 1))
    seen = np.zeros(lts.num_states * layers, dtype=bool)
    stack = [lts.initial * layers]
    seen[stack[0]] = True
    while stack:
        e = stack.pop()
        a = int(strategy.action[e])
        if a < 0:
            continue
        s = e // layers
        key = s * (len(lts.actions) + 1) + a
        for d in trans[starts[key]:starts[key + 1], 2].tolist():
            x = d * layers + int(strategy.next_layer[e])
            if not seen[x]:
                seen[x] = True
                stack.append(x)
    return seen
