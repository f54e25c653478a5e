"""Validation of a loaded LTS file: schema, system, names, every index in range, consistent labels.

An LTS file is input like any other: a hand-edited or truncated file must give one error line,
never an IndexError deep in an exporter or a silently wrong model.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lts2smv.errors import InputError


class LtsFileError(ValueError):
    """One problem of an LTS document; read_lts adds the file name and the fix."""


def _need(cond: bool, message: str) -> None:
    if not cond:
        raise LtsFileError(message)


def _int(value: object, what: str) -> int:
    _need(isinstance(value, int) and not isinstance(value, bool), f"{what} must be an integer, got {str(value)[:40]!r}")
    return int(value)


def _names(value: object, what: str) -> tuple[str, ...]:
    _need(isinstance(value, list) and all(isinstance(v, str) for v in value), f"{what} must be a list of strings")
    _need(len(set(value)) == len(value), f"{what} lists a name twice")
    return tuple(value)


def check_header(head: object, source: str, schema: str) -> None:
    """Schema (the version ``schema``), system block, actions and propositions of a decoded LTS header."""
    SCHEMA = schema
    from lts2smv.system import check_names, parse_system

    _need(isinstance(head, dict), "the file must hold a JSON object")
    _need("schema" in head or "polygon" not in head, "no schema: this is a robot system file, give the LTS written by 'lts2smv build'")
    _need(head.get("schema") == SCHEMA, f"schema is {str(head.get('schema'))[:40]!r}, expected {SCHEMA!r}")
    for key in ("system", "actions", "propositions", "initial"):
        _need(key in head, f"the key {key!r} is missing")
    system = head["system"]
    _need(isinstance(system, dict) and isinstance(system.get("policy"), str), "\"system\" must be an object with polygon, robots, names and policy")
    for key in ("polygon", "robots"):
        rows = system.get(key)
        _need(isinstance(rows, list) and all(isinstance(p, list) and len(p) == 2 and all(isinstance(c, str) for c in p) for p in rows), f"system.{key} must be a list of [x, y] number strings")
    names = _names(system.get("names"), "system.names")
    try:
        if system["robots"]:  # an LTS made by hand for tests may leave the robots out
            parse_system({k: system[k] for k in ("polygon", "robots", "names") if k in system}, f"{source}: system")
        else:
            parse_system({"polygon": system["polygon"]}, f"{source}: system", require_robots=False)
            check_names(list(names), f"{source}: system")
    except InputError as err:
        raise LtsFileError(str(err).removeprefix(f"{source}: ")) from None
    actions = _names(head["actions"], "actions")
    _need(len(actions) > 0, "actions is empty")
    props = _names(head["propositions"], "propositions")
    for what, items in (("actions", actions), ("propositions", props)):
        for item in items:
            _need(item != "" and item.isprintable() and item.isascii(), f"{what} has an empty or non-printable name {item!r}")
    both = sorted(set(actions) & set(props))
    _need(not both, f"{both[0]!r} is both an action and a proposition" if both else "")
    _int(head["initial"], "initial")


def check_arrays(num_states: int, k: int, n_vertices: int, num_actions: int, num_props: int, initial: int,
                 labels: np.ndarray, edges: np.ndarray, intervals: np.ndarray, transitions: np.ndarray,
                 sequences: Sequence, witnesses: Sequence) -> None:
    """Shapes, dtypes and ranges of the state and transition arrays."""
    _need(num_states >= 1, "the LTS has no state")
    _need(0 <= initial < num_states, f"initial state {initial} is not one of the {num_states} states")
    _need(len(sequences) == num_states and len(witnesses) == num_states, "sequences and witnesses must have one entry per state")
    for s, seq in enumerate(() if getattr(sequences, "checked", False) else sequences):  # (checked while read)
        _need(isinstance(seq, (list, tuple)) and all(isinstance(t, str) for t in seq), f"states[{s}].sequence must be a list of strings")
    for s, w in enumerate(() if getattr(witnesses, "checked", False) else witnesses):
        _need(isinstance(w, (list, tuple)) and len(w) in (0, k) and all(isinstance(p, (list, tuple)) and len(p) == 2 and all(isinstance(c, str) for c in p) for p in w),
              f"states[{s}].witness must list {k} points [x, y] as number strings (or none)")
    _need(labels.shape == (num_states, num_props) and labels.dtype == bool, f"labels must be a {num_states} x {num_props} boolean matrix")
    for name, arr, top in (("edges", edges, n_vertices), ("intervals", intervals, None)):
        _need(arr.shape == (num_states, k) and arr.dtype.kind in "iu", f"{name} must give {k} integers per state")
        if arr.size:
            _need(int(arr.min()) >= 0 and (top is None or int(arr.max()) < top), f"{name} has an entry out of range (edges are 0..{n_vertices - 1})")
    _need(transitions.ndim == 2 and transitions.shape[1] == 3 and (transitions.dtype.kind in "iu" or transitions.size == 0), "transitions must be a list of [source, action, target] integer triples")
    if transitions.size:
        for col, what, top in ((0, "source state", num_states), (1, "action", num_actions), (2, "target state", num_states)):
            column = transitions[:, col]
            bad = np.flatnonzero((column < 0) | (column >= top))
            _need(bad.size == 0, f"transitions[{bad[0] if bad.size else 0}] = {transitions[bad[0]].tolist() if bad.size else ''} has {what} out of range 0..{top - 1}")


def _state_row(rec: object, s: int, k: int, index: dict, labels: np.ndarray) -> None:
    """Check the JSON record of state ``s`` and set its labels."""
    if not isinstance(rec, dict) or rec.get("id") != s:
        raise LtsFileError(f"states[{s}] must be an object with id {s}")
    for key in ("sequence", "labels", "edges", "intervals", "witness"):
        if not isinstance(rec.get(key), list):
            raise LtsFileError(f"states[{s}].{key} must be a list")
    for name in rec["labels"]:
        if not isinstance(name, str) or name not in index:
            raise LtsFileError(f"states[{s}] has the label {str(name)[:40]!r}, which is not a proposition")
        labels[s, index[name]] = True
    for key in ("edges", "intervals"):
        if len(rec[key]) != k or not all(isinstance(v, int) and not isinstance(v, bool) for v in rec[key]):
            raise LtsFileError(f"states[{s}].{key} must list {k} integers")


def json_tables(head: dict) -> tuple[dict, list, list]:
    """(arrays, sequences, witnesses) of a JSON LTS document whose header is checked; every record checked."""
    states = head.get("states")
    raw_trans = head.get("transitions")
    if not isinstance(states, list) or not isinstance(raw_trans, list):
        raise LtsFileError("\"states\" and \"transitions\" must be lists")
    props = head["propositions"]
    index = {p: i for i, p in enumerate(props)}
    k = len(head["system"]["names"])
    labels = np.zeros((len(states), len(props)), dtype=bool)
    for s, rec in enumerate(states):
        _state_row(rec, s, k, index, labels)
    if not all(isinstance(t, list) and len(t) == 3 and all(isinstance(v, int) and not isinstance(v, bool) for v in t) for t in raw_trans):
        raise LtsFileError("transitions must be a list of [source, action, target] integer triples")
    arrays = {
        "labels": labels,
        "robot_edges": np.array([rec["edges"] for rec in states], dtype=np.int64).reshape(len(states), k),
        "robot_intervals": np.array([rec["intervals"] for rec in states], dtype=np.int64).reshape(len(states), k),
        "transitions": np.array(raw_trans, dtype=np.int64).reshape(-1, 3),
    }
    for key, count in (("num_states", len(states)), ("num_transitions", len(raw_trans))):
        if key in head and head[key] != count:
            raise LtsFileError(f"{key} is {str(head[key])[:20]} but the file lists {count}; the file is truncated or edited")
    return arrays, [rec["sequence"] for rec in states], [rec["witness"] for rec in states]


def certificates_of(raw, k: int, rows: int) -> tuple | None:
    """The optional ``certificates`` field, checked for shape (ValueError when malformed)."""
    if raw is None:
        return None
    if not isinstance(raw, list) or len(raw) != rows:
        raise ValueError(f"certificates must be a list of {rows} entries, one per transition")

    def point(p, where: str) -> tuple[str, str]:
        if not (isinstance(p, list) and len(p) == 2 and all(isinstance(c, str) for c in p)):
            raise ValueError(f"{where} must be a pair of number strings")
        return (p[0], p[1])

    out = []
    for i, cert in enumerate(raw):
        if cert is None:
            out.append(None)
            continue
        if not (isinstance(cert, list) and len(cert) == 2 and isinstance(cert[0], list) and len(cert[0]) == k):
            raise ValueError(f"certificates[{i}] must be [[{k} robot points], crossing point] or null")
        out.append((tuple(point(p, f"certificates[{i}] robot") for p in cert[0]), point(cert[1], f"certificates[{i}] crossing")))
    return tuple(out)
