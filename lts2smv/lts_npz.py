"""The NPZ LTS layout 2: sequences as runs of ids into a table of text pieces, witnesses as point ids.

A state's sequence text is the concatenation of a few pieces (``[`` and runs of fixed tokens, a
gap's movers, ``]``) out of a table of a few thousand; a witness is one point per robot out of a
table of distinct points. So the file holds the two tables once (in the small JSON header) and
per state int32 ids (``sequence_ids`` with int64 ``sequence_offsets``, ``witness_ids`` k per
state, -1 for none): about 40 bytes per state instead of the 800 of the texts. Every table and
array is checked when read, so a damaged file is one error, and the texts are what the JSON
form holds, byte for byte.
"""
from __future__ import annotations

import json
from json.decoder import scanstring

import numpy as np

from lts2smv.lts_schema import LtsFileError

SCHEMA_NPZ = "lts2smv-lts/2"
TABLE_ARRAYS = ("sequence_ids", "sequence_offsets", "witness_ids")
_OPEN, _FIRST, _VALUE, _COMMA, _CLOSED, _BAD = range(6)


def _dump(obj) -> str:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=True)


class PieceRows:
    """Texts as runs of ids into ``pieces``: text i joins pieces[flat[offsets[i]:offsets[i + 1]]]."""

    def __init__(self, pieces: list[str], flat: np.ndarray, offsets: np.ndarray):
        self.texts_table = list(pieces)
        self.pieces = np.empty(len(pieces), dtype=object)
        self.pieces[:] = [p.encode("ascii") for p in pieces]
        self.flat, self.offsets = flat, offsets

    @classmethod
    def of_matrix(cls, pieces: list[str], ids: np.ndarray) -> "PieceRows":
        """From one row of ids per state, piece 0 (which must be "") dropped."""
        keep = ids != 0
        offsets = np.zeros(len(ids) + 1, np.int64)
        np.cumsum(keep.sum(axis=1), out=offsets[1:])
        return cls(pieces, ids[keep].astype(np.int32), offsets)

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def text(self, i: int) -> str:
        return b"".join(self.pieces[self.flat[self.offsets[i]:self.offsets[i + 1]]].tolist()).decode("ascii")

    def texts(self, lo: int, hi: int) -> list[str]:
        return [self.text(i) for i in range(lo, hi)]

    def value(self, i: int) -> tuple[str, ...]:
        return tuple(json.loads(self.text(i)))


class PointRows:
    """Witness texts as point ids: row i lists one id into ``points`` (compact JSON) per robot, or -1s."""

    def __init__(self, points: list[str], ids: np.ndarray):
        self.points, self.ids = points, ids
        self._values = [tuple(json.loads(p)) for p in points]

    def __len__(self) -> int:
        return len(self.ids)

    def text(self, i: int) -> str:
        row = self.ids[i].tolist()
        return "[]" if not row or row[0] < 0 else "[" + ",".join(self.points[j] for j in row) + "]"

    def texts(self, lo: int, hi: int) -> list[str]:
        pts = self.points
        return ["[]" if not row or row[0] < 0 else "[" + ",".join([pts[j] for j in row]) + "]"
                for row in self.ids[lo:hi].tolist()]

    def value(self, i: int) -> tuple[tuple[str, str], ...]:
        row = self.ids[i].tolist()
        return () if not row or row[0] < 0 else tuple(self._values[j] for j in row)


