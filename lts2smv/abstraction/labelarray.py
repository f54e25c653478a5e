"""Labels of many states at once: pair facts once per distinct pair cell, gathered with numpy.

Whether robot i sees robot j, and which of their pockets meet, depends only on the pair cell
(both intervals and the pair's bits; ``StateLabeler`` caches it by that too), so those facts
are computed once per distinct cell and gathered; connectivity is a table over the see bits.
Covering needs more only where every pair has meeting pockets (otherwise no choice of one
pocket per robot can share a point); ``coverarray`` decides those states, each triple verdict
once per distinct window situation, with the values ``StateLabeler.labels`` gives.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.coverarray import CoverArrays, order_code
from lts2smv.abstraction.labels import StateLabeler, see_graph_connected
from lts2smv.abstraction.space import pair_slots


def _connected_table(k: int, slots: Sequence[tuple[int, int]]) -> np.ndarray:
    """connected[mask]: whether the see graph with pair p present iff bit p of mask is connected."""
    out = np.zeros(1 << len(slots), dtype=bool)
    for mask in range(len(out)):
        see = {s: bool((mask >> p) & 1) for p, s in enumerate(slots)}
        out[mask] = see_graph_connected(k, see)
    return out


class PairCells:
    """Per pair slot: the distinct cells of the given keys, their see and meet facts, each row's
    cell, and per cell the ``order_code`` of each meeting pocket pair's arcs (-1 elsewhere)."""

    def __init__(self, labeler: StateLabeler, matrix: np.ndarray, witness_of, k: int):
        slots = pair_slots(k)
        m = int(matrix[:, :k].max()) + 1 if len(matrix) else 1
        most = max(len(p) for p in labeler.ev.pockets)
        self.see = np.zeros((len(matrix), len(slots)), dtype=bool)
        self.meets: list[list[frozenset]] = []
        self.codes: list[np.ndarray] = []
        self.cell_of = np.zeros((len(matrix), len(slots)), dtype=np.int64)
        self.nonempty = np.ones(len(matrix), dtype=bool)
        for p, (i, j) in enumerate(slots):
            code = (matrix[:, i] * m + matrix[:, j]) * (1 << 32) + matrix[:, k + p]
            _, first, inv = np.unique(code, return_index=True, return_inverse=True)
            see_u = np.zeros(len(first), dtype=bool)
            meet_u = []
            codes = np.full((len(first), most, most), -1, dtype=np.int8)
            for c, row in enumerate(first.tolist()):
                w = witness_of(row)
                a, b = int(matrix[row, i]), int(matrix[row, j])
                see_c, meet_c = labeler._pair(a, b, int(matrix[row, k + p]), w[i], w[j])
                see_u[c] = see_c
                meet_u.append(meet_c)
                arcs_a, arcs_b = labeler._arcs(a, w[i]), labeler._arcs(b, w[j])
                for x, y in meet_c:
                    codes[c, x, y] = order_code(arcs_a[x], arcs_b[y])
            self.codes.append(codes)
            inv = inv.reshape(-1)
            self.see[:, p] = see_u[inv]
            self.nonempty &= np.array([bool(x) for x in meet_u], dtype=bool)[inv]
            self.cell_of[:, p] = inv
            self.meets.append(meet_u)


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
    labeler = StateLabeler(ev, k)
    has_pockets = np.array(labeler._has_pockets, dtype=bool)
    all_pockets = has_pockets[matrix[:, :k]].all(axis=1)
    if k == 1:
        rows[:, 0] = True
        rows[:, 1] = ~all_pockets
        return rows, []
    cells = PairCells(labeler, matrix, witness_of, k)
    mask = np.zeros(n, dtype=np.int64)
    for p in range(len(slots)):
        mask |= cells.see[:, p].astype(np.int64) << p
    rows[:, 0] = _connected_table(k, slots)[mask]
    rows[:, 2:2 + len(slots)] = cells.see
    # covering: True without pockets or when some pair's pockets never meet; else by triples
    rows[:, 1] = True
    open_rows = np.flatnonzero(all_pockets & cells.nonempty)
    if k == 2:
        rows[open_rows, 1] = False
        return rows, []
    covering, unsure = CoverArrays(labeler, matrix, cells, witness_of).covering(open_rows)
    rows[open_rows, 1] = covering
    return rows, unsure
