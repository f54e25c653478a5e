"""What a robot observes in each free state, and guards evaluated on all free states at once.

An observation table holds, per free LTS state, the facts the guard atoms read: visibility
(``see_ri_rj``), each robot's 1-based edge and interval, the kind of token just clockwise and
counterclockwise of each robot in the boundary sequence, the global labels and the sequence.
Guards are evaluated as numpy boolean vectors over all free states, so a product build does
no per-state Python work for them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from lts2smv.errors import InputError
from lts2smv.lts import LTS
from lts2smv.algorithms.model import Bin, Const, Not, Obs

VERTEX, PROJECTION = -1, -2


def token_kind(token: str, names: Sequence[str]) -> int:
    """Robot index, VERTEX (the token is or contains a vertex) or PROJECTION."""
    if token in names:
        return names.index(token)
    return VERTEX if any(">" not in part for part in token.split("=")) else PROJECTION


def neighbours(sequence: Sequence[str], names: Sequence[str]) -> np.ndarray:
    """(k, 2) array: kind of the token clockwise (column 0) and counterclockwise (1) of each robot."""
    out = np.zeros((len(names), 2), dtype=np.int8)
    n = len(sequence)
    for i, tok in enumerate(sequence):
        if tok in names:
            r = names.index(tok)
            out[r, 0] = token_kind(sequence[(i + 1) % n], names)
            out[r, 1] = token_kind(sequence[(i - 1) % n], names)
    return out


@dataclass
class ObservationTable:
    """Facts of every state of a free LTS; neighbours and the sequence index are computed on demand."""

    lts: LTS
    _neighbours: np.ndarray | None = field(default=None, repr=False)
    _at: dict | None = field(default=None, repr=False)

    @property
    def names(self) -> tuple[str, ...]:
        return self.lts.names

    @property
    def size(self) -> int:
        return self.lts.num_states

    def neighbour_kinds(self) -> np.ndarray:
        """(N, k, 2) int8 array, computed once from the sequences."""
        if self._neighbours is None:
            names = list(self.names)
            self._neighbours = np.stack([neighbours(self.lts.sequences[s], names) for s in range(self.size)]) \
                if self.size else np.zeros((0, len(names), 2), np.int8)
        return self._neighbours

    def state_of_sequence(self, seq: tuple[str, ...]) -> int | None:
        if self._at is None:
            self._at = {tuple(self.lts.sequences[s]): s for s in range(self.size)}
        return self._at.get(tuple(seq))

    def label(self, name: str) -> np.ndarray:
        return self.lts.holds(name)

    def robot(self, name: str, where: str) -> int:
        if name not in self.names:
            raise InputError(f"{where}: unknown robot {name!r}; the system's robots are {', '.join(self.names)}")
        return self.names.index(name)

    def sees(self, i: int, j: int) -> np.ndarray:
        if i == j:
            return np.ones(self.size, dtype=bool)
        a, b = sorted((i, j))
        return self.label(f"see_{self.names[a]}_{self.names[b]}")

    def describe(self, state: int, robot: int | None) -> str:
        """The observation of ``robot`` (or every robot) in a free state, as guard atoms."""
        names = self.names
        who = range(len(names)) if robot is None else [robot]
        kinds = self.neighbour_kinds()[state]
        parts = []
        for r in who:
            pre = "" if robot is not None else f"{names[r]}."
            kind = lambda v: ("vertex" if v == VERTEX else "projection" if v == PROJECTION else names[v])
            parts += [f"{pre}edge = {int(self.lts.robot_edges[state, r]) + 1}",
                      f"{pre}interval = {int(self.lts.robot_intervals[state, r])}",
                      f"{pre}next_is {kind(kinds[r, 0])}", f"{pre}prev_is {kind(kinds[r, 1])}"]
            for o in range(len(names)):
                if o != r:
                    parts.append(("" if self.sees(r, o)[state] else "!") + f"{pre.replace('.', ' ')}sees {names[o]}")
        for lab in ("connectivity", "covering"):
            parts.append(("" if self.label(lab)[state] else "!") + lab)
        return ", ".join(parts)


def evaluate(guard, table: ObservationTable, me: int | None, mode: str, where: str) -> np.ndarray:
    """Boolean vector over free states: where ``guard`` holds for robot ``me`` in ``mode``.

    ``me`` is None for a central controller (every local atom then names its robot).
    """
    n = table.size
    if isinstance(guard, Const):
        return np.full(n, guard.value, dtype=bool)
    if isinstance(guard, Not):
        return ~evaluate(guard.arg, table, me, mode, where)
    if isinstance(guard, Bin):
        a = evaluate(guard.left, table, me, mode, where)
        b = evaluate(guard.right, table, me, mode, where)
        return {"&": a & b, "|": a | b, "->": ~a | b, "<->": a == b}[guard.op]
    assert isinstance(guard, Obs)
    at = f"{where} at column {guard.column}"
    subject = me if guard.subject is None else table.robot(guard.subject, at)
    if guard.what == "mode":
        return np.full(n, guard.arg == mode, dtype=bool)
    if guard.what == "label":
        if guard.arg not in table.lts.propositions or guard.arg == "deadlock":
            known = [p for p in table.lts.propositions if p != "deadlock"]
            raise InputError(f"{at}: unknown label {guard.arg!r}; labels of this system: {', '.join(known)}")
        return table.label(guard.arg).copy()
    if guard.what == "at":
        s = table.state_of_sequence(guard.arg)
        if s is None:
            raise InputError(f"{at}: the sequence {' '.join(guard.arg)!r} is not a state of this system's free LTS; "
                             f"copy a sequence printed by 'lts2smv info' or a trace")
        out = np.zeros(n, dtype=bool)
        out[s] = True
        return out
    if (guard.what == "sees" or guard.what == "seen_by") and guard.arg in ("any", "all") and guard.arg not in table.names:
        others = [table.sees(subject, o) for o in range(len(table.names)) if o != subject]
        if not others:
            return np.full(n, guard.arg == "all", dtype=bool)
        return np.logical_or.reduce(others) if guard.arg == "any" else np.logical_and.reduce(others)
    if guard.what == "sees" or guard.what == "seen_by":
        other = table.robot(guard.arg, at)
        if other == subject:
            raise InputError(f"{at}: a robot is not said to see itself ({guard.arg!r}); name another robot")
        return table.sees(subject, other).copy()
    if guard.what == "edge":
        return table.lts.robot_edges[:, subject] == guard.arg - 1
    if guard.what == "interval":
        return table.lts.robot_intervals[:, subject] == guard.arg
    if guard.what in ("next_is", "prev_is"):
        col = 0 if guard.what == "next_is" else 1
        kinds = table.neighbour_kinds()[:, subject, col]
        if guard.arg == "vertex":
            return kinds == VERTEX
        if guard.arg == "projection":
            return kinds == PROJECTION
        if guard.arg == "robot":
            return kinds >= 0
        return kinds == table.robot(guard.arg, at)
    raise AssertionError(guard.what)  # pragma: no cover
