"""The reachable part of a transition table under a fixed set of actions, on integer arrays.

Breadth-first search one layer at a time: a layer's successors, taken in the order of its
states and their sorted rows, first occurrences kept, are exactly what a queue would append,
so the state numbering equals the one-state-at-a-time search.
"""
from __future__ import annotations

import numpy as np

from lts2smv.abstraction.space import spans


def reachable(start: int, rows: np.ndarray, count: int, ok: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(BFS order of old ids, transitions in new ids, which new states have no allowed row).

    ``rows`` are sorted (src, action, dst) over ``count`` states; ``ok[action]`` says which
    actions are taken.
    """
    if not ok.all():
        rows = rows[ok[rows[:, 1]]]
    offsets = np.searchsorted(rows[:, 0], np.arange(count + 1))
    seen = np.zeros(count, dtype=bool)
    seen[start] = True
    frontier = np.array([start], dtype=np.int64)
    layers = [frontier]
    while len(frontier):
        lo, hi = offsets[frontier], offsets[frontier + 1]
        sizes = hi - lo
        if not sizes.sum():
            break
        dst = rows[spans(lo, sizes), 2]
        dst = dst[~seen[dst]]
        _, first = np.unique(dst, return_index=True)
        frontier = dst[np.sort(first)]
        seen[frontier] = True
        layers.append(frontier)
    order = np.concatenate(layers)
    new_id = np.full(count, -1, dtype=np.int64)
    new_id[order] = np.arange(len(order))
    mine = rows if len(order) == count else rows[new_id[rows[:, 0]] >= 0]  # no copy when all are reached
    trans = np.empty((len(mine), 3), np.int64)
    trans[:, 0] = new_id[mine[:, 0]]
    trans[:, 1] = mine[:, 1]
    trans[:, 2] = new_id[mine[:, 2]]
    dead = offsets[order + 1] == offsets[order]
    return order, trans, dead


def sort_rows_in_place(rows: np.ndarray) -> np.ndarray:
    """``rows`` (src, action, dst) sorted without repeats, as ``LTS.sorted_rows`` gives, in the
    memory of ``rows`` (overwritten): one int64 code per row sorted in place, no argsort and no
    second copy of the rows. Rows whose code could overflow are returned as they are (the LTS sorts them)."""
    if not len(rows) or rows.min() < 0:
        return rows
    acts, dsts = int(rows[:, 1].max()) + 1, int(rows[:, 2].max()) + 1
    if (int(rows[:, 0].max()) + 1) * acts * dsts >= 1 << 62:
        return rows
    code = rows[:, 0] * (acts * dsts)
    code += rows[:, 1] * dsts
    code += rows[:, 2]
    code.sort()
    if len(code) > 1 and not np.all(code[1:] != code[:-1]):
        code = code[np.concatenate(([True], code[1:] != code[:-1]))]
    out = rows[:len(code)]
    out[:, 2] = code % dsts
    code //= dsts
    out[:, 1] = code % acts
    code //= acts
    out[:, 0] = code
    return out
