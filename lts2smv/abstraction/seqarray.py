"""Sequence texts of many states at once: one text column per gap of F, gathered with numpy.

A state's sequence is the fixed tokens with each gap's movers after its fixed token. Per gap
the text is: nothing, one robot's movers there (a table over (robot, interval)), or the merge
of several robots' movers (``StateText``'s cached merge, the only per-state step, for the
states where two robots share the gap). A state's text is the join of its row of columns;
the result equals ``StateText.sequence_json`` state by state.
"""
from __future__ import annotations

import numpy as np

from lts2smv.abstraction.statetext import StateText


class SequenceColumns:
    """Tables of gap texts for the states of one polygon and robot names (see ``StateText``)."""

    def __init__(self, text: StateText):
        self.text = text
        ev, k = text.ev, text.k
        m, nfixed = len(ev.intervals), len(text.fixed_tokens)
        occupied = np.zeros((nfixed, m), dtype=bool)
        alone: dict[tuple[int, int], dict[int, str]] = {}
        for a in range(m):
            for r in range(k):
                for g, movers in text._gaps(r, a):
                    occupied[g, a] = True
                    alone.setdefault((g, a), {})[r] = movers
        self.active = [g for g in range(nfixed) if occupied[g].any()]
        self.occupied = occupied
        # column n holds the fixed tokens after the previous active gap up to active gap g, then g's movers
        starts = [0] + [g + 1 for g in self.active[:-1]]
        self.lead = []
        self.single = []
        for n, (lo, g) in enumerate(zip(starts, self.active)):
            lead = ("," if n else "") + text._run(lo, g + 1)
            self.lead.append(lead)
            table = np.full((k, m), None, dtype=object)
            for a in np.flatnonzero(occupied[g]).tolist():
                for r, movers in alone[(g, a)].items():
                    table[r, a] = lead + "," + movers
            self.single.append(table)
        last = self.active[-1] + 1 if self.active else 0
        self.tail = ("," + text._run(last, nfixed) if last < nfixed else "") + "]"
        self._masks: dict[int, np.ndarray] = {}

    def texts(self, matrix: np.ndarray) -> list[str]:
        """``StateText.sequence_json`` of every key row of ``matrix``."""
        text, k = self.text, self.text.k
        n = len(matrix)
        if not n:
            return []
        intervals = matrix[:, :k]
        columns = np.empty((n, len(self.active)), dtype=object)
        for c, g in enumerate(self.active):
            occ = self.occupied[g][intervals]  # (n, k)
            count = occ.sum(axis=1)
            col = np.full(n, self.lead[c], dtype=object)
            one = np.flatnonzero(count == 1)
            if len(one):
                r = occ[one].argmax(axis=1)
                col[one] = self.single[c][r, intervals[one, r]]
            many = np.flatnonzero(count > 1)
            if len(many):
                col[many] = self._contested(matrix[many], occ[many], c, g)
            columns[:, c] = col
        tail = self.tail
        return ["[" + "".join(row) + tail for row in columns.tolist()]

    def _mask_table(self, g: int) -> np.ndarray:
        """mask[a, b]: the bits of the pair (robot in a, robot in b) that compare movers in gap g."""
        hit = self._masks.get(g)
        if hit is None:
            m = len(self.text.ev.intervals)
            hit = np.zeros((m, m), dtype=np.int64)
            for a, b in self.text.ev.comparisons:
                hit[a, b] = self.text._mask(a, b, g)
            self._masks[g] = hit
        return hit

    def _contested(self, rows: np.ndarray, occ: np.ndarray, c: int, g: int) -> np.ndarray:
        """Column texts of states where several robots share gap g: one merge per distinct
        (robots there, their intervals, the bits that order them)."""
        text, k = self.text, self.text.k
        m = len(text.ev.intervals)
        mask = self._mask_table(g)
        parts = [np.where(occ[:, r], rows[:, r], m) for r in range(k)]
        for i, j in text.slot_index:
            both = occ[:, i] & occ[:, j]
            bits = rows[:, k + text.slot_index[(i, j)]] & mask[rows[:, i], rows[:, j]]
            parts.append(np.where(both, bits, 0))
        codes = np.stack(parts, axis=1)
        _, first, inv = np.unique(codes, axis=0, return_index=True, return_inverse=True)
        lead = self.lead[c] + ","
        made = np.empty(len(first), dtype=object)
        for u, row in enumerate(first.tolist()):
            robots = [r for r in range(k) if occ[row, r]]
            made[u] = lead + text.merged_text(rows[row].tolist(), g, robots)
        return made[inv.reshape(-1)]
