"""The optimal scheduler of a reachability query and the most likely path it produces.

Storm computes the query with scheduler extraction; its memoryless deterministic scheduler
picks one action (choice row) per product state. From the initial state the path follows the
chosen action's most likely successor (ties: the lowest state number) until the query's target
holds or a state repeats (a deadlock's idle loop is a repeat). Probabilities along the path are exact fractions.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Callable

import numpy as np

from lts2smv.errors import CheckerError, PropertyError
from lts2smv.lts import LTS
from lts2smv.properties import evaluate
from lts2smv.algorithms.mdp import Rows
from lts2smv.algorithms.product import IDLE, Product
from lts2smv.algorithms.queries import Query


@dataclass(frozen=True, slots=True)
class Step:
    """One state of the path, and (except the last) the scheduler's action and the successor taken."""

    state: int
    action: str | None  # the chosen action's label (``r1_cw``, ``r1``, ``ctrl``, ``sched``, ``idle``)
    moves: tuple[str, ...]  # what the taken successor's entries do: ``r1 cw``, ``r2 stay``, ``idle``
    prob: Fraction | None  # probability of the successor under the chosen action


@dataclass(frozen=True, slots=True)
class LikelyPath:
    query: str
    value: float
    steps: tuple[Step, ...]
    end: str  # "target" or "repeat"


def target_of(q: Query, lts: LTS) -> np.ndarray:
    """The states the query's path formula is reaching for (its F or U goal)."""
    op, bound = q.path[0], q.path[1]
    if op not in ("F", "U") or bound is not None:
        raise PropertyError(f"--query {q.text!r}: a scheduler path is drawn for unbounded reachability "
                            f"(P…=? [F φ], [φ U ψ] or R{{\"moves\"}}min=? [F φ]); bounded, G and X queries have no memoryless scheduler to follow")
    return evaluate(q.path[-1], lts)


def _move_text(code: int, names) -> str:
    if code == IDLE:
        return "idle"
    r, m = divmod(code, 3)
    return f"{names[r]} {('cw', 'ccw', 'stay')[m]}"


def follow(r: Rows, choice: Callable[[int], int], target: np.ndarray,
           initial: int = 0) -> tuple[list[tuple[int, int | None, int | None]], str]:
    """[(state, chosen row, entry index into r.cols)] from ``initial``, and why it ended.

    ``choice(s)`` is the scheduler's local choice in ``s`` (0 for a DTMC).
    """
    group = np.searchsorted(r.src, np.arange(len(target) + 1))
    seen: set[int] = set()
    out: list[tuple[int, int | None, int | None]] = []
    s = initial
    while True:
        if target[s]:
            out.append((s, None, None))
            return out, "target"
        if s in seen:
            out.append((s, None, None))
            return out, "repeat"
        seen.add(s)
        row = int(group[s]) + int(choice(s))
        if not group[s] <= row < group[s + 1]:
            raise CheckerError(f"Storm's scheduler picks choice {row - int(group[s])} in state {s}, which has {int(group[s + 1] - group[s])}")
        lo, hi = int(r.starts[row]), int(r.starts[row + 1])
        j = lo + int(np.argmax(r.nums[lo:hi]))  # first maximum: entries are sorted by destination
        out.append((s, row, j))
        s = int(r.cols[j])


def likely_path(product: Product, lts: LTS, q: Query) -> LikelyPath:
    """Check ``q`` on Storm with scheduler extraction and follow the most likely path under it."""
    from lts2smv.algorithms.mdp import rows
    from lts2smv.algorithms.queries import scheduler_run

    if not q.asks:
        raise PropertyError(f"--query {q.text!r}: a scheduler path needs a value query (=?), e.g. Pmax=? [F covering]")
    target = target_of(q, lts)
    r = rows(product)
    value, choice = scheduler_run(product, q, lts)
    raw, end = follow(r, choice, target, 0)
    steps = []
    for s, row, j in raw:
        if row is None:
            steps.append(Step(s, None, (), None))
            continue
        a, d = row, int(r.cols[j])
        lo, hi = np.searchsorted(product.ent_act, [a, a + 1])
        sel = lo + np.flatnonzero(product.ent_dst[lo:hi] == d)
        moves = tuple(dict.fromkeys(_move_text(int(c), product.names) for c in product.ent_move[sel].tolist()))
        steps.append(Step(s, product.action_names[int(r.name[row])], moves, Fraction(int(r.nums[j]), r.denominator)))
    return LikelyPath(q.text, value, tuple(steps), end)
