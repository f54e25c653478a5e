"""Robot symmetry: all robots are alike, so robot m's moves are robot 0's with the roles exchanged."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.keyarray import KeyCodes, SortedCodes, SwapTable, exchanged_keys
from lts2smv.abstraction.space import Key, Space, unique_rows


class Roles:
    """Relabels states: a pair's bits seen from the other robot, a key with the robots permuted."""

    def __init__(self, geo: Geometry, k: int, slots: Sequence[tuple[int, int]], slot_index: dict):
        self.geo, self.k, self.slots, self.slot_index = geo, k, slots, slot_index
        self._swapped: dict = {}

    def swap_bits(self, a: int, b: int, bits: int) -> int:
        """Bits of the pair seen from the other robot: comparisons of (a, b) as those of (b, a)."""
        key = (a, b, bits)
        hit = self._swapped.get(key)
        if hit is None:
            back = {(c.first, c.second): n for n, c in enumerate(self.geo.comps(b, a))}
            hit = 0
            for n, c in enumerate(self.geo.comps(a, b)):
                if not (bits >> n) & 1:
                    hit |= 1 << back[(c.second, c.first)]
            self._swapped[key] = hit
        return hit

    def permute_key(self, key: Key, perm: Sequence[int]) -> Key:
        """The state with robot i's role given to robot perm[i]."""
        k = self.k
        old = key[:k]
        inv = [0] * k
        for i, p in enumerate(perm):
            inv[p] = i
        intervals = [old[inv[p]] for p in range(k)]
        bits = []
        for p, q in self.slots:
            i, j = inv[p], inv[q]
            if i < j:
                bits.append(key[k + self.slot_index[(i, j)]])
            else:
                bits.append(self.swap_bits(old[j], old[i], key[k + self.slot_index[(j, i)]]))
        return (*intervals, *bits)

    def exchange(self, space: Space, recorder=None) -> None:
        """Add to ``space`` every other robot's moves: robot 0's walked moves with roles 0 and m swapped.

        The keys are permuted as one integer matrix and looked up by sorted codes.
        """
        k = self.k
        rows = unique_rows(space.walked_rows(), len(space.keys))
        matrix = space.key_matrix()
        coder = KeyCodes(matrix, k)
        known = SortedCodes(coder.codes(matrix))
        for m, images in exchanged_keys(matrix, k, SwapTable(self.geo)):
            try:
                mapped = known.positions(coder.codes(images))
            except KeyError:
                raise ValueError("a permuted key is not a state of the space") from None
            moved = np.stack([mapped[rows[:, 0]], rows[:, 1] + 2 * m, mapped[rows[:, 2]]], axis=1)
            space.extra.append(moved)
            if recorder is not None:
                recorder.add_permuted(k, m, mapped)
