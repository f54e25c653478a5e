"""The state space container: states as integer keys with a witness each, and the raw transitions."""
from __future__ import annotations

from array import array
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from lts2smv.abstraction.events import Events

Key = tuple[int, ...]


def unique_rows(rows: np.ndarray, n: int) -> np.ndarray:
    """Sorted distinct (src, act, dst) rows, via one integer code per row."""
    if not len(rows):
        return rows.reshape(0, 3)
    acts = int(rows[:, 1].max()) + 1
    code = (rows[:, 0] * acts + rows[:, 1]) * n + rows[:, 2]
    code = np.unique(code)
    dst = code % n
    rest = code // n
    return np.stack([rest // acts, rest % acts, dst], axis=1)


def pair_slots(k: int) -> list[tuple[int, int]]:
    """The robot pairs (i, j), i < j, in the order of the pair bits of a key."""
    return [(i, j) for i in range(k) for j in range(i + 1, k)]


@dataclass
class Space:
    """States as keys (intervals, then one bit mask per robot pair), witnesses, raw transitions."""

    events: Events
    k: int
    keys: list[Key] = field(default_factory=list)
    witness: list[tuple[Fraction, ...]] = field(default_factory=list)
    index: dict[Key, int] = field(default_factory=dict)
    src: array = field(default_factory=lambda: array("q"))
    act: array = field(default_factory=lambda: array("q"))
    dst: array = field(default_factory=lambda: array("q"))

    def add(self, key: Key, witness: tuple[Fraction, ...]) -> int:
        sid = self.index.get(key)
        if sid is None:
            sid = len(self.keys)
            self.index[key] = sid
            self.keys.append(key)
            self.witness.append(witness)
        return sid

    extra: list = field(default_factory=list)

    def walked_rows(self) -> np.ndarray:
        if not len(self.src):
            return np.zeros((0, 3), np.int64)
        return np.stack([np.frombuffer(a, dtype=np.int64) for a in (self.src, self.act, self.dst)], axis=1)

    def transitions(self) -> np.ndarray:
        """All transitions, sorted, without repeats."""
        rows = np.concatenate([self.walked_rows(), *self.extra]) if self.extra else self.walked_rows()
        return unique_rows(rows, len(self.keys))
