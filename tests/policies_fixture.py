"""Plugin policies for the state-space tests (loaded as tests.policies_fixture:NAME)."""
from __future__ import annotations


def only_r1(view):
    """Only robot r1 moves, both directions."""
    return {"r1_cw", "r1_ccw"}


def nothing(view):
    """No move is ever enabled: every reachable state deadlocks."""
    return set()


def cw_while_connected(view):
    """Every robot may move clockwise, and counterclockwise only while all are connected."""
    moves = {f"{r}_cw" for r in view.names}
    if "connectivity" in view.labels:
        moves |= {f"{r}_ccw" for r in view.names}
    return moves


def bogus(view):
    return {"r9_up"}
