"""NuSMV, flat encoding: one state word, TRANS per state, DEFINEs per proposition."""
from __future__ import annotations

import math
from typing import Iterator, Sequence

import numpy as np

from lts2smv.lts import LTS
from lts2smv.exporting.formulas import to_nusmv
from lts2smv.properties import Property, display
from lts2smv.exporting.common import Names, comment, require_total, state_slices, wrap_terms, names_for, runs
from lts2smv.sorting import unique_sorted


def _word(width: int, value: int) -> str:
    return f"0ud{width}_{value}"


def _nusmv_set(mask: np.ndarray, width: int, n: int) -> list[str]:
    """Lines of a disjunction over ``state`` that is true exactly on ``mask``."""
    rs = runs(mask)
    if not rs:
        return ["FALSE"]
    if rs == [(0, n - 1)]:
        return ["TRUE"]
    terms = [
        f"state = {_word(width, a)}" if a == b else f"(state >= {_word(width, a)} & state <= {_word(width, b)})"
        for a, b in rs
    ]
    return wrap_terms(terms, " | ")


def balanced_parens(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Opening and closing parenthesis counts per term of a balanced binary ``|``-tree of n terms.

    NuSMV builds the BDD of ``a | b | c …`` (or of a ``case``) one term at a time onto an ever
    larger BDD; a balanced tree joins BDDs of similar size, 3x faster at 10^5 states.
    """
    opens, closes = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    stack = [(0, n)] if n > 1 else []
    while stack:
        a, b = stack.pop()
        opens[a] += 1
        closes[b - 1] += 1
        m = (a + b) // 2
        stack += [(lo, hi) for lo, hi in ((a, m), (m, b)) if hi - lo > 1]
    return opens, closes


def _nusmv_rows(lts: LTS, names: Names, width: int) -> Iterator[str]:
    """One line per state, ``(state = s & (move = a & next(state) = d | …))``, as a balanced tree."""
    starts = state_slices(lts)
    trans = lts.transitions
    opens, closes = balanced_parens(lts.num_states)
    for s in range(lts.num_states):
        rows = trans[starts[s]:starts[s + 1]].tolist()
        moves = " | ".join(f"move = {names.actions[a]} & next(state) = {_word(width, d)}" for _, a, d in rows)
        yield f"{'| ' if s else ''}{'(' * int(opens[s])}state = {_word(width, s)} & ({moves}){')' * int(closes[s])}"


def _nusmv_observable(values: np.ndarray, width: int, n: int) -> list[tuple[list[str], int]]:
    """``case`` branches (condition lines, value) of an integer observable, by value."""
    return [(_nusmv_set(values == v, width, n), int(v)) for v in unique_sorted(values).tolist()]


def nusmv_specs(properties: Sequence[Property], names: Names, translate: bool = True) -> list[dict]:
    """One entry per property: section, NuSMV name p<i>, formula, the original text as a comment."""
    out = []
    for i, prop in enumerate(properties):
        section, formula = to_nusmv(prop, names.ids, translate)
        out.append({"section": section, "name": f"p{i}", "formula": formula,
                    "comment": comment(f"{prop.kind}: {display(prop.formula)}")})
    return out


def fair_moves(lts: LTS, names: Names) -> list[dict]:
    """Per robot: its moves (cw, ccw, and stay in an algorithm product) and, when the LTS has an
    ``enabled_<robot>`` proposition, its define, so that JUSTICE is weak fairness."""
    out = []
    for r, robot in enumerate(lts.names):
        mine = (f"{robot}_cw", f"{robot}_ccw", f"{robot}_stay")
        acts = [names.actions[i] for i, a in enumerate(lts.actions) if a in mine]
        enabled = f"enabled_{robot}"
        unless = names.props[lts.propositions.index(enabled)] if enabled in lts.propositions else None
        out.append({"index": r + 1, "robot": comment(robot), "moves": acts or ["FALSE"], "unless": unless,
                    "when": " | ".join(f"move = {a}" for a in acts) or "FALSE",
                    "note": " (unless it is disabled: weak fairness)" if unless else ""})
    return out


def nusmv_context(lts: LTS, properties: Sequence[Property] = (), fair: bool = False, translate: bool = True) -> dict:
    """Context of ``nusmv.smv.j2`` for the flat word encoding (one state variable)."""
    require_total(lts, "NuSMV")
    n = lts.num_states
    names = names_for(lts, "nusmv")
    width = max(1, math.ceil(math.log2(n))) if n > 1 else 1
    robot_moves = fair_moves(lts, names) if fair else []
    return {
        "header": comment(f"lts2smv: {n} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}"),
        "actions": list(names.actions),
        "width": width,
        "initial": _word(width, lts.initial),
        "limit": _word(width, n - 1),
        "states": _nusmv_rows(lts, names, width),
        "defines": [{"name": names.props[p], "lines": _nusmv_set(lts.labels[:, p], width, n)} for p in range(len(lts.propositions))],
        "observables": [{"name": names.edges[r], "branches": _nusmv_observable(lts.robot_edges[:, r], width, n)} for r in range(len(lts.names))],
        "fair": robot_moves,
        "specs": nusmv_specs(properties, names, translate),
    }
