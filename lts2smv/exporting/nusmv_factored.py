"""NuSMV, factored encoding: an interval variable per robot plus a residual, guards as decision trees."""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lts2smv.errors import ExportError
from lts2smv.lts import LTS
from lts2smv.properties import Property
from lts2smv.choices import Encoding, choose
from lts2smv.exporting.common import Names, comment, require_total, names_for
from lts2smv.exporting.nusmv import fair_moves, nusmv_specs
from lts2smv.sorting import unique_sorted


AUTO_KINDS = 64  # auto picks factored up to max(64, transitions/20) transition kinds


@dataclass(frozen=True, slots=True)
class Factoring:
    """The coordinates of every LTS state in the factored encoding."""

    coords: np.ndarray          # (N, k+1): intervals of the k robots, then the residual
    domains: tuple[int, ...]    # number of values of each coordinate (M_1..M_k, R)
    variables: tuple[str, ...]  # NuSMV variable names, same order

    def state_of(self) -> dict[tuple[int, ...], int]:
        return {tuple(row): s for s, row in enumerate(self.coords.tolist())}


def _fresh(base: str, taken: set[str]) -> str:
    name = base
    while name.lower() in taken:
        name += "_"
    return name


def factoring(lts: LTS, names: Names) -> Factoring:
    """Intervals as they are; residual = rank among the states with the same intervals."""
    n, iv = lts.num_states, np.asarray(lts.robot_intervals, dtype=np.int64)
    if (iv < 0).any():
        raise ExportError("LTS: negative robot interval; the factored NuSMV encoding needs intervals >= 0 (use --encoding flat)")
    k = iv.shape[1]
    order = np.lexsort((np.arange(n), *[iv[:, r] for r in reversed(range(k))]))
    residual = np.zeros(n, dtype=np.int64)
    if n:
        sorted_iv = iv[order]
        new_group = np.ones(n, dtype=bool)
        new_group[1:] = np.any(sorted_iv[1:] != sorted_iv[:-1], axis=1)
        group_start = np.maximum.accumulate(np.where(new_group, np.arange(n), 0))
        residual[order] = np.arange(n) - group_start
    coords = np.concatenate([iv, residual[:, None]], axis=1)
    domains = tuple(int(coords[:, c].max()) + 1 if n else 1 for c in range(k + 1))
    taken = {x.lower() for x in (*names.ids.forward.values(), "state", "move", "mover", "main")}
    return Factoring(coords, domains, (*names.intervals, _fresh("residual", taken)))


def _in_range(var: str, a: int, b: int, domain: int) -> str | None:
    if a == 0 and b == domain - 1:
        return None
    if a == b:
        return f"{var} = {a}"
    if a == 0:
        return f"{var} <= {b}"
    if b == domain - 1:
        return f"{var} >= {a}"
    return f"({var} >= {a} & {var} <= {b})"


class _SetWriter:
    """Sets of coordinate tuples as nested NuSMV expressions (a decision tree with merged ranges)."""

    def __init__(self, fact: Factoring):
        self.fact = fact
        self.memo: dict[tuple[int, bytes], str] = {}

    def _tree(self, rows: list[tuple[int, ...]], level: int) -> str:
        """``rows``: sorted distinct coordinate tuples from ``level`` on."""
        if level == len(self.fact.domains):
            return "TRUE"
        key = (level, tuple(rows))
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        values: list[int] = []
        subs: list[str] = []
        i = 0
        while i < len(rows):
            v = rows[i][0]
            j = i
            while j < len(rows) and rows[j][0] == v:
                j += 1
            values.append(v)
            subs.append(self._tree([r[1:] for r in rows[i:j]], level + 1))
            i = j
        var, dom = self.fact.variables[level], self.fact.domains[level]
        terms: list[str] = []
        i = 0
        while i < len(values):
            j = i
            while j + 1 < len(values) and values[j + 1] == values[j] + 1 and subs[j + 1] == subs[i]:
                j += 1
            cond = _in_range(var, values[i], values[j], dom)
            sub = subs[i]
            if cond is None:
                terms.append(sub)
            elif sub == "TRUE":
                terms.append(cond)
            else:
                terms.append(f"{cond} & {sub}" if " | " not in sub else f"{cond} & ({sub})")
            i = j + 1
        out = "FALSE" if not terms else terms[0] if len(terms) == 1 else " | ".join(f"({t})" if " | " in t else t for t in terms)
        self.memo[key] = out
        return out

    def expr(self, mask: np.ndarray, universe: np.ndarray | None = None) -> str:
        """An expression true on the states of ``mask`` (within ``universe``, default all states)."""
        coords = self.fact.coords
        universe = np.ones(len(coords), dtype=bool) if universe is None else universe
        inside, outside = mask & universe, universe & ~mask
        if not inside.any():
            return "FALSE"
        if not outside.any():
            return "TRUE"
        pos = self._tree(_sorted_rows(coords[inside]), 0)
        if outside.sum() < inside.sum():
            neg = self._tree(_sorted_rows(coords[outside]), 0)
            if len(neg) + 3 < len(pos):
                return "TRUE" if neg == "FALSE" else f"!({neg})"
        return pos


