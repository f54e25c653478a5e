"""Refined ids by rank (``refined_ids``): a hand case of the single-process creation order and rows."""
from __future__ import annotations

import numpy as np

from lts2smv.abstraction.refined_ids import RefinedIds


class _Plain:
    """Five plain states; state 2 is split. Rows (src, act, dst), sorted."""

    n = 5
    rows = np.array([[0, 0, 1], [0, 1, 2], [1, 0, 3], [2, 0, 4], [3, 1, 0], [4, 0, 3]], np.int64)

    def gather(self, states):
        which, act, dst = [], [], []
        for i, s in enumerate(states.tolist()):
            for r in self.rows[self.rows[:, 0] == s]:
                which.append(i), act.append(int(r[1])), dst.append(int(r[2]))
        return np.array(which, np.int64), np.array(act, np.int64), np.array(dst, np.int64)


class _Rec:
    """What the walks made: (2, (True,)) and (2, (False,)) of split state 2, and unsplit 4 met next to them."""

    k = 1
    keys = [(2, (True,)), (4, ()), (2, (False,))]
    ids = {key: i for i, key in enumerate(keys)}
    configs = ["c0", "c1", "c2"]
    found = {(0, 0, 1): None, (1, 1, 2): None, (2, 1, 1): None}

    def values(self, x, config):
        return (config == ("inside",),) if x == 2 else ()


def test_unsplit_states_follow_the_records_in_plain_order():
    ids = RefinedIds(_Plain(), _Rec(), np.array([False, False, True, False, False]), 0, ("start",))
    # records 0, 1, 2; then the unsplit plain states not met (0, 1, 3) get 3, 4, 5 in plain order
    assert ids.plain_id.tolist() == [3, 4, -1, 5, 1]
    assert ids.plain_of.tolist() == [2, 4, 2, 0, 1, 3] and ids.n == 6 and not ids.late
    assert ids.start == 3 and ids.config_of(3) == ("start",) and ids.config_of(4) is None and ids.config_of(1) == "c1"
    which, act, dst = ids.gather(np.array([3, 1, 0]))
    # plain state 0's rows to unsplit states only (0 -> 1 is refined 4; 0 -> 2 is split: dropped);
    # refined 1 is plain 4: its plain row to 3 (refined 5) and its own row 1 -1-> 2; refined 0's own row
    assert list(zip(which.tolist(), act.tolist(), dst.tolist())) == [(0, 0, 4), (1, 0, 5), (1, 1, 2), (2, 0, 1)]


class _RecOneSide(_Rec):
    keys = [(2, (True,)), (4, ())]
    ids = {key: i for i, key in enumerate(keys)}
    configs = ["c0", "c1"]
    found = {(0, 0, 1): None}


def test_an_initial_split_state_no_walk_met_comes_last():
    split = np.array([False, False, True, False, False])
    ids = RefinedIds(_Plain(), _RecOneSide(), split, 2, ("outside",))
    # records 0, 1; unsplit plain 0, 1, 3 are 2, 3, 4; the start (2, (False,)) was met by no walk: 5
    assert ids.late and ids.start == ids.n - 1 == 5 and ids.plain_of.tolist() == [2, 4, 0, 1, 3, 2]
    assert ids.values_of(5) == (False,) and ids.values_of(4) == () and ids.values_of(0) == (True,)
    assert ids.config_of(5) == ("outside",)
    which, act, dst = ids.gather(np.array([5]))
    assert len(which) == 0  # a split state's rows are the recorder's only, and it has none
    ids = RefinedIds(_Plain(), _RecOneSide(), split, 2, ("inside",))
    assert not ids.late and ids.start == 0 and ids.config_of(0) == ("inside",) and ids.n == 5