def canonical_points(codes, text_of, out: np.ndarray | None = None, chunk: int = 1 << 20) -> PointRows:
    """Point ids numbered by first appearance (row by row) of the texts ``text_of(code)`` of ``codes``
    (n x k non-negative ints, sliced ``chunk`` rows at a time); the ids go to ``out`` (int32, n x k) if given.

    Each code's id is kept in a table indexed by the code (codes are interval x parameter number, a
    few million at most), so a block is one gather; only codes met for the first time reach Python.
    """
    n = len(codes)
    number: dict[str, int] = {}
    table = np.zeros(0, np.int32)
    for lo in range(0, n, chunk):
        block = np.asarray(codes[lo:lo + chunk])
        if out is None:
            out = np.empty((n, block.shape[1]), np.int32)
        flat = block.reshape(-1)
        if len(flat) and int(flat.max()) >= len(table):
            table = np.concatenate((table, np.full(int(flat.max()) + 1 - len(table), -1, np.int32)))
        ids = table[flat]
        new = np.flatnonzero(ids < 0)
        if len(new):
            fresh, first = np.unique(flat[new], return_index=True)
            for c in fresh[np.argsort(first, kind="stable")].tolist():
                table[c] = number.setdefault(text_of(c), len(number))
            ids = table[flat]
        out[lo:lo + len(block)] = ids.reshape(block.shape)
    return PointRows(list(number), out if out is not None else np.zeros((0, 0), np.int32))


def sequence_table(rows) -> PieceRows:
    """The rows' piece table: their own (``rows.table``) or one piece per token."""
    table = getattr(rows, "table", None)
    if isinstance(table, PieceRows):
        return table
    ids: dict[str, int] = {}
    flat: list[int] = []
    offsets = np.zeros(len(rows) + 1, np.int64)
    for s, seq in enumerate(rows):
        parts = ["[" + _dump(t) if not j else "," + _dump(t) for j, t in enumerate(seq)] + (["]"] if seq else ["[]"])
        flat.extend(ids.setdefault(p, len(ids)) for p in parts)
        offsets[s + 1] = len(flat)
    return PieceRows(list(ids), np.array(flat, np.int32), offsets)


def witness_table(rows, k: int) -> PointRows:
    """The rows' point table: their own (``rows.table``) or numbered by first appearance."""
    table = getattr(rows, "table", None)
    if isinstance(table, PointRows):
        return table
    number: dict[str, int] = {}
    ids = np.full((len(rows), k), -1, np.int32)
    for s, w in enumerate(rows):
        if w:
            ids[s] = [number.setdefault(_dump(list(p)), len(number)) for p in w]
    return PointRows(list(number), ids)


def header_text(head: dict, seq: PieceRows, wit: PointRows, certificates: list[str] | None) -> bytes:
    """The header JSON: the small fields, the piece and point tables, the certificates if any."""
    parts = [_dump(head)[:-1], ',"sequence_pieces":', _dump(seq.texts_table), ',"witness_points":[', ",".join(wit.points), "]"]
    if certificates is not None:
        parts += [',"certificates":[', ",".join(certificates), "]"]
    return ("".join(parts) + "}").encode("ascii")


def _need(cond: bool, message: str) -> None:
    if not cond:
        raise LtsFileError(message)


def _move(piece: str, state: int) -> int:
    """Where the recogniser of a compact JSON list of strings goes from ``state`` on reading ``piece``."""
    i = 0
    while i < len(piece) and state != _BAD:
        c = piece[i]
        if state == _OPEN and c == "[":
            state, i = _FIRST, i + 1
        elif state in (_FIRST, _COMMA) and c == '"':
            try:
                value, end = scanstring(piece, i + 1)
            except ValueError:
                return _BAD
            state = _VALUE if _dump(value) == piece[i:end] else _BAD
            i = end
        elif state == _VALUE and c == ",":
            state, i = _COMMA, i + 1
        elif state in (_FIRST, _VALUE) and c == "]":
            state, i = _CLOSED, i + 1
        else:
            return _BAD
    return state


def _array(data, name: str, kind: str, ndim: int) -> np.ndarray:
    _need(name + ".npy" in data.files or name in data.files, f"the array {name!r} is missing")
    arr = data[name]
    _need(arr.dtype.kind == kind and arr.ndim == ndim, f"{name} must be a {ndim}-d {'integer' if kind == 'i' else kind} array")
    return arr


