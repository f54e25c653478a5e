"""Storm's explicit DRN format: one ``state`` block per state with its labels, one ``action`` per transition.

The LTS is written as an MDP whose choices are its transitions (probability 1), named by their
actions, the model Storm builds from the LTS in memory (``checking.checkers.storm_model``). The rows
are read a block at a time, so a streamed ``.npz`` (``exporting.npz_stream``) is written in any size.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from lts2smv.exporting.common import comment, names_for, require_total
from lts2smv.lts import LTS

ROWS = 1 << 16  # transition rows turned into text at a time


def _label_texts(lts: LTS, props: tuple[str, ...]) -> Iterator[str]:
    """Per state, in order: its labels (``init`` first) as one text, each distinct row printed once."""
    texts: dict[bytes, str] = {}
    for lo in range(0, lts.num_states, ROWS):
        for s, row in enumerate(np.asarray(lts.labels[lo:lo + ROWS]), lo):
            key = row.tobytes()
            text = texts.get(key)
            if text is None:
                text = texts[key] = "".join(f" {props[p]}" for p in np.flatnonzero(row).tolist())
            yield " init" + text if s == lts.initial else text


def _states(lts: LTS, actions: tuple[str, ...], props: tuple[str, ...]) -> Iterator[tuple[int, str, str]]:
    """(state, its labels, its choices as text), from rows sorted by source (every state has one)."""
    choice = [f"\taction {a}\n\t\t" for a in actions]
    labels = _label_texts(lts, props)
    trans, state, lines = lts.transitions, 0, []
    for lo in range(0, len(trans), ROWS):
        for s, a, d in np.asarray(trans[lo:lo + ROWS]).tolist():
            if s != state:
                yield state, next(labels), "".join(lines)
                state, lines = s, []
            lines.append(f"{choice[a]}{d} : 1\n")
    yield state, next(labels), "".join(lines)


def drn_context(lts: LTS) -> dict:
    """Context of ``drn.drn.j2``; the state blocks are generated while the file is written."""
    require_total(lts, "Storm")
    names = names_for(lts, "prism")
    return {
        "header": comment(f"lts2smv: {lts.num_states} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}"),
        "num_states": lts.num_states,
        "num_choices": len(lts.transitions),
        "states": _states(lts, names.actions, names.props),
    }