def _sorted_rows(rows: np.ndarray) -> list[tuple[int, ...]]:
    order = np.lexsort(tuple(rows[:, c] for c in reversed(range(rows.shape[1]))))
    return [tuple(r) for r in rows[order].tolist()]


_BREAK = re.compile(r"(?<= [|&] )")


def _split_lines(expr: str, width: int = 100) -> list[str]:
    """Break a long expression after ``|`` / ``&`` so lines stay short (the text is unchanged)."""
    if len(expr) <= width:
        return [expr]
    lines, current = [], ""
    for piece in _BREAK.split(expr):
        if current and len(current) + len(piece) > width:
            lines.append(current.rstrip())
            current = ""
        current += piece
    lines.append(current)
    return lines


def transition_kinds(lts: LTS, fact: Factoring) -> tuple[np.ndarray, np.ndarray]:
    """Distinct rows (action, change of each interval mod M_r, residual after) and each transition's row."""
    k = len(lts.names)
    src, act, dst = lts.transitions[:, 0], lts.transitions[:, 1], lts.transitions[:, 2]
    coords, doms = fact.coords, fact.domains
    delta = (coords[dst, :k] - coords[src, :k]) % np.asarray(doms[:k], dtype=np.int64)
    kinds = np.concatenate([act[:, None], delta, coords[dst, k:]], axis=1)
    if not len(kinds):
        return kinds, np.zeros(0, dtype=np.int64)
    unique, inverse = np.unique(kinds, axis=0, return_inverse=True)
    return unique, inverse.reshape(-1)


def resolve_encoding(lts: LTS, encoding: str) -> str:
    """``auto``: factored when transitions fall into few kinds (robot systems), else flat (e.g. random LTSs)."""
    choose(Encoding, encoding, "NuSMV encoding", ExportError)
    if encoding != "auto":
        return encoding
    if (np.asarray(lts.robot_intervals) < 0).any():
        return "flat"
    unique, _ = transition_kinds(lts, factoring(lts, names_for(lts, "nusmv")))
    return "factored" if len(unique) <= max(AUTO_KINDS, len(lts.transitions) // 20) else "flat"


def nusmv_factored_context(lts: LTS, properties: Sequence[Property] = (), fair: bool = False, translate: bool = True) -> dict:
    """Context of ``nusmv_factored.smv.j2``: per-robot interval variables plus a residual."""
    require_total(lts, "NuSMV")
    n = lts.num_states
    names = names_for(lts, "nusmv")
    fact = factoring(lts, names)
    writer = _SetWriter(fact)
    coords, doms, var = fact.coords, fact.domains, fact.variables
    k = len(lts.names)
    src = lts.transitions[:, 0]
    unique, inverse = transition_kinds(lts, fact)
    order = np.argsort(inverse, kind="stable")
    bounds = np.searchsorted(inverse[order], np.arange(len(unique) + 1))
    by_action: dict[int, list[dict]] = {a: [] for a in range(len(lts.actions))}
    for u, kind in enumerate(unique.tolist()):
        guard = np.zeros(n, dtype=bool)
        guard[src[order[bounds[u]:bounds[u + 1]]]] = True
        nxt = []
        for c in range(k):
            d = kind[1 + c]
            nxt.append(f"next({var[c]}) = {var[c]}" if d == 0 else f"next({var[c]}) = ({var[c]} + {d}) mod {doms[c]}")
        if doms[k] > 1:
            nxt.append(f"next({var[k]}) = {kind[1 + k]}")
        by_action[kind[0]].append({"guard": _split_lines(writer.expr(guard)), "next": " & ".join(nxt)})
    trans = [{"action": names.actions[a], "branches": by_action[a]} for a in range(len(lts.actions))]
    robot_moves = fair_moves(lts, names) if fair else []
    initial = coords[lts.initial].tolist()
    # the states are exactly the coordinate tuples that occur: INVAR unless that is the full product
    product = int(np.prod(doms, dtype=object))
    invar = None if product == n else _split_lines(writer._tree(_sorted_rows(coords), 0))
    observables = []
    for r in range(k):
        values = lts.robot_edges[:, r]
        branches = [(_split_lines(writer.expr(values == v)), int(v)) for v in unique_sorted(values).tolist()]
        observables.append({"name": names.edges[r], "branches": branches})
    return {
        "header": comment(f"lts2smv: {n} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}"),
        "actions": list(names.actions),
        "variables": [{"name": v, "max": d - 1} for v, d in zip(var, doms) if d > 1 or v != var[k]],
        "initial": [f"{v} = {x}" for v, x, d in zip(var, initial, doms) if d > 1 or v != var[k]],
        "invar": invar,
        "trans": trans,
        "defines": [{"name": names.props[p], "lines": _split_lines(writer.expr(lts.labels[:, p]))} for p in range(len(lts.propositions))],
        "observables": observables,
        "fair": robot_moves,
        "specs": nusmv_specs(properties, names, translate),
    }
