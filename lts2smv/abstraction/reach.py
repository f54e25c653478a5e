"""The reachable part of a transition table under a fixed set of actions, on integer arrays.

Breadth-first search one layer at a time: a layer's successors, taken in the order of its
states and their sorted rows, first occurrences kept, are exactly what a queue would append,
so the state numbering equals the one-state-at-a-time search.
"""
from __future__ import annotations

import numpy as np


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
        total = int(sizes.sum())
        if not total:
            break
        firsts = np.repeat(lo - np.concatenate(([0], np.cumsum(sizes)[:-1])), sizes)
        dst = rows[firsts + np.arange(total), 2]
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
