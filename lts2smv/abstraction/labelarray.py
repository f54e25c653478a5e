"""Labels of many states at once: pair facts once per distinct pair cell, gathered with numpy.

Whether robot i sees robot j, and which of their pockets meet, depends only on the pair cell
(both intervals and the pair's bits; ``StateLabeler`` caches it by that too), so those facts
are computed once per distinct cell and gathered; connectivity is a table over the see bits.
Covering needs the state's own geometry only where every pair has meeting pockets (otherwise
no choice of one pocket per robot can share a point), so only those states are labelled one
at a time, exactly as ``StateLabeler.labels`` does (in two forked workers when there are many).
"""
from __future__ import annotations

import os
from typing import Sequence

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.abstraction.labels import StateLabeler, see_graph_connected, three_choices
from lts2smv.abstraction.space import pair_slots
from lts2smv.workers import run_chunks


def _connected_table(k: int, slots: Sequence[tuple[int, int]]) -> np.ndarray:
    """connected[mask]: whether the see graph with pair p present iff bit p of mask is connected."""
    out = np.zeros(1 << len(slots), dtype=bool)
    for mask in range(len(out)):
        see = {s: bool((mask >> p) & 1) for p, s in enumerate(slots)}
        out[mask] = see_graph_connected(k, see)
    return out


class PairCells:
    """Per pair slot: the distinct cells of the given keys, their see and meet facts, each row's cell."""

    def __init__(self, labeler: StateLabeler, matrix: np.ndarray, witness_of, k: int):
        slots = pair_slots(k)
        m = int(matrix[:, :k].max()) + 1 if len(matrix) else 1
        self.see = np.zeros((len(matrix), len(slots)), dtype=bool)
        self.meets: list[list[frozenset]] = []
        self.cell_of = np.zeros((len(matrix), len(slots)), dtype=np.int64)
        self.nonempty = np.ones(len(matrix), dtype=bool)
        for p, (i, j) in enumerate(slots):
            code = (matrix[:, i] * m + matrix[:, j]) * (1 << 32) + matrix[:, k + p]
            _, first, inv = np.unique(code, return_index=True, return_inverse=True)
            see_u = np.zeros(len(first), dtype=bool)
            meet_u = []
            for c, row in enumerate(first.tolist()):
                w = witness_of(row)
                see_c, meet_c = labeler._pair(int(matrix[row, i]), int(matrix[row, j]), int(matrix[row, k + p]), w[i], w[j])
                see_u[c] = see_c
                meet_u.append(meet_c)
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
    # covering: True without pockets or when some pair's pockets never meet; else per state
    rows[:, 1] = True
    open_rows = np.flatnonzero(all_pockets & cells.nonempty)
    unsure = []
    if k == 2:
        rows[open_rows, 1] = False
        return rows, []
    chunks = _chunks(len(open_rows))
    context = (ev, k, matrix, open_rows, cells.meets, cells.cell_of, witness_of, _meet_sets(cells.meets))
    results = run_chunks(_covering_rows, chunks, context, min(2, os.cpu_count() or 1) if len(chunks) > 1 else 1)
    for (lo, hi), (covering, why) in zip(chunks, results):
        rows[open_rows[lo:hi], 1] = covering
        unsure.extend(why)
    return rows, unsure


def _chunks(n: int, size: int = 100_000, least: int = 200_000) -> list[tuple[int, int]]:
    """Ranges of the states labelled one at a time: one piece when few, else pieces for two workers."""
    if n < least:
        return [(0, n)]
    return [(lo, min(n, lo + size)) for lo in range(0, n, size)]


def _meet_sets(meets_of: list[list[frozenset]]) -> tuple[list[np.ndarray], list[list[frozenset]]]:
    """Per pair slot: each cell's number among the distinct meet sets, and those sets."""
    ids, sets = [], []
    for meets in meets_of:
        number: dict[frozenset, int] = {}
        ids.append(np.array([number.setdefault(m, len(number)) for m in meets], dtype=np.int64))
        sets.append(list(number))
    return ids, sets


def _covering_rows(context: tuple, task: tuple[int, int]) -> tuple[np.ndarray, list]:
    """Covering of open_rows[lo:hi] state by state (in a worker that shares the context).

    With three robots the meeting pocket triples depend only on the three pairs' meet sets, so
    they are listed once per distinct combination of those sets.
    """
    ev, k, matrix, open_rows, meets_of, cell_of, witness_of, (set_ids, sets) = context
    lo, hi = task
    labeler = StateLabeler(ev, k)
    slots = pair_slots(k)
    out = np.zeros(hi - lo, dtype=bool)
    unsure = []
    rows = open_rows[lo:hi]
    if k == 3:
        combos = [set_ids[p][cell_of[rows, p]] for p in range(3)]
        cache: dict = {}
        for n, (r, c01, c02, c12) in enumerate(zip(rows.tolist(), *(c.tolist() for c in combos))):
            choices = cache.get((c01, c02, c12))
            if choices is None:
                choices = cache[(c01, c02, c12)] = three_choices(sets[0][c01], sets[1][c02], sets[2][c12])
            covering, why = labeler._covering(matrix[r, :k].tolist(), witness_of(r), None, choices)
            out[n] = covering
            if why:
                unsure.append((r, why[0]))
        return out, unsure
    for n, r in enumerate(rows.tolist()):
        meets = {s: meets_of[p][cell_of[r, p]] for p, s in enumerate(slots)}
        covering, why = labeler._covering([int(a) for a in matrix[r, :k]], witness_of(r), meets)
        out[n] = covering
        if why:
            unsure.append((r, why[0]))
    return out, unsure
