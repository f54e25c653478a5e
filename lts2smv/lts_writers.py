"""The LTS's JSON and NPZ writers: streamed, whole or absent, and deterministic to the byte."""
from __future__ import annotations

import io
import json
import tempfile
from pathlib import Path
from typing import Iterator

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


def _rows_chunks(rows, texts: Iterator[str]) -> Iterator[bytes]:
    """``",".join`` of the rows' JSON texts in pieces."""
    if isinstance(rows, TextRows):
        for n, chunk in enumerate(rows.joined_chunks()):
            yield chunk if not n else b"," + chunk
        return
    batch: list[str] = []
    first = True
    for text in texts:
        batch.append(text)
        if len(batch) == 10_000:
            yield (("" if first else ",") + ",".join(batch)).encode()
            batch, first = [], False
    if batch:
        yield (("" if first else ",") + ",".join(batch)).encode()


def _header_parts(lts: LTS) -> tuple[bytes, bytes]:
    """The header JSON's fixed texts before the sequences and between them and the witnesses."""
    return (_dump(_head(lts))[:-1] + ',"sequences":[').encode(), b'],"witnesses":['


def _header_chunks(lts: LTS) -> Iterator[bytes]:
    """The NPZ header's JSON text in pieces: what ``json.dumps(header)`` gives, never all at once."""
    start, middle = _header_parts(lts)
    yield start
    yield from _rows_chunks(lts.sequences, _sequence_texts(lts))
    yield middle
    yield from _rows_chunks(lts.witnesses, _witness_texts(lts))
    if lts.certificates is not None:
        yield b'],"certificates":['
        certs = lts.certificates
        for lo in range(0, len(certs), 10_000):
            texts = ",".join(_dump(_certificate_json(c)) for c in certs[lo:lo + 10_000])
            yield (("," if lo else "") + texts).encode()
    yield b"]}"


def _header_size(lts: LTS) -> int | None:
    """Length of the header JSON, if known without making it (rows that know their text lengths, no certificates)."""
    rows = (lts.sequences, lts.witnesses)
    if lts.certificates is not None or not all(isinstance(r, TextRows) and r.total is not None for r in rows):
        return None
    return sum(map(len, _header_parts(lts))) + sum(r.total() for r in rows) + len(b"]}")


def _certificate_json(cert):
    return None if cert is None else [[list(p) for p in cert[0]], list(cert[1])]


def write_npz(lts: LTS, path: Path) -> None:
    """The same content as the JSON form, as arrays (sequences and witnesses as JSON text).

    The file is what ``np.savez_compressed`` writes, but the header's JSON is streamed (through
    a temporary file unless its length is known beforehand), so it is never held in memory
    whole, and the members are compressed concurrently (``npzstream``).
    """
    from lts2smv.npzstream import write_members

    arrays = {
        "labels": lts.labels,
        "robot_edges": lts.robot_edges,
        "robot_intervals": lts.robot_intervals,
        "transitions": lts.transitions,
    }
    size = _header_size(lts)

    def write(handle) -> None:
        if size is not None:
            write_members(handle, size, _header_chunks(lts), arrays)
            return
        with tempfile.TemporaryFile(dir=Path(path).parent or ".") as tmp:
            total = 0
            for chunk in _header_chunks(lts):
                tmp.write(chunk)
                total += len(chunk)
            tmp.seek(0)
            write_members(handle, total, iter(lambda: tmp.read(16 << 20), b""), arrays)

    _atomic_write(path, write)
