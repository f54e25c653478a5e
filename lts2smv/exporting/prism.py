"""PRISM: the explicit files (.tra, .sta, .lab, .props) and the PRISM language."""
from __future__ import annotations

from typing import Iterator, Sequence

import numpy as np

from lts2smv.lts import LTS
from lts2smv.exporting.formulas import to_prism, to_storm
from lts2smv.properties import Property, display
from lts2smv.exporting.common import Names, comment, require_total, wrap_terms, names_for, runs


ROWS = 1 << 16  # rows turned into Python values at a time: the explicit files stream in any size


def _prism_rows(lts: LTS, names: Names) -> Iterator[tuple[int, int, int, str]]:
    """(source, choice, target, action) per row; the rows are sorted by source, so a row's choice is
    its distance from its source's first row, carried from block to block."""
    trans = lts.transitions
    acts = names.actions
    src_before, first_before = -1, 0
    for lo in range(0, len(trans), ROWS):
        part = np.asarray(trans[lo:lo + ROWS])
        at = np.arange(lo, lo + len(part))
        src = part[:, 0]
        starts = np.concatenate(([src[0] != src_before], src[1:] != src[:-1]))
        first = np.maximum.accumulate(np.where(starts, at, -1))
        first[first < 0] = first_before
        for (s, a, d), c in zip(part.tolist(), (at - first).tolist()):
            yield s, c, d, acts[a]
        src_before, first_before = int(src[-1]), int(first[-1])


def _sta_rows(lts: LTS) -> Iterator[tuple[int, str]]:
    k = len(lts.names)
    for lo in range(0, lts.num_states, ROWS):
        hi = min(lts.num_states, lo + ROWS)
        cols = np.empty((hi - lo, 1 + 2 * k), dtype=np.int64)
        cols[:, 0] = np.arange(lo, hi)
        cols[:, 1::2] = lts.robot_edges[lo:hi]
        cols[:, 2::2] = lts.robot_intervals[lo:hi]
        for s, row in enumerate(cols.tolist(), lo):
            yield s, ",".join(map(str, row))


def _lab_rows(lts: LTS, initial_id: int = 0) -> Iterator[tuple[int, str]]:
    texts: dict[bytes, str] = {}
    for lo in range(0, lts.num_states, ROWS):
        part = np.asarray(lts.labels[lo:lo + ROWS])
        for s, row in enumerate(part, lo):
            key = row.tobytes()
            text = texts.get(key)
            if text is None:
                text = texts[key] = " ".join(str(p + 1) for p in np.flatnonzero(row).tolist())
            if s == lts.initial:
                yield s, " ".join(x for x in (str(initial_id), text) if x)
            elif text:
                yield s, text


def prism_props(properties: Sequence[Property], names: Names) -> list[dict]:
    return [{"comment": comment(f"{p.kind}: {display(p.formula)}"), "prism": to_prism(p, names.ids), "storm": to_storm(p, names.ids)} for p in properties]


def prism_context(lts: LTS, properties: Sequence[Property] = ()) -> dict:
    """Context of the four PRISM explicit templates (.tra, .sta, .lab, .props)."""
    require_total(lts, "PRISM")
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


def prism_set(mask: np.ndarray, n: int) -> list[str]:
    rs = runs(mask)
    if not rs:
        return ["false"]
    if rs == [(0, n - 1)]:
        return ["true"]
    return wrap_terms([f"s={a}" if a == b else f"(s>={a} & s<={b})" for a, b in rs], " | ")


def _prism_commands(lts: LTS, names: Names) -> Iterator[tuple[str, int, int]]:
    for s, a, d in lts.transitions.tolist():
        yield names.actions[a], s, d


def prism_lang_context(lts: LTS, properties: Sequence[Property] = ()) -> dict:
    """Context of ``prism_lang.prism.j2``: one module, variable ``s``, a command per transition."""
    require_total(lts, "PRISM")
    names = names_for(lts, "prism")
    n = lts.num_states
    return {
        "header": comment(f"lts2smv: {n} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}"),
        "max_state": n - 1,
        "initial": lts.initial,
        "commands": _prism_commands(lts, names),
        "labels": [{"name": names.props[p], "lines": prism_set(lts.labels[:, p], n)} for p in range(len(lts.propositions))],
        "formulas": [
            {"name": names.edges[r], "branches": [(prism_set(lts.robot_edges[:, r] == v, n), int(v)) for v in np.unique(lts.robot_edges[:, r]).tolist()]}
            for r in range(len(lts.names))
        ],
        "properties": prism_props(properties, names),
    }
