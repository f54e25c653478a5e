"""Plain graph formats: Aldebaran (.aut) and Graphviz dot."""
from __future__ import annotations

from typing import Iterator

import numpy as np

from lts2smv.errors import ExportError
from lts2smv.exporting.identifiers import identifier_map
from lts2smv.lts import LTS
from lts2smv.choices import DOT_MAX_STATES
from lts2smv.exporting.common import names_for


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
