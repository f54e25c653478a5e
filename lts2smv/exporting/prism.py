"""PRISM: the explicit files (.tra, .sta, .lab, .props) and the PRISM language."""
from __future__ import annotations

from typing import Iterator, Sequence

import numpy as np

from lts2smv.lts import LTS
from lts2smv.exporting.asciilines import ascii_lines
from lts2smv.exporting.formulas import to_prism, to_storm
from lts2smv.properties import Property, display
from lts2smv.sorting import unique_sorted
from lts2smv.exporting.common import Names, comment, require_total, wrap_terms, names_for, runs


ROWS = 1 << 16  # rows made into text at a time: the explicit files stream in any size


def _tra_blocks(lts: LTS, names: Names) -> Iterator[str]:
    """The .tra lines ``source choice target 1 action``, a block of rows at a time. The rows are sorted
    by source, so a row's choice is its distance from its source's first row, carried from block to block."""
    trans = lts.transitions
    acts = np.array([a.encode("ascii") for a in names.actions], dtype="S")
    src_before, first_before = -1, 0
    for lo in range(0, len(trans), ROWS):
        part = np.asarray(trans[lo:lo + ROWS], dtype=np.int64)
        at = np.arange(lo, lo + len(part))
        src = part[:, 0]
        starts = np.concatenate(([src[0] != src_before], src[1:] != src[:-1]))
        first = np.maximum.accumulate(np.where(starts, at, -1))
        first[first < 0] = first_before
        yield ascii_lines([src, b" ", at - first, b" ", part[:, 2], b" 1 ", acts[part[:, 1]], b"\n"])
        src_before, first_before = int(src[-1]), int(first[-1])


def _sta_blocks(lts: LTS) -> Iterator[str]:
    """The .sta lines ``s:(s,edge,interval,...)``, a block of states at a time."""
    k = len(lts.names)
    for lo in range(0, lts.num_states, ROWS):
        hi = min(lts.num_states, lo + ROWS)
        edges, intervals = np.asarray(lts.robot_edges[lo:hi]), np.asarray(lts.robot_intervals[lo:hi])
        ids = np.arange(lo, hi)
        fields: list = [ids, b":(", ids, b","]  # the variable s first: the state's own id
        for r in range(k):
            fields += [edges[:, r], b",", intervals[:, r], b"," if r + 1 < k else b")\n"]
        yield ascii_lines(fields)


def _lab_blocks(lts: LTS) -> Iterator[str]:
    """The .lab lines ``s: label ids`` (0, init, on the initial state), a block of states at a time;
    states without a label have no line. Each distinct label row is made into text once per block."""
    for lo in range(0, lts.num_states, ROWS):
        hi = min(lts.num_states, lo + ROWS)
        block = np.asarray(lts.labels[lo:hi], dtype=bool)
        packed = np.packbits(block, axis=1)
        keys = np.ascontiguousarray(packed).view(np.dtype((np.void, packed.shape[1]))).reshape(-1)
        _, first, which = np.unique(keys, return_index=True, return_inverse=True)
        which = which.reshape(-1)
        texts = [" ".join(str(p + 1) for p in np.flatnonzero(row).tolist()) for row in block[first]]
        if lo <= lts.initial < hi:
            texts.append(" ".join(x for x in ("0", texts[which[lts.initial - lo]]) if x))
            which[lts.initial - lo] = len(texts) - 1
        shown = np.array([bool(t) for t in texts])[which]
        text = np.array([t.encode("ascii") for t in texts], dtype="S")[which]
        yield ascii_lines([np.arange(lo, hi)[shown], b": ", text[shown], b"\n"])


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
        "transitions": _tra_blocks(lts, names),
        "variables": ",".join(variables),
        "states": _sta_blocks(lts),
        "label_names": [(0, "init")] + [(p + 1, names.props[p]) for p in range(len(lts.propositions))],
        "label_rows": _lab_blocks(lts),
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
            {"name": names.edges[r], "branches": [(prism_set(lts.robot_edges[:, r] == v, n), int(v)) for v in unique_sorted(lts.robot_edges[:, r]).tolist()]}
            for r in range(len(lts.names))
        ],
        "properties": prism_props(properties, names),
    }
