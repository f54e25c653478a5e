"""Refined state ids over the plain states' arrays: only split states and the states the refined
walks met are Python records, every other plain state is a refined state by its rank.

The single-process build numbers refined states in creation order: the recorder's (the walks,
then the role exchange), then every unsplit plain state not met yet, in plain id order, then the
initial state if it is a split state's value vector met by no walk. So an unsplit plain state
without a record has refined id ``created + its rank among those``, one int per plain state, and
a refined state's rows are its plain state's rows to unsplit states (plain rows between split
states are replaced by the recorder's) plus the recorder's own rows from it.
"""
from __future__ import annotations

import numpy as np

from lts2smv.abstraction.space import spans
from lts2smv.sorting import unique_sorted


class RefinedIds:
    """Refined ids of a plain space ``plain`` (``n``, ``gather``) and a recorder after the exchange;
    its refined rows are ``found`` (rows of refined ids) if given, else the recorder's."""

    def __init__(self, plain, rec, split: np.ndarray, start_plain: int, config0, found: np.ndarray | None = None):
        self.plain, self.rec, self.split = plain, rec, split
        created = len(rec.keys)
        xs = np.fromiter((x for x, _ in rec.keys), np.int64, created)
        empty = np.fromiter((not v for _, v in rec.keys), bool, created)
        plain_id = np.full(plain.n, -1, np.int64)
        plain_id[xs[empty]] = np.flatnonzero(empty)
        rest = np.flatnonzero((plain_id < 0) & ~split)
        plain_id[rest] = created + np.arange(len(rest))
        self.created = created
        n = created + len(rest)
        key0 = (start_plain, rec.values(start_plain, tuple(config0)))
        start = rec.ids.get(key0) if split[start_plain] else int(plain_id[start_plain])
        self.late = start is None  # the initial state is a split value vector no walk met: the last id
        if self.late:
            start, n = n, n + 1
        self.start, self.key0, self.config0 = int(start), key0, tuple(config0)
        self.n = n
        self.plain_id = plain_id
        self.plain_of = np.empty(n, np.int64)
        self.plain_of[:created] = xs
        self.plain_of[created:created + len(rest)] = rest
        if self.late:
            self.plain_of[-1] = start_plain
        self.acts = 2 * rec.k  # the move actions; the idle one is added by the renumbering
        if found is None:
            found = np.array(list(rec.found), np.int64).reshape(-1, 3)
        code = unique_sorted((found[:, 0] * self.acts + found[:, 1]) * n + found[:, 2])
        self.found_src = code // (self.acts * n)
        self.found_rest = code % (self.acts * n)

    def values_of(self, rid: int) -> tuple[bool, ...]:
        """The refined state's values of its plain state's split triples (() when unsplit)."""
        if rid < self.created:
            return self.rec.keys[rid][1]
        return self.key0[1] if self.late and rid == self.n - 1 else ()

    def config_of(self, rid: int):
        """The refined state's configuration, or None for an unsplit state no walk met (its plain witness)."""
        if rid == self.start:
            return self.config0  # the LTS's initial configuration is the system's
        return self.rec.configs[rid] if rid < self.created else None

    def gather(self, rids: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(index into ``rids``, action, destination) of the refined rows of ``rids``, sorted, no repeats."""
        n, acts = self.n, self.acts
        xs = self.plain_of[rids]
        mine = np.flatnonzero(~self.split[xs])
        which, act, dst = self.plain.gather(xs[mine])
        keep = ~self.split[dst]
        which, act, dst = mine[which[keep]], act[keep], self.plain_id[dst[keep]]
        lo = np.searchsorted(self.found_src, rids)
        hi = np.searchsorted(self.found_src, rids, side="right")
        sizes = hi - lo
        at = spans(lo, sizes)
        code = np.concatenate(((which * acts + act) * n + dst,
                               np.repeat(np.arange(len(rids)), sizes) * (acts * n) + self.found_rest[at]))
        code = unique_sorted(code)
        return code // (acts * n), (code // n) % acts, code % n
