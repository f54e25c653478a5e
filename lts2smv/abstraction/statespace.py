"""Every state and every transition of the free system, exactly, for up to MAX_ROBOTS robots.

A state is identified by each robot's interval of I and, for each pair of robots, the order
of the movers that can meet (one bit per comparison). Robot m's moves are read off walks:
the other robots are fixed at one sample point of every cell of the arrangement that decides
where m's events lie (their pair curves, the curves where two of m's events coincide, the
points where one of m's events reaches an end of m's interval), and m is moved once round
the boundary; consecutive arcs of the walk are transitions. Every cell is sampled, so no exit
is missed: the first change is whatever cut lies next on the walk, for every configuration.

The jobs live in their own modules (space, arrangement, cells, walk, symmetry); Walker ties
them together.
"""
from __future__ import annotations

from typing import Callable, Sequence

from lts2smv.abstraction import cells
from lts2smv.abstraction.arrangement import Geometry, coincidences, preimages, samples_between, sorted_unique
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.space import Key, Space, pair_slots, unique_rows
from lts2smv.abstraction.symmetry import Roles
from lts2smv.abstraction.walk import RobotWalk

__all__ = ["Geometry", "Key", "Space", "Walker", "coincidences", "pair_slots", "preimages", "samples_between",
           "sorted_unique", "unique_rows"]


class Walker(RobotWalk):
    """Enumerates states and transitions of k <= MAX_ROBOTS robots on one polygon."""

    def __init__(self, events: Events, k: int, geometry: Geometry | None = None):
        super().__init__(events, k, geometry)
        self.roles = Roles(self.geo, k, self.slots, self.slot_index)

    # -- samples of the other robots (on the current geometry view) ------------------------------
    def samples_1d(self, b: int):
        return cells.samples_1d(self.geo, b)

    def box_samples_2d(self, b: int, c: int):
        return cells.box_samples_2d(self.geo, b, c)

    def box_samples_3d(self, b1: int, b2: int, b3: int):
        return cells.box_samples_3d(self.geo, b1, b2, b3)

    def samples_of_others(self, b: int, within=None):
        return cells.samples_of_others(self.geo, self.k, b, within)

    def permute_key(self, key: Key, perm: Sequence[int]) -> Key:
        return self.roles.permute_key(key, perm)

    def run(self, movers: Sequence[int] | None = None, progress: Callable[[int], None] | None = None,
            only: Sequence[int] | None = None) -> Space:
        """Walk the robots in ``movers`` from every cell of the others.

        By default robot 0 walks and the other robots' moves are its moves with the robots'
        roles exchanged (all robots are alike), which the tests check against direct walks.
        ``only`` restricts the walks to the intervals b of the first other robot listed (one
        shard of a sharded build) and leaves the role exchange to the merge.
        """
        k = self.k
        for m in ([0] if movers is None else movers):
            others = [o for o in range(k) if o != m]
            if k == 1:
                self.walk(m, {})
                continue
            for b in (range(self.geo.m) if only is None else only):
                for sample in self.samples_of_others(b):
                    self.walk(m, dict(zip(others, sample)))
                if progress:
                    progress(1)
        if movers is None and only is None and k > 1:
            self.roles.exchange(self.space, self.recorder)
        return self.space
