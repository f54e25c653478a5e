"""Fair synthesis (every robot moves infinitely often): a hand-solved two-robot game, one-robot
games where fairness changes nothing, and random two-robot games whose strategies are checked
on their own play graph by a cycle test that shares no code with the solver."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lts2smv.lts import LTS
from lts2smv.synthesis.fair import solve_fair
from lts2smv.synthesis.goals import parse_goal
from lts2smv.synthesis.strategy import solve

from test_game import _has_cycle, game_lts, games

ACTIONS = ("r1_cw", "r1_ccw", "r2_cw", "r2_ccw")
FAIR_GOALS = ["G p", "G F q", "G p & G F q"]


def two_robot_lts(moves, n, p, q, initial=0) -> LTS:
    trans = [(s, a, d) for (s, a), ds in moves.items() for d in ds]
    labels = np.array([[s in p, s in q] for s in range(n)], dtype=bool).reshape(n, 2)
    return LTS(polygon=(("0", "0"),), robots=(("0", "0"), ("1", "0")), names=("r1", "r2"), policy="free",
               actions=ACTIONS, propositions=("p", "q"), sequences=tuple((f"s{s}",) for s in range(n)),
               labels=labels, robot_edges=np.zeros((n, 2)), robot_intervals=np.zeros((n, 2)),
               witnesses=tuple((("0", "0"), ("1", "0")) for _ in range(n)), initial=initial,
               transitions=np.array(trans).reshape(-1, 3))


def _free_wins(lts, goal):
    return set(np.flatnonzero(solve_fair(lts, parse_goal(goal, lts.propositions)).free_winning()).tolist())


def test_hand_game_fairness_matters():
    # r1 shuttles 0 <-> 1 safely; any move of r2 falls into the unsafe trap 2 (drawn by hand)
    moves = {(0, 0): [1], (1, 0): [0], (0, 2): [2], (1, 2): [2], (2, 0): [2], (2, 2): [2]}
    lts = two_robot_lts(moves, 3, {0, 1}, {0})
    for goal in ("G p", "G p & G F q"):
        assert set(np.flatnonzero(solve(lts, parse_goal(goal, lts.propositions)).winning).tolist()) == {0, 1}
        assert _free_wins(lts, goal) == set()
    # let r2 step from 1 back to 0: now both robots can move forever inside {0, 1}
    moves[(1, 2)] = [0]
    lts = two_robot_lts(moves, 3, {0, 1}, {0})
    assert _free_wins(lts, "G p") == {0, 1}
    assert _free_wins(lts, "G p & G F q") == {0, 1}
    # r2's move from 1 may also fall into 2 (two first exits): fairness loses again
    moves[(1, 2)] = [0, 2]
    lts = two_robot_lts(moves, 3, {0, 1}, {0})
    assert _free_wins(lts, "G p") == set()


@settings(max_examples=150)
@given(games(), st.sampled_from(FAIR_GOALS))
def test_one_robot_fairness_changes_nothing(game, goal):
    n, moves, p, q = game
    lts = game_lts(moves, n, p, q)
    plain = set(np.flatnonzero(solve(lts, parse_goal(goal, lts.propositions)).winning).tolist())
    assert _free_wins(lts, goal) == plain


@st.composite
def two_robot_games(draw):
    n = draw(st.integers(1, 4))
    moves = {}
    for s in range(n):
        acts = draw(st.sets(st.integers(0, 3), min_size=1, max_size=4))
        for a in sorted(acts):
            moves[(s, a)] = sorted(draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=2)))
    return n, moves, draw(st.sets(st.integers(0, n - 1))), draw(st.sets(st.integers(0, n - 1)))


@settings(max_examples=200)
@given(two_robot_games(), st.sampled_from(FAIR_GOALS))
def test_fair_strategies_win_on_their_play_graph(game, goal):
    n, moves, p, q = game
    lts = two_robot_lts(moves, n, p, q)
    g = parse_goal(goal, lts.propositions)
    strategy = solve_fair(lts, g)
    layers = strategy.layers
    plain = set(np.flatnonzero(solve(lts, g).winning).tolist())
    fair = set(np.flatnonzero(strategy.free_winning()).tolist())
    assert fair <= plain
    q_need = g.recur is not None
    p_need = g.safe is not None
    for start in fair:
        # the play graph from (start, 0): nodes (state, mode), edges labelled by the moving robot
        nodes, stack, edges = {(start, 0)}, [(start, 0)], []
        while stack:
            s, j = stack.pop()
            e = s * layers + j
            a = int(strategy.action[e])
            assert a >= 0, "the fair strategy halts inside its winning region"
            for d in moves[(s, a)]:
                nxt = (d, int(strategy.next_layer[e]))
                edges.append(((s, j), nxt, a // 2))
                if nxt not in nodes:
                    nodes.add(nxt)
                    stack.append(nxt)
        if p_need:
            assert all(s in p for s, _ in nodes)
        succ_without = lambda keep: {v: [b for a_, b, r in edges if a_ == v and keep(a_, r)] for v in nodes}
        if q_need:  # no cycle through states without q
            succ = succ_without(lambda v, r: v[0] not in q)
            assert not _has_cycle(succ, {v for v in nodes if v[0] not in q})
        for robot in (0, 1):  # no cycle on which this robot never moves
            succ = succ_without(lambda v, r, robot=robot: r != robot)
            assert not _has_cycle(succ, nodes)
