"""What every exporter shares: identifiers per dialect, comments, runs of states, wrapped terms."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lts2smv.errors import ExportError
from lts2smv.exporting.identifiers import IdentifierMap, identifier_map
from lts2smv.lts import LTS


_TERMS_PER_LINE = 6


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


def comment(text: str) -> str:
    """Text safe inside a one-line comment: printable 7-bit ASCII only."""
    out = text.encode("ascii", "backslashreplace").decode("ascii")
    return "".join(ch if " " <= ch <= "~" else "?" for ch in out)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[a, b]`` of consecutive True entries, in increasing order."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def wrap_terms(terms: Sequence[str], joiner: str) -> list[str]:
    """Group terms into lines of a few terms each; every line but the last ends with the joiner."""
    lines = []
    for i in range(0, len(terms), _TERMS_PER_LINE):
        lines.append(joiner.join(terms[i:i + _TERMS_PER_LINE]))
    return [line + joiner.rstrip() if k + 1 < len(lines) else line for k, line in enumerate(lines)]


def require_total(lts: LTS, fmt: str) -> None:
    has_succ = np.zeros(lts.num_states, dtype=bool)
    trans = lts.transitions
    for lo in range(0, len(trans), 1 << 20):  # in blocks: the transitions may be streamed (npz_stream)
        has_succ[np.asarray(trans[lo:lo + (1 << 20)])[:, 0]] = True
    if not has_succ.all():
        s = int(np.flatnonzero(~has_succ)[0])
        raise ExportError(
            f"LTS state {s} has no outgoing transition, so {fmt} answers would be vacuous; "
            "rebuild the LTS (the builder adds an 'idle' self-loop to deadlock states)"
        )


def state_slices(lts: LTS) -> np.ndarray:
    """Index of the first transition of each state, plus the total at the end."""
    return np.searchsorted(lts.transitions[:, 0], np.arange(lts.num_states + 1))
