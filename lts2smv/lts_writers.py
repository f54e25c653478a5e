"""The LTS's JSON and NPZ writers: streamed, whole or absent, and deterministic to the byte."""
from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Iterator

import numpy as np

from lts2smv.lts import LTS, SCHEMA, TextRows
from lts2smv.outputs import atomic_write


def _dump(obj) -> str:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=True)


def _sequence_texts(lts: "LTS") -> Iterator[str]:
    rows = lts.sequences
    if isinstance(rows, TextRows):
        return rows.texts()
    return (_dump(list(q)) for q in rows)


def _witness_texts(lts: "LTS") -> Iterator[str]:
    rows = lts.witnesses
    if isinstance(rows, TextRows):
        return rows.texts()
    return (_dump([list(p) for p in w]) for w in rows)


def _state_record(lts: LTS, s: int) -> dict:
    return {
        "id": s,
        "sequence": list(lts.sequences[s]),
        "labels": list(lts.state_labels(s)),
        "edges": [int(e) for e in lts.robot_edges[s]],
        "intervals": [int(i) for i in lts.robot_intervals[s]],
        "witness": [list(p) for p in lts.witnesses[s]],
    }


def _atomic_write(path: Path, write) -> None:
    """Write through a temporary file in the same folder, so no half-written output remains."""
    atomic_write(path, write)


def _state_lines(lts: LTS) -> Iterator[str]:
    """The JSON record of each state, as ``_state_record`` dumps it (cached label and index texts)."""
    label_text: dict[bytes, str] = {}
    ints_text: dict[tuple, str] = {}
    labels, edges, intervals = lts.labels, lts.robot_edges, lts.robot_intervals
    for s, (seq, wit) in enumerate(zip(_sequence_texts(lts), _witness_texts(lts))):
        row = labels[s].tobytes()
        lab = label_text.get(row)
        if lab is None:
            lab = label_text[row] = _dump(list(lts.state_labels(s)))
        e, i = tuple(edges[s].tolist()), tuple(intervals[s].tolist())
        et = ints_text.get(e)
        if et is None:
            et = ints_text[e] = _dump(list(e))
        it = ints_text.get(i)
        if it is None:
            it = ints_text[i] = _dump(list(i))
        yield f'{{"id":{s},"sequence":{seq},"labels":{lab},"edges":{et},"intervals":{it},"witness":{wit}}}'


def _head(lts: LTS) -> dict:
    """The fields every LTS file starts with, in their order."""
    return {
        "schema": SCHEMA,
        "system": lts.system_dict(),
        "actions": list(lts.actions),
        "propositions": list(lts.propositions),
        "initial": lts.initial,
    }


def write_json(lts: LTS, path: Path) -> None:
    """Write the LTS in the documented JSON schema, one state or transition per line."""

    def write(handle: io.BufferedWriter) -> None:
        head = {**_head(lts), "num_states": lts.num_states, "num_transitions": int(len(lts.transitions))}
        handle.write(_dump(head)[:-1].encode() + b',\n"states":[\n')
        n = lts.num_states
        batch: list[str] = []
        for s, line in enumerate(_state_lines(lts)):
            batch.append(line)
            if len(batch) == 10_000 or s + 1 == n:
                handle.write((",\n".join(batch) + (",\n" if s + 1 < n else "\n")).encode())
                batch = []
        handle.write(b'],\n"transitions":[\n')
        rows = lts.transitions
        for lo in range(0, len(rows), 200_000):
            chunk = rows[lo : lo + 200_000].tolist()
            text = ",\n".join(f"[{a},{b},{c}]" for a, b, c in chunk)
            handle.write((text + (",\n" if lo + len(chunk) < len(rows) else "\n")).encode())
        if lts.certificates is not None:
            handle.write(b'],\n"certificates":[\n')
            certs = lts.certificates
            for i, cert in enumerate(certs):
                handle.write(_dump(_certificate_json(cert)).encode())
                handle.write(b",\n" if i + 1 < len(certs) else b"\n")
        handle.write(b"]}\n")

    _atomic_write(path, write)


def _certificate_json(cert):
    return None if cert is None else [[list(p) for p in cert[0]], list(cert[1])]


def write_npz(lts: LTS, path: Path) -> None:
    """The same content as the JSON form, as arrays: layout 2 (``lts_npz``), members deflated in threads.

    Sequences and witnesses are ids into tables of text pieces and points (the build's own
    tables, or made here), transitions int32 when every entry fits.
    """
    from lts2smv.lts_npz import SCHEMA_NPZ, header_text, sequence_table, witness_table
    from lts2smv.npzstream import Converted, write_members

    seq, wit = sequence_table(lts.sequences), witness_table(lts.witnesses, len(lts.names))
    head = {**_head(lts), "schema": SCHEMA_NPZ, "num_states": lts.num_states, "num_transitions": int(len(lts.transitions))}
    certs = None if lts.certificates is None else [_dump(_certificate_json(c)) for c in lts.certificates]
    small = max(lts.num_states, len(lts.actions)) <= np.iinfo(np.int32).max
    members = {
        "header": np.frombuffer(header_text(head, seq, wit, certs), np.uint8),
        "labels": lts.labels,
        "robot_edges": lts.robot_edges,
        "robot_intervals": lts.robot_intervals,
        "transitions": Converted(lts.transitions, np.int32) if small else lts.transitions,
        "sequence_ids": seq.flat,
        "sequence_offsets": seq.offsets,
        "witness_ids": wit.ids,
    }
    _atomic_write(path, lambda handle: write_members(handle, members))
