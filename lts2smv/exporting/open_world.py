"""``export --open``: the geometry as a reusable module whose input is the move and whose outputs
are the labels and each robot's local observations (NuSMV ``MODULE world(move)``, PRISM-language
``module world`` synchronising on the move actions), for controllers written in the checker's
own language. The geometric choice of first exit stays nondeterministic in both."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np

from lts2smv.algorithms.observations import PROJECTION, VERTEX, ObservationTable
from lts2smv.errors import ExportError
from lts2smv.exporting.common import comment, require_total, wrap_terms, runs
from lts2smv.exporting.nusmv import balanced_parens
from lts2smv.exporting.prism import prism_set
from lts2smv.exporting.identifiers import identifier_map
from lts2smv.lts import LTS
from lts2smv.exporting.render import generate
from lts2smv.sorting import unique_sorted

OPEN_FORMATS = ("nusmv", "prism-lang")
STAY = "stay"


@dataclass(frozen=True, slots=True)
class Observable:
    """One output of the world: a boolean (``values`` bool) or integer observable per state."""

    name: str
    values: np.ndarray
    meaning: str

    @property
    def boolean(self) -> bool:
        return self.values.dtype == bool


def observables(lts: LTS) -> list[Observable]:
    """The labels, then per robot: sees/seen_by, edge (1-based), interval, next_is/prev_is.

    The facts come from the algorithms' observation table, so a controller written against
    the world module reads exactly what an algorithm file's guards read.
    """
    names = lts.names
    table = ObservationTable(lts)
    kinds = table.neighbour_kinds()
    out = [Observable(p, lts.labels[:, i].copy(), f"the label {p}") for i, p in enumerate(lts.propositions)]
    for r, me in enumerate(names):
        for o, other in enumerate(names):
            if o != r:
                see = np.asarray(table.sees(r, o), dtype=bool).copy()
                out.append(Observable(f"{me}_sees_{other}", see, f"{me} and {other} see each other"))
                out.append(Observable(f"{me}_seen_by_{other}", see, f"the same as {me}_sees_{other}"))
        out.append(Observable(f"{me}_edge", lts.robot_edges[:, r].astype(np.int64) + 1, f"the edge {me} is on (1-based: edge i runs from p_i to p_i+1)"))
        out.append(Observable(f"{me}_interval", lts.robot_intervals[:, r].astype(np.int64), f"the open interval {me} is in"))
        for col, side in enumerate(("next", "prev")):
            where = "clockwise" if side == "next" else "counterclockwise"
            kind = kinds[:, r, col]
            for word, values in (("vertex", kind == VERTEX), ("projection", kind == PROJECTION), ("robot", kind >= 0)):
                out.append(Observable(f"{me}_{side}_is_{word}", values, f"the token just {where} of {me} is a {word}"))
            for o, other in enumerate(names):
                if o != r:
                    out.append(Observable(f"{me}_{side}_is_{other}", kind == o, f"the token just {where} of {me} is {other}"))
    return out


@dataclass(frozen=True, slots=True)
class OpenNames:
    moves: tuple[str, ...]
    stay: str
    observables: tuple[str, ...]
    possible: tuple[str, ...]


def _names(lts: LTS, obs: list[Observable], dialect: str) -> OpenNames:
    possible = [f"possible_{a}" for a in lts.actions]
    try:
        ids = identifier_map([*lts.actions, STAY, *(o.name for o in obs), *possible], dialect)
    except ValueError as err:
        raise ExportError(f"LTS: moves and observations must have distinct names ({err}); rename the robots") from err
    if ids[STAY] != STAY:
        raise ExportError(f"LTS: a robot's move or observation is called {STAY!r}; rename the robots")
    return OpenNames(tuple(ids[a] for a in lts.actions), STAY, tuple(ids[o.name] for o in obs), tuple(ids[p] for p in possible))


def _smv_set(mask: np.ndarray, n: int) -> list[str]:
    rs = runs(mask)
    if not rs:
        return ["FALSE"]
    if rs == [(0, n - 1)]:
        return ["TRUE"]
    return wrap_terms([f"state = {a}" if a == b else f"(state >= {a} & state <= {b})" for a, b in rs], " | ")


def _branches(values: np.ndarray, n: int, as_set) -> list[tuple[list[str], int]]:
    return [(as_set(values == v, n), int(v)) for v in unique_sorted(values).tolist()]


def _possible(lts: LTS) -> list[np.ndarray]:
    out = []
    for a in range(len(lts.actions)):
        mask = np.zeros(lts.num_states, dtype=bool)
        mask[lts.transitions[lts.transitions[:, 1] == a, 0]] = True
        out.append(mask)
    return out


def _smv_rows(lts: LTS, names: OpenNames) -> Iterator[str]:
    """One line per state: ``state = s & (move = a & next(state) in {d, e} | …)``, balanced."""
    trans = lts.transitions
    starts = np.searchsorted(trans[:, 0], np.arange(lts.num_states + 1))
    opens, closes = balanced_parens(lts.num_states)
    for s in range(lts.num_states):
        rows = trans[starts[s]:starts[s + 1]]
        terms = []
        for a in unique_sorted(rows[:, 1]).tolist():
            dst = rows[rows[:, 1] == a, 2].tolist()
            target = f"next(state) = {dst[0]}" if len(dst) == 1 else f"next(state) in {{{', '.join(map(str, dst))}}}"
            terms.append(f"move = {names.moves[a]} & {target}")
        yield f"{'| ' if s else ''}{'(' * int(opens[s])}state = {s} & ({' | '.join(terms)}){')' * int(closes[s])}"


def _header(lts: LTS) -> str:
    return comment(f"lts2smv open world: {lts.num_states} states, {len(lts.transitions)} transitions, robots {', '.join(lts.names)}, policy {lts.policy}")


def nusmv_open_context(lts: LTS) -> dict:
    """Context of ``nusmv_open.smv.j2``: ``MODULE world(move)`` with one state variable."""
    require_total(lts, "NuSMV")
    obs = observables(lts)
    names = _names(lts, obs, "nusmv")
    n = lts.num_states
    return {
        "header": _header(lts),
        "moves": [names.stay, *names.moves],
        "max_state": n - 1,
        "initial": lts.initial,
        "rows": _smv_rows(lts, names),
        "stay": names.stay,
        **_observable_outputs(lts, obs, names, _smv_set),
    }


def _observable_outputs(lts: LTS, obs, names, set_lines) -> dict:
    """The world's outputs: boolean observations and move guards as state sets, integer ones as branches."""
    n = lts.num_states
    booleans = [{"name": names.observables[i], "meaning": comment(o.meaning), "lines": set_lines(o.values, n)}
                for i, o in enumerate(obs) if o.boolean]
    booleans += [{"name": p, "meaning": f"move {m} has a successor here", "lines": set_lines(mask, n)}
                 for p, m, mask in zip(names.possible, names.moves, _possible(lts))]
    integers = [{"name": names.observables[i], "meaning": comment(o.meaning), "branches": _branches(o.values, n, set_lines)}
                for i, o in enumerate(obs) if not o.boolean]
    return {"booleans": booleans, "integers": integers}


