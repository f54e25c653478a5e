"""LTS → plain, sorted context data per format → template files (NuSMV, PRISM, Aldebaran, dot)."""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from lts2smv.errors import ExportError
from lts2smv.exporting.identifiers import IdentifierMap, identifier_map
from lts2smv.lts import LTS
from lts2smv.properties import Property, display, to_nusmv, to_prism, to_storm
from lts2smv.exporting.render import generate
from lts2smv.outputs import check_writable, file_set

FORMATS = ("nusmv", "prism", "prism-lang", "aut", "dot")
ENCODINGS = ("auto", "factored", "flat")
DEFAULT_ENCODING = "auto"
AUTO_KINDS = 64  # auto picks factored up to max(64, transitions/20) transition kinds
DOT_MAX_STATES = 1000
_TERMS_PER_LINE = 6


# ---------------------------------------------------------------- names

@dataclass(frozen=True, slots=True)
class Names:
    """Identifiers of one output dialect: actions, propositions, per-robot observables."""

    ids: IdentifierMap
    actions: tuple[str, ...]
    props: tuple[str, ...]
    edges: tuple[str, ...]
    intervals: tuple[str, ...]


def names_for(lts: LTS, dialect: str) -> Names:
    """One namespace for everything a model file of ``dialect`` (nusmv or prism) declares."""
    edge_names = [f"edge_{r}" for r in lts.names]
    interval_names = [f"interval_{r}" for r in lts.names]
    try:
        ids = identifier_map([*lts.actions, *lts.propositions, *edge_names, *interval_names], dialect)
    except ValueError as err:
        raise ExportError(f"LTS: actions, propositions and robot observables must have distinct names ({err}); rename the robots") from err
    return Names(
        ids,
        tuple(ids[a] for a in lts.actions),
        tuple(ids[p] for p in lts.propositions),
        tuple(ids[e] for e in edge_names),
        tuple(ids[i] for i in interval_names),
    )


def _comment(text: str) -> str:
    """Text safe inside a one-line comment: printable 7-bit ASCII only."""
    out = text.encode("ascii", "backslashreplace").decode("ascii")
    return "".join(ch if " " <= ch <= "~" else "?" for ch in out)


# ---------------------------------------------------------------- shared helpers

def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[a, b]`` of consecutive True entries, in increasing order."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def _wrap(terms: Sequence[str], joiner: str) -> list[str]:
    """Group terms into lines of a few terms each; every line but the last ends with the joiner."""
    lines = []
    for i in range(0, len(terms), _TERMS_PER_LINE):
        lines.append(joiner.join(terms[i:i + _TERMS_PER_LINE]))
    return [line + joiner.rstrip() if k + 1 < len(lines) else line for k, line in enumerate(lines)]


def _require_total(lts: LTS, fmt: str) -> None:
    has_succ = np.zeros(lts.num_states, dtype=bool)
    has_succ[lts.transitions[:, 0]] = True
    if not has_succ.all():
        s = int(np.flatnonzero(~has_succ)[0])
        raise ExportError(
            f"LTS state {s} has no outgoing transition, so {fmt} answers would be vacuous; "
            "rebuild the LTS (the builder adds an 'idle' self-loop to deadlock states)"
        )


def _state_slices(lts: LTS) -> np.ndarray:
    """Index of the first transition of each state, plus the total at the end."""
    return np.searchsorted(lts.transitions[:, 0], np.arange(lts.num_states + 1))


# ---------------------------------------------------------------- NuSMV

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
    return _wrap(terms, " | ")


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
    starts = _state_slices(lts)
    trans = lts.transitions
    opens, closes = balanced_parens(lts.num_states)
    for s in range(lts.num_states):
        rows = trans[starts[s]:starts[s + 1]].tolist()
        moves = " | ".join(f"move = {names.actions[a]} & next(state) = {_word(width, d)}" for _, a, d in rows)
        yield f"{'| ' if s else ''}{'(' * int(opens[s])}state = {_word(width, s)} & ({moves}){')' * int(closes[s])}"


