"""The game solver against hand-solved games and against brute force over all memoryless
strategies (which suffice for safety, reachability and Buchi goals of turn-based games)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lts2smv.lts import LTS
from lts2smv.synthesis.goals import parse_goal
from lts2smv.synthesis.strategy import solve

GOALS = ["F q", "G p", "G p & F q", "F q & G p", "G F q", "G p & G F q", "G !q"]


def game_lts(moves: dict[tuple[int, int], list[int]], n: int, p: set[int], q: set[int], initial: int = 0) -> LTS:
    """One robot r1; action 0 = r1_cw, 1 = r1_ccw; ``moves[(s, a)]`` = the exits of a in s."""
    trans = [(s, a, d) for (s, a), ds in moves.items() for d in ds]
    labels = np.array([[s in p, s in q] for s in range(n)], dtype=bool).reshape(n, 2)
    return LTS(polygon=(("0", "0"),), robots=(("0", "0"),), names=("r1",), policy="free",
               actions=("r1_cw", "r1_ccw"), propositions=("p", "q"),
               sequences=tuple((f"s{s}",) for s in range(n)), labels=labels,
               robot_edges=np.zeros((n, 1)), robot_intervals=np.zeros((n, 1)),
               witnesses=tuple(((("0", "0"),)) for _ in range(n)), initial=initial,
               transitions=np.array(trans).reshape(-1, 3))


# Drawn by hand: a = r1_cw, b = r1_ccw; 0 -a-> {1, 2} is a move with two first exits.
HAND = {
    (0, 0): [1, 2], (0, 1): [3],
    (1, 0): [4], (1, 1): [0],
    (2, 0): [2], (2, 1): [5],
    (3, 0): [3], (3, 1): [3],
    (4, 0): [4], (4, 1): [1],
    (5, 0): [3], (5, 1): [3, 2],
    (6, 0): [4], (6, 1): [6],
    (7, 0): [6], (7, 1): [7],
}
HAND_P = {0, 1, 2, 4, 5, 7}
HAND_Q = {4}
# Solved by hand: 0 cannot force 4 (exit 2 of its a-move is a trap); 5 may fall into 3 either way;
# 7 reaches 4 only through 6, which violates p.
HAND_WINS = {
    "F q": {1, 4, 6, 7},
    "G p": {0, 1, 2, 4, 7},
    "G p & F q": {1, 4},
    "F q & G p": {1, 4},
    "G F q": {1, 4, 6, 7},
    "G p & G F q": {1, 4},
    "G !q": {0, 1, 2, 3, 5, 6, 7},
}


@pytest.mark.parametrize("goal", GOALS)
def test_hand_solved_game(goal):
    lts = game_lts(HAND, 8, HAND_P, HAND_Q)
    strategy = solve(lts, parse_goal(goal, lts.propositions))
    assert set(np.flatnonzero(strategy.winning).tolist()) == HAND_WINS[goal]
    assert strategy.wins == (0 in HAND_WINS[goal])


# ---------------------------------------------------------------- brute force

def _reach(succ, start):
    seen, stack = {start}, [start]
    while stack:
        for d in succ[stack.pop()]:
            if d not in seen:
                seen.add(d)
                stack.append(d)
    return seen


def _has_cycle(succ, nodes):
    """A cycle inside ``nodes`` (Kahn's algorithm on the induced subgraph)."""
    indeg = {v: 0 for v in nodes}
    for v in nodes:
        for d in succ[v]:
            if d in nodes:
                indeg[d] += 1
    queue = [v for v in nodes if indeg[v] == 0]
    removed = 0
    while queue:
        v = queue.pop()
        removed += 1
        for d in succ[v]:
            if d in nodes:
                indeg[d] -= 1
                if indeg[d] == 0:
                    queue.append(d)
    return removed < len(nodes)


def satisfied(goal: str, succ, start, p, q) -> bool:
    """Does every path of the one-player graph ``succ`` from ``start`` satisfy ``goal``?
    A state without successors ends the path: that violates every goal but a reached F q."""
    reach = _reach(succ, start)
    stuck = {v for v in reach if not succ[v]}
    safe_ok = lambda prop: all(v in prop for v in reach) and not stuck
    if goal in ("F q", "G p & F q", "F q & G p"):
        if goal != "F q" and not safe_ok(p):
            return False
        before = set()  # states reachable without passing through q
        stack = [start] if start not in q else []
        while stack:
            v = stack.pop()
            if v in before:
                continue
            before.add(v)
            stack += [d for d in succ[v] if d not in q]
        return not (before & stuck) and not _has_cycle(succ, before)
    if goal == "G p":
        return safe_ok(p)
    if goal == "G !q":
        return safe_ok(set(range(len(succ))) - q)
    if goal in ("G F q", "G p & G F q"):
        if goal != "G F q" and not safe_ok(p):
            return False
        return not stuck and not _has_cycle(succ, reach - q)
    raise AssertionError(goal)


def brute_winning(goal, moves, n, p, q) -> set[int]:
    options = [[a for a in (0, 1) if (s, a) in moves] for s in range(n)]
    won = set()
    for sigma in itertools.product(*options):
        succ = [moves[(s, sigma[s])] for s in range(n)]
        won |= {s for s in range(n) if satisfied(goal, succ, s, p, q)}
    return won


@st.composite
def games(draw):
    n = draw(st.integers(1, 5))
    moves = {}
    for s in range(n):
        acts = draw(st.sampled_from([(0,), (1,), (0, 1)]))
        for a in acts:
            moves[(s, a)] = sorted(draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=3)))
    p = draw(st.sets(st.integers(0, n - 1)))
    q = draw(st.sets(st.integers(0, n - 1)))
    return n, moves, p, q


def test_the_evaluator_on_the_hand_game():
    """The brute force reproduces the hand solution, so it can be trusted on random games."""
    for goal in GOALS:
        assert brute_winning(goal, HAND, 8, HAND_P, HAND_Q) == HAND_WINS[goal]


@settings(max_examples=300)
@given(games(), st.sampled_from(GOALS))
def test_winning_region_and_strategy_match_brute_force(game, goal):
    n, moves, p, q = game
    lts = game_lts(moves, n, p, q)
    strategy = solve(lts, parse_goal(goal, lts.propositions))
    won = set(np.flatnonzero(strategy.winning).tolist())
    assert won == brute_winning(goal, moves, n, p, q)
    # the strategy itself wins from every winning state (halting only where F q is met)
    succ = [moves[(s, int(strategy.action[s]))] if strategy.action[s] >= 0 else [] for s in range(n)]
    for s in won:
        if goal == "F q":
            # a halt is only allowed on q; count it as reached
            halted_ok = [d for d in range(n) if not succ[d] and d in q]
            succ2 = [list(x) if x or d not in halted_ok else [d] for d, x in enumerate(succ)]
            assert satisfied(goal, succ2, s, p, q)
        else:
            assert satisfied(goal, succ, s, p, q)