def prism_open_context(lts: LTS) -> dict:
    """Context of ``prism_open.prism.j2``: ``module world`` with variable ``s``, one command per transition."""
    require_total(lts, "PRISM")
    obs = observables(lts)
    names = _names(lts, obs, "prism")
    n = lts.num_states
    props = set(lts.propositions)
    return {
        "header": _header(lts),
        "moves": [names.stay, *names.moves],
        "max_state": n - 1,
        "initial": lts.initial,
        "stay": names.stay,
        "commands": ((names.moves[a], s, d) for s, a, d in lts.transitions.tolist()),
        **_observable_outputs(lts, obs, names, prism_set),
        "labels": [names.observables[i] for i, o in enumerate(obs) if o.name in props],
    }


def export_open(lts: LTS, fmt: str, out) -> dict:
    """Write the open world of ``lts`` in ``fmt`` (nusmv or prism-lang); return {path: bytes}."""
    from pathlib import Path

    out = Path(out)
    if fmt not in OPEN_FORMATS:
        raise ExportError(f"--open supports --format {' or '.join(OPEN_FORMATS)}, not {fmt!r}")
    if not out.parent.is_dir():
        raise ExportError(f"{out}: folder {out.parent} does not exist; create it first")
    if fmt == "nusmv":
        return {out: generate("nusmv_open.smv.j2", nusmv_open_context(lts), out)}
    return {out: generate("prism_open.prism.j2", prism_open_context(lts), out)}