def read_parts(path, source: str, arrays: tuple[str, ...], on_certificate=None, head: dict | None = None
               ) -> tuple[dict, dict, PieceRows, PointRows]:
    """(header, the named arrays, sequences, witnesses) of a layout-2 file, every table checked; the
    certificates, if any, go to ``on_certificate(item, start, end)`` one at a time (the header
    read so far in ``head``), else kept."""
    from lts2smv.lts_header import header_text, walk_header
    from lts2smv.lts_schema import check_header

    head = {} if head is None else head
    certificates: list = []
    with np.load(path, allow_pickle=False) as data:
        for key in ("header",) + arrays:
            _need(key in data.files, f"the array {key!r} is missing")
        keep = on_certificate or (lambda item, start, end: certificates.append(item))
        walk_header(header_text(data["header"]), {"certificates": keep}, head)
        check_header(head, source, SCHEMA_NPZ)
        out = {k: data[k] for k in arrays}
        seq, wit = read_tables(head, data, len(head["system"]["names"]))
    _need(head.get("num_states") == len(seq) and head.get("num_transitions") == len(out["transitions"]),
          "num_states and num_transitions must count the states and transition rows")
    if "certificates" in head and on_certificate is None:
        head["certificates"] = certificates
    return head, out, seq, wit


def read_tables(head: dict, data, k: int) -> tuple[PieceRows, PointRows]:
    """The sequence and witness tables of a layout-2 file (its decoded header and open ``np.load``), checked."""
    pieces, points = head.get("sequence_pieces"), head.get("witness_points")
    _need(isinstance(pieces, list) and all(isinstance(p, str) and p.isascii() for p in pieces), "sequence_pieces must be a list of strings")
    _need(isinstance(points, list) and all(isinstance(p, list) and len(p) == 2 and all(isinstance(c, str) for c in p) for p in points),
          "witness_points must be a list of [x, y] number strings")
    flat, offsets, wids = (_array(data, n, "i", d) for n, d in zip(TABLE_ARRAYS, (1, 1, 2)))
    _need(flat.dtype == np.int32 and wids.dtype == np.int32 and offsets.dtype == np.int64, "sequence_ids and witness_ids must be int32, sequence_offsets int64")
    n = len(offsets) - 1
    _need(n >= 0 and offsets[0] == 0 and offsets[-1] == len(flat), "sequence_offsets must run from 0 to the length of sequence_ids")
    bad = np.flatnonzero(np.diff(offsets) < 0)
    _need(not bad.size, f"sequence_offsets decrease at state {bad[0] if bad.size else 0}")
    bad = np.flatnonzero((flat < 0) | (flat >= len(pieces)))
    _need(not bad.size, f"sequence_ids[{bad[0] if bad.size else 0}] is not a piece id 0..{len(pieces) - 1}")
    _check_sequences(pieces, flat, offsets)
    _need(wids.shape == (n, k), f"witness_ids must give {k} point ids for each of the {n} states")
    none = wids < 0
    bad = np.flatnonzero((none.any(axis=1) & ~none.all(axis=1)) | (wids >= len(points)).any(axis=1) | (wids < -1).any(axis=1))
    _need(not bad.size, f"states[{bad[0] if bad.size else 0}].witness must list {k} points [x, y] as number strings (or none)")
    return PieceRows(pieces, flat, offsets), PointRows([_dump(p) for p in points], wids)


def _check_sequences(pieces: list[str], flat: np.ndarray, offsets: np.ndarray) -> None:
    """Every state's joined pieces are a compact JSON list of strings (the pieces' moves composed, column by column)."""
    moves = np.full((len(pieces), _BAD + 1), _BAD, np.int8)
    for p, piece in enumerate(pieces):
        moves[p, :_CLOSED + 1] = [_move(piece, s) for s in range(_CLOSED + 1)]
    lengths = np.diff(offsets)
    state = np.zeros(len(lengths), np.int8)
    for j in range(int(lengths.max()) if len(lengths) else 0):
        rows = np.flatnonzero(lengths > j)
        state[rows] = moves[flat[offsets[rows] + j], state[rows]]
    bad = np.flatnonzero(state != _CLOSED)
    _need(not bad.size, f"states[{bad[0] if bad.size else 0}].sequence must be a list of strings")
