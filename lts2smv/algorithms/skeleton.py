"""The product as an LTS: every step of positive probability is a transition, modes are labels.

This is what NuSMV (and the qualitative Storm backend, the Aldebaran and dot exports) see: the
same states as the product MDP, with the propositions of the free state plus ``deadlock``,
``enabled_<robot>`` and ``<robot>_mode_<m>`` (``mode_<m>`` for a central controller).
"""
from __future__ import annotations

import numpy as np

from lts2smv.lts import LTS
from lts2smv.algorithms.product import IDLE, Product


class _Lazy:
    """A sequence whose items are read from a free-LTS sequence through the product's free states."""

    def __init__(self, base, free_state: np.ndarray):
        self._base, self._free = base, free_state

    def __len__(self) -> int:
        return len(self._free)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._base[int(self._free[j])] for j in range(*i.indices(len(self)))]
        return self._base[int(self._free[i])]

    def __iter__(self):
        return (self[i] for i in range(len(self)))


def mode_propositions(product: Product) -> list[tuple[str, int, int]]:
    """(name, component, mode index) of every mode proposition, in component and mode order."""
    out = []
    for ci, comp in enumerate(product.components):
        prefix = f"{product.names[comp.robot]}_mode_" if comp.robot is not None else "mode_"
        out += [(prefix + m, ci, mi) for mi, m in enumerate(comp.controller.modes)]
    return out


def enabled(product: Product) -> np.ndarray:
    """(n, k) boolean: robot r has a step (cw, ccw or stay) in the state."""
    n, k = product.num_states, len(product.names)
    out = np.zeros((n, k), dtype=bool)
    mv = product.ent_move
    ok = mv != IDLE
    out[product.act_src[product.ent_act[ok]], mv[ok] // 3] = True
    return out


def propositions(product: Product) -> tuple[str, ...]:
    free_props = tuple(p for p in product.free.propositions if p != "deadlock")
    return (*free_props, "deadlock", *(f"enabled_{r}" for r in product.names), *(m[0] for m in mode_propositions(product)))


def action_names(product: Product) -> tuple[str, ...]:
    """Skeleton actions: ``r_cw``, ``r_ccw``, ``r_stay`` per robot (those that occur), then ``idle``."""
    used = set((np.flatnonzero(np.bincount(product.ent_move + 1)) - 1).tolist())  # codes >= IDLE = -1
    out = [f"{r}_{m}" for i, r in enumerate(product.names) for j, m in enumerate(("cw", "ccw", "stay")) if i * 3 + j in used]
    return tuple(out + (["idle"] if IDLE in used else []))


def sorted_rows(src: np.ndarray, act: np.ndarray, dst: np.ndarray, n: int, n_actions: int) -> np.ndarray:
    """(src, action, dst) rows sorted without repeats through one int64 key (the LTS then skips its sort)."""
    if n * n * max(n_actions, 1) >= 2**62:
        return np.stack([src, act, dst], axis=1)  # the LTS sorts them
    key = np.sort((src * n_actions + act) * n + dst)
    if len(key):
        key = key[np.concatenate(([True], key[1:] != key[:-1]))]
    out = np.empty((len(key), 3), dtype=np.int64)
    out[:, 0], rest = np.divmod(key, n_actions * n)
    out[:, 1], out[:, 2] = np.divmod(rest, n)
    return out


def product_lts(product: Product) -> LTS:
    """The skeleton LTS of the product (same state numbering)."""
    free = product.free
    fs = product.free_state
    acts = action_names(product)
    index = {a: i for i, a in enumerate(acts)}
    code_to_action = np.full(3 * len(product.names) + 1, -1, dtype=np.int64)
    for i, r in enumerate(product.names):
        for j, m in enumerate(("cw", "ccw", "stay")):
            code_to_action[i * 3 + j] = index.get(f"{r}_{m}", -1)
    code_to_action[-1] = index.get("idle", -1)  # IDLE == -1 indexes the last slot
    trans = sorted_rows(product.act_src[product.ent_act], code_to_action[product.ent_move], product.ent_dst,
                        product.num_states, len(acts))
    free_labels = free.labels[fs][:, [i for i, p in enumerate(free.propositions) if p != "deadlock"]]
    modes = np.stack([product.modes[:, ci] == mi for _, ci, mi in mode_propositions(product)], axis=1)
    labels = np.concatenate([free_labels, product.deadlocks[:, None], enabled(product), modes], axis=1)
    return LTS(
        polygon=free.polygon,
        robots=free.robots,
        names=free.names,
        policy=f"algorithm:{product.algorithm.name}",
        actions=acts,
        propositions=propositions(product),
        sequences=_Lazy(free.sequences, fs),
        labels=labels,
        robot_edges=free.robot_edges[fs],
        robot_intervals=free.robot_intervals[fs],
        witnesses=_Lazy(free.witnesses, fs),
        initial=0,
        transitions=trans,
    )
