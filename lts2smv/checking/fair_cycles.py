"""``G F q`` under weak fairness, checked exactly on the explicit graph (a third checker beside NuSMV and Storm).

Weak fairness is the one NuSMV gets from ``--fair``: for every robot r, infinitely often r moves
(a ``r_cw``, ``r_ccw`` or ``r_stay`` transition) or r is not enabled (``!enabled_r``; a state
without that proposition counts as enabled). ``G F q`` fails iff some fair path from the initial
state ends in ``!q`` states for ever. Those paths live in the greatest set Z of reachable ``!q``
states such that from every state of Z, for every robot r, a path inside Z reaches an r-move
that stays in Z, or a state of Z where r is disabled with a successor in Z (the Emerson-Lei
fixpoint; Z is empty iff the property holds). Each reachability is a backward breadth-first
search over the reversed edges, a frontier at a time with numpy.
"""
from __future__ import annotations

import numpy as np

from lts2smv.lts import LTS
from lts2smv.sorting import unique_sorted


def _spans(starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Concatenation of arange(s, e) for every pair (numpy only)."""
    lengths = ends - starts
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    offsets = np.repeat(starts - np.concatenate(([0], np.cumsum(lengths)[:-1])), lengths)
    return np.arange(total, dtype=np.int64) + offsets


class _Graph:
    """Forward and reversed edge lists of an LTS in CSR form."""

    def __init__(self, lts: LTS):
        n = lts.num_states
        t = lts.transitions
        self.n, self.src, self.act, self.dst = n, t[:, 0], t[:, 1], t[:, 2]
        self.fwd = np.searchsorted(self.src, np.arange(n + 1))
        order = np.argsort(self.dst, kind="stable")
        self.rev_src, self.rev_dst = self.src[order], self.dst[order]
        self.rev = np.searchsorted(self.rev_dst, np.arange(n + 1))

    def forward(self, start: np.ndarray, inside: np.ndarray) -> np.ndarray:
        """States of ``inside`` reachable from ``start`` (itself inside) through ``inside``."""
        seen = start & inside
        frontier = np.flatnonzero(seen)
        while len(frontier):
            succ = self.dst[_spans(self.fwd[frontier], self.fwd[frontier + 1])]
            succ = unique_sorted(succ[inside[succ] & ~seen[succ]])
            seen[succ] = True
            frontier = succ
        return seen

    def backward(self, goal: np.ndarray, inside: np.ndarray) -> np.ndarray:
        """States of ``inside`` with a path inside ``inside`` to ``goal`` (goal included)."""
        seen = goal & inside
        frontier = np.flatnonzero(seen)
        while len(frontier):
            pred = self.rev_src[_spans(self.rev[frontier], self.rev[frontier + 1])]
            pred = unique_sorted(pred[inside[pred] & ~seen[pred]])
            seen[pred] = True
            frontier = pred
        return seen


def robot_moves(lts: LTS) -> list[np.ndarray]:
    """Per robot: boolean over actions, its moves (cw, ccw, stay)."""
    out = []
    for r in lts.names:
        mine = {f"{r}_cw", f"{r}_ccw", f"{r}_stay"}
        out.append(np.array([a in mine for a in lts.actions], dtype=bool))
    return out


def fair_avoiding(lts: LTS, q: np.ndarray) -> np.ndarray:
    """Z: the reachable ``!q`` states from which a weakly fair path stays in ``!q`` for ever."""
    g = _Graph(lts)
    start = np.zeros(g.n, dtype=bool)
    start[lts.initial] = True
    z = g.forward(start, np.ones(g.n, dtype=bool)) & ~q
    moves = robot_moves(lts)
    disabled = [~lts.holds(f"enabled_{r}") if f"enabled_{r}" in lts.propositions else np.zeros(g.n, dtype=bool)
                for r in lts.names]
    while True:
        before = int(z.sum())
        stays = z[g.src] & z[g.dst]  # edges inside Z
        has_next = np.zeros(g.n, dtype=bool)
        has_next[g.src[stays]] = True
        z &= has_next
        for r in range(len(lts.names)):
            stays = z[g.src] & z[g.dst]
            good = np.zeros(g.n, dtype=bool)
            good[g.src[stays & moves[r][g.act]]] = True
            good |= disabled[r] & z & has_next
            z &= g.backward(good, z)
        if int(z.sum()) == before:
            return z


def gf_fair_holds(lts: LTS, q: np.ndarray) -> bool:
    """Whether every weakly fair path from the initial state satisfies ``G F q``."""
    return not fair_avoiding(lts, q).any()
