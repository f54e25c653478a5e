"""Replayed counterexamples: only the acting robot moves, and every frame is in its state.

Each frame is checked with the validator's own geometry (not the builder's), so a replay that
put a robot at a point of another state would fail here.
"""
from __future__ import annotations

import random
from pathlib import Path

import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.events import compute_events
from lts2smv.checking.replay import replay
from lts2smv.system import load_system
from lts2smv.validating.sampling import Context
from repo_paths import ROOT as REPO_ROOT

ROOT = REPO_ROOT


def random_paths(lts, count: int, length: int, seed: int):
    succ: dict[int, list[tuple[int, int]]] = {}
    for s, a, d in lts.transitions.tolist():
        succ.setdefault(s, []).append((a, d))
    rng = random.Random(seed)
    for _ in range(count):
        states, actions = [lts.initial], [None]
        for _ in range(length):
            a, d = rng.choice(succ[states[-1]])
            states.append(d)
            actions.append(lts.actions[a])
        yield states, actions


def replayed(path: Path, count: int):
    system = load_system(path)
    ev = compute_events(system)
    lts = build_lts(system, events=ev)
    ctx = Context.of(lts)
    for states, actions in random_paths(lts, count, 15, seed=7):
        configs = replay(lts, ev, states, actions)
        for i, (state, points) in enumerate(zip(states, configs)):
            spots = [ctx.geo.spot_of(p) for p in points]
            assert ctx.states[ctx.observe(spots, full=False).sequence] == state, (states[: i + 1], actions[: i + 1])
        yield lts, states, actions, configs


def movers(lts, actions, configs):
    """For each move: (acting robot, robots whose position changed)."""
    out = []
    for i in range(1, len(configs)):
        robot = lts.names.index(actions[i].rsplit("_", 1)[0])
        out.append((robot, [r for r in range(len(lts.names)) if configs[i][r] != configs[i - 1][r]]))
    return out


def test_on_the_l_shape_only_the_acting_robot_ever_moves():
    for lts, _, actions, configs in replayed(ROOT / "examples" / "lshape.json", 60):
        for robot, changed in movers(lts, actions, configs):
            assert changed == [robot]


@pytest.mark.parametrize("name", ["fig1b", "fig1d"])
def test_every_replayed_frame_lies_in_its_state(name):
    # A move the current positions cannot make (the transition comes from another cell of the
    # same state) falls back to the next state's witness; the frame must still be in its state.
    # Such moves are rare (a few in a thousand here), so most frames must be continuous.
    continuous = total = 0
    for lts, _, actions, configs in replayed(ROOT / "benchmarks" / "polygons" / f"{name}.json", 40):
        moved = movers(lts, actions, configs)
        continuous += sum(changed == [robot] for robot, changed in moved)
        total += len(moved)
    assert continuous >= 0.9 * total