def _nusmv_observable(values: np.ndarray, width: int, n: int) -> list[tuple[list[str], int]]:
    """``case`` branches (condition lines, value) of an integer observable, by value."""
    return [(_nusmv_set(values == v, width, n), int(v)) for v in np.unique(values).tolist()]


def nusmv_specs(properties: Sequence[Property], names: Names, translate: bool = True) -> list[dict]:
    """One entry per property: section, NuSMV name p<i>, formula, the original text as a comment."""
    out = []
    for i, prop in enumerate(properties):
        section, formula = to_nusmv(prop, names.ids, translate)
        out.append({"section": section, "name": f"p{i}", "formula": formula,
                    "comment": _comment(f"{prop.kind}: {display(prop.formula)}")})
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
        out.append({"index": r + 1, "robot": _comment(robot), "moves": acts or ["FALSE"], "unless": unless,
                    "when": " | ".join(f"move = {a}" for a in acts) or "FALSE",
                    "note": " (unless it is disabled: weak fairness)" if unless else ""})
    return out


def nusmv_context(lts: LTS, properties: Sequence[Property] = (), fair: bool = False, translate: bool = True) -> dict:
    """Context of ``nusmv.smv.j2`` for the flat word encoding (one state variable)."""
    _require_total(lts, "NuSMV")
    n = lts.num_states
    names = names_for(lts, "nusmv")
    width = max(1, math.ceil(math.log2(n))) if n > 1 else 1
    robot_moves = fair_moves(lts, names) if fair else []
    return {
        "header": _comment(f"lts2smv: {n} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}"),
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


# ---------------------------------------------------------------- NuSMV, factored encoding
#
# A state is (interval of each robot, residual): ``interval_<r> : 0..M_r-1`` and ``residual :
# 0..R-1``, the rank of the state among the states with the same intervals (by state number).
# A transition kind is (change of each interval mod M_r, residual after the move); TRANS says,
# per action, which states take which kind: a robot's move changes its own interval by 0 or ±1
# and leaves the others alone, so an action has a handful of kinds and each guard is a set of
# states written as a decision tree over the variables (ranges of values with equal subtrees
# merged), which NuSMV's BDDs share.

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
    if encoding not in ENCODINGS:
        raise ExportError(f"unknown NuSMV encoding {encoding!r}; use one of {', '.join(ENCODINGS)}")
    if encoding != "auto":
        return encoding
    if (np.asarray(lts.robot_intervals) < 0).any():
        return "flat"
    unique, _ = transition_kinds(lts, factoring(lts, names_for(lts, "nusmv")))
    return "factored" if len(unique) <= max(AUTO_KINDS, len(lts.transitions) // 20) else "flat"


def nusmv_factored_context(lts: LTS, properties: Sequence[Property] = (), fair: bool = False, translate: bool = True) -> dict:
    """Context of ``nusmv_factored.smv.j2``: per-robot interval variables plus a residual."""
    _require_total(lts, "NuSMV")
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
        branches = [(_split_lines(writer.expr(values == v)), int(v)) for v in np.unique(values).tolist()]
        observables.append({"name": names.edges[r], "branches": branches})
    return {
        "header": _comment(f"lts2smv: {n} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}"),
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


# ---------------------------------------------------------------- PRISM explicit

def _prism_rows(lts: LTS, names: Names) -> Iterator[tuple[int, int, int, str]]:
    starts = _state_slices(lts)
    trans = lts.transitions
    choice = np.arange(len(trans)) - starts[trans[:, 0]]
    for (s, a, d), c in zip(trans.tolist(), choice.tolist()):
        yield s, c, d, names.actions[a]


def _sta_rows(lts: LTS) -> Iterator[tuple[int, str]]:
    cols = np.empty((lts.num_states, 2 * len(lts.names)), dtype=np.int64)
    cols[:, 0::2] = lts.robot_edges
    cols[:, 1::2] = lts.robot_intervals
    for s, row in enumerate(cols.tolist()):
        yield s, ",".join(str(v) for v in [s, *row])


def _lab_rows(lts: LTS, initial_id: int = 0) -> Iterator[tuple[int, str]]:
    for s in range(lts.num_states):
        ids = ([initial_id] if s == lts.initial else []) + [p + 1 for p in np.flatnonzero(lts.labels[s]).tolist()]
        if ids:
            yield s, " ".join(str(i) for i in ids)


def prism_props(properties: Sequence[Property], names: Names) -> list[dict]:
    return [{"comment": _comment(f"{p.kind}: {display(p.formula)}"), "prism": to_prism(p, names.ids), "storm": to_storm(p, names.ids)} for p in properties]


def prism_context(lts: LTS, properties: Sequence[Property] = ()) -> dict:
    """Context of the four PRISM explicit templates (.tra, .sta, .lab, .props)."""
    _require_total(lts, "PRISM")
    names = names_for(lts, "prism")
    variables = ["s"]
    for e, i in zip(names.edges, names.intervals):
        variables += [e, i]
    return {
        "num_states": lts.num_states,
        "num_choices": len(lts.transitions),
        "num_transitions": len(lts.transitions),
        "transitions": _prism_rows(lts, names),
        "variables": ",".join(variables),
        "states": _sta_rows(lts),
        "label_names": [(0, "init")] + [(p + 1, names.props[p]) for p in range(len(lts.propositions))],
        "label_rows": _lab_rows(lts),
        "properties": prism_props(properties, names),
    }


# ---------------------------------------------------------------- PRISM language

def _prism_set(mask: np.ndarray, n: int) -> list[str]:
    rs = runs(mask)
    if not rs:
        return ["false"]
    if rs == [(0, n - 1)]:
        return ["true"]
    return _wrap([f"s={a}" if a == b else f"(s>={a} & s<={b})" for a, b in rs], " | ")


def _prism_commands(lts: LTS, names: Names) -> Iterator[tuple[str, int, int]]:
    for s, a, d in lts.transitions.tolist():
        yield names.actions[a], s, d


def prism_lang_context(lts: LTS, properties: Sequence[Property] = ()) -> dict:
    """Context of ``prism_lang.prism.j2``: one module, variable ``s``, a command per transition."""
    _require_total(lts, "PRISM")
    names = names_for(lts, "prism")
    n = lts.num_states
    return {
        "header": _comment(f"lts2smv: {n} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}"),
        "max_state": n - 1,
        "initial": lts.initial,
        "commands": _prism_commands(lts, names),
        "labels": [{"name": names.props[p], "lines": _prism_set(lts.labels[:, p], n)} for p in range(len(lts.propositions))],
        "formulas": [
            {"name": names.edges[r], "branches": [(_prism_set(lts.robot_edges[:, r] == v, n), int(v)) for v in np.unique(lts.robot_edges[:, r]).tolist()]}
            for r in range(len(lts.names))
        ],
        "properties": prism_props(properties, names),
    }


# ---------------------------------------------------------------- Aldebaran

def aut_labels(lts: LTS) -> tuple[list[str], list[str]]:
    """(action labels, proposition self-loop labels); propositions become ``prop_<name>`` loops."""
    ids = identifier_map([*lts.actions, *(f"prop:{p}" for p in lts.propositions)], "any")
    return [ids[a] for a in lts.actions], [ids[f"prop:{p}"] for p in lts.propositions]


def _aut_rows(lts: LTS) -> Iterator[tuple[int, str, int]]:
    n = lts.num_states
    perm = np.arange(n)
    perm[[0, lts.initial]] = perm[[lts.initial, 0]]  # state 0 must be the initial one
    actions, loops = aut_labels(lts)
    rows = [(int(perm[s]), actions[a], int(perm[d])) for s, a, d in lts.transitions.tolist()]
    for s, p in zip(*np.nonzero(lts.labels)):
        rows.append((int(perm[s]), loops[p], int(perm[s])))
    rows.sort()
    return iter(rows)


def aut_context(lts: LTS) -> dict:
    """Context of ``aut.aut.j2``: initial state renumbered to 0 (swapped with the old state 0)."""
    return {
        "num_transitions": len(lts.transitions) + int(lts.labels.sum()),
        "num_states": lts.num_states,
        "rows": _aut_rows(lts),
    }


# ---------------------------------------------------------------- dot

def dot_context(lts: LTS, max_states: int = DOT_MAX_STATES) -> dict:
    """Context of ``dot.dot.j2``; refuses LTSs larger than ``max_states``."""
    if lts.num_states > max_states:
        raise ExportError(
            f"LTS has {lts.num_states} states, more than the dot limit of {max_states}; "
            "Graphviz will not draw it usefully: use --format nusmv/prism, or raise --max-states"
        )
    names = names_for(lts, "nusmv")
    return {
        "initial": lts.initial,
        "states": [(s, " ".join(names.props[p] for p in np.flatnonzero(lts.labels[s]).tolist())) for s in range(lts.num_states)],
        "edges": [(s, d, names.actions[a]) for s, a, d in lts.transitions.tolist()],
    }


# ---------------------------------------------------------------- entry point

def output_paths(fmt: str, out: Path) -> list[Path]:
    """Files a format writes for ``-o out`` (PRISM explicit: out.tra, .sta, .lab, .props)."""
    out = Path(out)
    if fmt == "prism":
        stem = out.with_suffix("") if out.suffix in (".tra", ".sta", ".lab", ".props") else out
        return [stem.with_name(stem.name + ext) for ext in (".tra", ".sta", ".lab", ".props")]
    return [out]


def export(lts: LTS, fmt: str, out: Path, properties: Sequence[Property] = (), *, fair: bool = False,
           translate: bool = True, max_states: int = DOT_MAX_STATES, encoding: str = DEFAULT_ENCODING) -> dict[Path, int]:
    """Write ``lts`` in ``fmt`` to ``out``; return {path: bytes written}. ``encoding``: NuSMV only."""
    if fmt not in FORMATS:
        raise ExportError(f"unknown format {fmt!r}; use one of {', '.join(FORMATS)}")
    if encoding not in ENCODINGS:
        raise ExportError(f"unknown NuSMV encoding {encoding!r}; use one of {', '.join(ENCODINGS)}")
    if fmt == "nusmv":
        encoding = resolve_encoding(lts, encoding)
    paths = output_paths(fmt, out)
    check_writable(paths, "-o", ExportError)
    if fmt == "nusmv" and encoding == "factored":
        return {paths[0]: generate("nusmv_factored.smv.j2", nusmv_factored_context(lts, properties, fair, translate), paths[0])}
    if fmt == "nusmv":
        return {paths[0]: generate("nusmv.smv.j2", nusmv_context(lts, properties, fair, translate), paths[0])}
    if fmt == "prism":  # the four files appear together or not at all
        written = {}
        with file_set(paths) as temps:
            for path, template in zip(paths, ("prism.tra.j2", "prism.sta.j2", "prism.lab.j2", "prism.props.j2")):
                written[path] = generate(template, prism_context(lts, properties), temps[path], shown=path)
        return written
    if fmt == "prism-lang":
        return {paths[0]: generate("prism_lang.prism.j2", prism_lang_context(lts, properties), paths[0])}
    if fmt == "aut":
        return {paths[0]: generate("aut.aut.j2", aut_context(lts), paths[0])}
    return {paths[0]: generate("dot.dot.j2", dot_context(lts, max_states), paths[0])}
