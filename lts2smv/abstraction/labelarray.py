"""Labels of many states at once: pair facts once per distinct pair cell, gathered with numpy.

Whether robot i sees robot j, and which of their pockets meet, depends only on the pair cell
(both intervals and the pair's bits), so those facts come from a table of the cells met so far
in this process (``pairtable``), kept with the covering's facts across calls for the system
labelled last; connectivity is a table over the see bits. Covering needs more only where every
pair has meeting pockets (otherwise no choice of one pocket per robot can share a point);
``coverarray`` decides those states, each triple verdict once per distinct window situation,
with the values ``StateLabeler.labels`` gives.
"""
from __future__ import annotations

from functools import cached_property
from typing import Sequence

import numpy as np

from lts2smv.abstraction.coverarray import CoverArrays, CoverFacts
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.labels import StateLabeler, see_graph_connected
from lts2smv.abstraction.pairtable import PairTable
from lts2smv.abstraction.space import pair_slots


def _connected_table(k: int, slots: Sequence[tuple[int, int]]) -> np.ndarray:
    """connected[mask]: whether the see graph with pair p present iff bit p of mask is connected."""
    out = np.zeros(1 << len(slots), dtype=bool)
    for mask in range(len(out)):
        see = {s: bool((mask >> p) & 1) for p, s in enumerate(slots)}
        out[mask] = see_graph_connected(k, see)
    return out


class LabelFacts:
    """What labelling keeps across calls for one system's events and k (each a fact of its key)."""

    def __init__(self, ev: Events, k: int):
        self.ev, self.k = ev, k
        self.slots = pair_slots(k)
        self.labeler = StateLabeler(ev, k)
        self.pairs = PairTable(self.labeler)
        self.has_pockets = np.array(self.labeler._has_pockets, dtype=bool)

    @cached_property
    def connected(self) -> np.ndarray:
        return _connected_table(self.k, self.slots)

    @cached_property
    def cover(self) -> CoverFacts:
        return CoverFacts(self.labeler)


_HELD: list[LabelFacts] = []  # the facts of the system labelled last (held: ``is`` cannot meet a new object at its address)


def label_facts(ev: Events, k: int) -> LabelFacts:
    """This process's facts for ``ev`` and ``k``, new when the last call was for other events or k."""
    if not _HELD or _HELD[0].ev is not ev or _HELD[0].k != k:
        _HELD[:] = [LabelFacts(ev, k)]
    return _HELD[0]


def label_matrix(ev: Events, k: int, matrix: np.ndarray, witness_of) -> tuple[np.ndarray, list]:
    """Label rows (connectivity, covering, see per pair, deadlock left False) of the keys in
    ``matrix`` (one row per state), and the (row, windows) of states whose covering is unsure.

    ``witness_of(row)`` gives the row's parameters; the result equals ``StateLabeler.labels`` per row.
    """
    slots = pair_slots(k)
    n = len(matrix)
    rows = np.zeros((n, 3 + len(slots)), dtype=bool)
    if not n:
        return rows, []
    facts = label_facts(ev, k)
    all_pockets = facts.has_pockets[matrix[:, :k]].all(axis=1)
    if k == 1:
        rows[:, 0] = True
        rows[:, 1] = ~all_pockets
        return rows, []
    table = facts.pairs
    cell_of = table.cells(matrix, k, slots, witness_of)
    see = table.see[cell_of]
    mask = np.zeros(n, dtype=np.int64)
    for p in range(len(slots)):
        mask |= see[:, p].astype(np.int64) << p
    rows[:, 0] = facts.connected[mask]
    rows[:, 2:2 + len(slots)] = see
    # covering: True without pockets or when some pair's pockets never meet; else by triples
    rows[:, 1] = True
    open_rows = np.flatnonzero(all_pockets & table.nonempty[cell_of].all(axis=1))
    if k == 2:
        rows[open_rows, 1] = False
        return rows, []
    covering, unsure = CoverArrays(facts.cover, table, matrix, cell_of, witness_of).covering(open_rows)
    rows[open_rows, 1] = covering
    return rows, unsure


def open_choices(ev: Events, k: int, matrix: np.ndarray, witness_of) -> list:
    """Per row of ``matrix`` (k >= 3): None when its covering is False whatever its split triples'
    values, else the pocket choices only undecided triples leave open (``CoverArrays.open_choices``)."""
    slots = pair_slots(k)
    facts = label_facts(ev, k)
    out: list = [[] for _ in range(len(matrix))]
    if not len(matrix):
        return out
    table = facts.pairs
    cell_of = table.cells(matrix, k, slots, witness_of)
    open_rows = np.flatnonzero(facts.has_pockets[matrix[:, :k]].all(axis=1) & table.nonempty[cell_of].all(axis=1))
    for r, choices in zip(open_rows.tolist(), CoverArrays(facts.cover, table, matrix, cell_of, witness_of).open_choices(open_rows)):
        out[r] = choices
    return out
