"""The labelled transition system as dense arrays, and the reading of its versioned JSON / NPZ forms
(the writers are in ``lts_writers``)."""
from __future__ import annotations

import json
import zipfile
from collections.abc import Sequence as SequenceABC
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from lts2smv.errors import InputError
from lts2smv.pages import release

SCHEMA = "lts2smv-lts/1"


def _sorted_rows(transitions) -> tuple[np.ndarray, np.ndarray | None]:
    """Rows sorted without repeats, and the index of each kept row among the given ones (None: all, in order)."""
    trans = np.asarray(transitions, dtype=np.int64).reshape(-1, 3)
    if _strictly_sorted(trans):
        return trans, None
    picked = np.arange(len(trans))
    if len(trans):
        code = _row_codes(trans)
        if code is not None:  # one stable sort of int64 codes: the lexsort's order, several times faster
            order = np.argsort(code, kind="stable")
            code = code[order]
            keep = np.concatenate(([True], code[1:] != code[:-1]))
            trans, picked = trans[order], picked[order]
        else:
            order = np.lexsort((trans[:, 2], trans[:, 1], trans[:, 0]))
            trans, picked = trans[order], picked[order]
            keep = np.ones(len(trans), dtype=bool)
            keep[1:] = np.any(trans[1:] != trans[:-1], axis=1)
        trans, picked = trans[keep], picked[keep]
    return trans, picked


def _strictly_sorted(trans: np.ndarray, chunk: int = 1 << 20) -> bool:
    """Rows in increasing lexicographic order without repeats (what a cache or file stores): no sort needed."""
    for lo in range(0, len(trans) - 1, chunk):
        block = trans[lo:lo + chunk + 1]
        d = np.diff(block, axis=0)
        release(block)
        if not np.all((d[:, 0] > 0) | ((d[:, 0] == 0) & ((d[:, 1] > 0) | ((d[:, 1] == 0) & (d[:, 2] > 0))))):
            return False
    return True


def _row_codes(trans: np.ndarray) -> np.ndarray | None:
    """(src * A + act) * D + dst per row, ordered like the rows, or None if that could overflow."""
    if trans.min() < 0:
        return None
    acts, dsts = int(trans[:, 1].max()) + 1, int(trans[:, 2].max()) + 1
    if (int(trans[:, 0].max()) + 1) * acts * dsts >= 1 << 62:
        return None
    return (trans[:, 0] * acts + trans[:, 1]) * dsts + trans[:, 2]


def _frozen(array: np.ndarray, dtype) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype)
    out.setflags(write=False)
    return out


class TextRows(SequenceABC):
    """Per-state values made when asked for, with the JSON text the writers stream.

    ``value(i)`` is the i-th value, ``text(i)`` its compact JSON (what ``json.dumps`` gives).
    ``table``, if given, holds the rows as ids into a table of texts (``lts_npz.PieceRows`` or
    ``PointRows``): what the NPZ writer stores.
    """

    checked = False  # set by a reader that checked every value's type while reading

    def __init__(self, size: int, value: Callable[[int], object], text: Callable[[int], str],
                 batch: Callable[[int, int], list[str]] | None = None, table: object = None):
        self._size, self._value, self._text, self.table = size, value, text, table
        self._batch = batch or (lambda lo, hi: [text(i) for i in range(lo, hi)])

    def __len__(self) -> int:
        return self._size

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._value(j) for j in range(*i.indices(self._size))]
        if not -self._size <= i < self._size:
            raise IndexError(i)
        return self._value(i % self._size)

    def json(self, i: int) -> str:
        return self._text(i)

    def json_range(self, lo: int, hi: int) -> list[str]:
        """``[json(i) for i in range(lo, hi)]``, computed for the whole range at once where possible."""
        return self._batch(lo, hi)

    def texts(self, step: int = 50_000) -> Iterator[str]:
        """Every row's JSON text in order, made ``step`` rows at a time."""
        for lo in range(0, self._size, step):
            yield from self._batch(lo, min(self._size, lo + step))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SequenceABC) or isinstance(other, str):
            return NotImplemented
        return len(self) == len(other) and all(x == y for x, y in zip(self, other))

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, slots=True)
class LTS:
    """States 0..N-1, actions by index, propositions as a boolean matrix, sorted transitions.

    ``transitions`` has rows ``(src, action, dst)``, sorted and without duplicates.
    ``labels[s, p]`` tells whether ``propositions[p]`` holds in state ``s``.
    ``robot_edges[s, r]`` is the 0-based clockwise edge (p_{e+1} -> p_{e+2}) robot r is on,
    ``robot_intervals[s, r]`` the index of its open interval between one-robot events.
    """

    polygon: tuple[tuple[str, str], ...]
    robots: tuple[tuple[str, str], ...]
    names: tuple[str, ...]
    policy: str
    actions: tuple[str, ...]
    propositions: tuple[str, ...]
    sequences: tuple[tuple[str, ...], ...]
    labels: np.ndarray
    robot_edges: np.ndarray
    robot_intervals: np.ndarray
    witnesses: tuple[tuple[tuple[str, str], ...], ...]
    initial: int
    transitions: np.ndarray
    # Optional, one per transition row (after sorting): (robot coordinates, crossing point) or None.
    certificates: tuple | None = None

    @staticmethod
    def sorted_rows(transitions) -> np.ndarray:
        """Transition rows as the LTS keeps them: sorted, without repeats."""
        return _sorted_rows(transitions)[0]

    def __post_init__(self) -> None:
        n = len(self.sequences)
        given = np.asarray(self.transitions).reshape(-1, 3)
        trans, picked = _sorted_rows(given)
        if self.certificates is not None:
            if len(self.certificates) != len(given):
                raise ValueError(f"{len(self.certificates)} certificates for {len(given)} transitions")
            kept = self.certificates if picked is None else (self.certificates[i] for i in picked.tolist())
            object.__setattr__(self, "certificates", tuple(kept))
        object.__setattr__(self, "transitions", _frozen(trans, np.int64))
        object.__setattr__(self, "labels", _frozen(np.asarray(self.labels).reshape(n, len(self.propositions)), bool))
        k = len(self.names)
        object.__setattr__(self, "robot_edges", _frozen(np.asarray(self.robot_edges).reshape(n, k), np.int32))
        object.__setattr__(self, "robot_intervals", _frozen(np.asarray(self.robot_intervals).reshape(n, k), np.int32))

    @property
    def num_states(self) -> int:
        return len(self.sequences)

    def holds(self, proposition: str) -> np.ndarray:
        """Boolean vector over states: where ``proposition`` holds."""
        return self.labels[:, self.propositions.index(proposition)]

    def state_labels(self, state: int) -> tuple[str, ...]:
        return tuple(p for p, v in zip(self.propositions, self.labels[state]) if v)

    def system_dict(self) -> dict:
        return {
            "polygon": [list(p) for p in self.polygon],
            "robots": [list(r) for r in self.robots],
            "names": list(self.names),
            "policy": self.policy,
        }


def _decode(raw: bytes, source: str) -> object:
    from lts2smv.jsonio import decode_json

    return decode_json(raw, source)


_NPZ_ARRAYS = ("labels", "robot_edges", "robot_intervals", "transitions")


def _check_sequence(item, s: int) -> None:
    from lts2smv.lts_schema import LtsFileError

    if not (isinstance(item, list) and all(isinstance(t, str) for t in item)):
        raise LtsFileError(f"states[{s}].sequence must be a list of strings")


def _witness_check(k: int) -> Callable[[object, int], None]:
    def check(item, s: int) -> None:
        from lts2smv.lts_schema import LtsFileError

        if not (isinstance(item, list) and len(item) in (0, k) and all(
                isinstance(p, list) and len(p) == 2 and all(isinstance(c, str) for c in p) for p in item)):
            raise LtsFileError(f"states[{s}].witness must list {k} points [x, y] as number strings (or none)")
    return check


def npz_parts(path: Path, source: str, on_item: dict, head: dict, header: bool = True) -> dict:
    """The arrays of an NPZ LTS; its header walked into ``head`` (lists to ``on_item``) and checked.

    The one way every reader opens an ``.npz`` (``read_lts`` and the validator's lean reader):
    the header text is decoded once and walked element by element, never into one big list.
    """
    from lts2smv.lts_header import header_text, walk_header
    from lts2smv.lts_schema import LtsFileError, check_header

    with np.load(path, allow_pickle=False) as data:
        for key in ("header",) + _NPZ_ARRAYS:
            if key not in data.files:
                raise LtsFileError(f"the array {key!r} is missing")
        text = header_text(data["header"])
        walk_header(text, on_item(text) if callable(on_item) else on_item, head)
        check_header(head, source, SCHEMA)
        arrays = {k: data[k] for k in _NPZ_ARRAYS}
    for key in ("sequences", "witnesses"):
        if not isinstance(head.get(key), int):
            raise LtsFileError(f"the header has no list {key!r}")
    return arrays


def _npz_prefix(path: Path) -> tuple[dict | None, bool]:
    """The header's small fields and whether it holds certificates, from one streaming pass."""
    from lts2smv.lts_header import header_prefix

    with zipfile.ZipFile(path) as zf:
        if "header.npy" not in zf.namelist():
            return None, True
        with zf.open("header.npy") as member:
            version = np.lib.format.read_magic(member)
            readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
            if version not in readers:
                return None, True
            readers[version](member)
            return header_prefix(member)


def _read_npz_deferred(path: Path, source: str):
    """(header, arrays, sequences, witnesses) with sequences and witnesses read on first use.

    The arrays and the small header fields are read and checked now; the header's lists are
    walked (and checked, one InputError line if damaged) only when a value or text is asked
    for, so a checker that needs only the arrays never decodes them. None when the header is
    not laid out as lts2smv writes it, or holds certificates (read then at once).
    """
    from lts2smv.lts_header import Deferred
    from lts2smv.lts_schema import LtsFileError, check_header

    head, certificates = _npz_prefix(path)
    if head is None or certificates:
        return None
    check_header(head, source, SCHEMA)
    with np.load(path, allow_pickle=False) as data:
        for key in _NPZ_ARRAYS:
            if key not in data.files:
                raise LtsFileError(f"the array {key!r} is missing")
        arrays = {k: data[k] for k in _NPZ_ARRAYS}
    n = len(arrays["labels"])
    head["sequences"] = head["witnesses"] = n

    def walk():
        try:
            _, _, seqs, wits = _read_npz(path, source)
        except LtsFileError as err:
            raise InputError(f"{path}: not a readable lts2smv LTS file ({err}); rebuild it with 'lts2smv build'") from None
        except (OSError, ValueError, KeyError, TypeError, IndexError, EOFError, zipfile.BadZipFile) as err:
            raise InputError(f"{path}: not a readable lts2smv LTS file ({type(err).__name__}: {str(err)[:100]}); "
                             f"rebuild it with 'lts2smv build'") from None
        if len(seqs) != n or len(wits) != n:
            raise InputError(f"{path}: not a readable lts2smv LTS file (sequences and witnesses must have one entry per "
                             f"state); rebuild it with 'lts2smv build'")
        return seqs, wits

    full = Deferred(walk)

    def rows(which: int) -> TextRows:
        out = TextRows(n, lambda i: full.get()[which][i], lambda i: full.get()[which].json(i),
                       lambda lo, hi: full.get()[which].json_range(lo, hi))
        out.checked = True
        return out

    return head, arrays, rows(0), rows(1)


def _read_npz(path: Path, source: str) -> tuple[dict, dict, object, object]:
    """(header, arrays, sequences, witnesses) of an NPZ file, its header checked; sequences and
    witnesses stay text (``LazyRows``), decoded when asked, each checked once while read."""
    from lts2smv.lts_header import LazyRows, Spans

    head: dict = {}
    certificates: list = []
    late: list = []  # witnesses met before the system block (not as lts2smv writes): checked afterwards

    def check_witness(item, s: int) -> None:
        system = head.get("system")
        if isinstance(system, dict) and isinstance(system.get("names"), list):
            _witness_check(len(system["names"]))(item, s)
        else:
            late.append(s)

    seq, wit = Spans(_check_sequence), Spans(check_witness)
    kept: dict = {}

    def items(text: str) -> dict:
        kept["text"] = text
        return {"sequences": seq.record, "witnesses": wit.record,
                "certificates": lambda item, start, end: certificates.append(item)}

    arrays = npz_parts(path, source, items, head)
    if "certificates" in head:
        head["certificates"] = certificates
    text = kept.pop("text")
    seqs = LazyRows(text, seq, tuple)
    wits = LazyRows(text, wit, lambda w: tuple(tuple(p) for p in w))
    check = _witness_check(len(head["system"]["names"]))
    for s in late:
        check(json.loads(text[wits.starts[s]:wits.ends[s]]), s)
    sequences = TextRows(len(seqs), seqs.value, seqs.json, seqs.batch)
    witnesses = TextRows(len(wits), wits.value, wits.json, wits.batch)
    sequences.checked = witnesses.checked = True
    return head, arrays, sequences, witnesses


def npz_layout(path: Path) -> int:
    """2 for the layout of ``lts_npz`` (any of its id tables present), 1 for the JSON-text header of schema 1."""
    from lts2smv.lts_npz import TABLE_ARRAYS

    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
    return 2 if any(t + ".npy" in names for t in TABLE_ARRAYS) else 1


def read_npz2(path: Path, source: str, on_certificate: Callable | None = None, head: dict | None = None
              ) -> tuple[dict, dict, TextRows, TextRows]:
    """(header, arrays, sequences, witnesses) of a layout-2 NPZ file, every table checked
    (``lts_npz.read_parts``; certificates to ``on_certificate`` one at a time, else kept)."""
    from lts2smv.lts_npz import read_parts

    head, arrays, seq, wit = read_parts(path, source, _NPZ_ARRAYS, on_certificate, head)
    sequences = TextRows(len(seq), seq.value, seq.text, seq.texts, table=seq)
    witnesses = TextRows(len(wit), wit.value, wit.text, wit.texts, table=wit)
    sequences.checked = witnesses.checked = True
    return head, arrays, sequences, witnesses


def _read_json(path: Path, source: str) -> tuple[dict, dict, list, list]:
    """(header, arrays, sequences, witnesses) of a JSON file, its header and state records checked."""
    from lts2smv.lts_schema import check_header, json_tables

    head = _decode(path.read_bytes(), source)
    check_header(head, source, SCHEMA)
    return (head, *json_tables(head))


def lts_of_parts(head: dict, arrays: dict, sequences: list, witnesses: list, with_certificates: bool = True) -> LTS:
    """The LTS of a read file, after checking every shape and index (shared by every reader)."""
    from lts2smv.lts_schema import LtsFileError, certificates_of, check_arrays

    system = head["system"]
    check_arrays(len(sequences), len(system["names"]), len(system["polygon"]), len(head["actions"]), len(head["propositions"]),
                 head["initial"], arrays["labels"], arrays["robot_edges"], arrays["robot_intervals"], arrays["transitions"],
                 sequences, witnesses)
    for key in ("robot_edges", "robot_intervals"):
        if arrays[key].size and int(arrays[key].max()) > np.iinfo(np.int32).max:
            raise LtsFileError(f"{key} has an entry out of range")
    return LTS(
        polygon=tuple(tuple(p) for p in system["polygon"]),
        robots=tuple(tuple(r) for r in system["robots"]),
        names=tuple(system["names"]),
        policy=system["policy"],
        actions=tuple(head["actions"]),
        propositions=tuple(head["propositions"]),
        sequences=sequences if isinstance(sequences, TextRows) else tuple(tuple(q) for q in sequences),
        witnesses=witnesses if isinstance(witnesses, TextRows) else tuple(tuple(tuple(p) for p in w) for w in witnesses),
        initial=int(head["initial"]),
        certificates=certificates_of(head.get("certificates"), len(system["names"]), len(arrays["transitions"]))
        if with_certificates else None,
        **arrays,
    )


def read_lts(path: Path | str, lazy: bool = True) -> LTS:
    """Read and validate an LTS written by ``write_json`` or ``write_npz`` (the one LTS loader).

    A layout-2 ``.npz`` keeps its sequences and witnesses as id arrays (``lts_npz``); a schema-1
    one's JSON texts are read when first used (``lazy``, the default), or now; either way their
    text is kept once, never as lists of Python strings.

    Checks the schema, the system block, names, shapes and every index, so that a damaged or
    hand-edited file is one InputError line, never a wrong model or a crash later."""
    from lts2smv.lts_schema import LtsFileError

    path = Path(path)
    source = str(path)
    try:
        if path.suffix == ".npz" and npz_layout(path) == 2:
            return lts_of_parts(*read_npz2(path, source))
        if path.suffix == ".npz":
            parts = _read_npz_deferred(path, source) if lazy else None
            return lts_of_parts(*(parts or _read_npz(path, source)))
        return lts_of_parts(*_read_json(path, source))
    except LtsFileError as err:
        raise InputError(f"{path}: not a readable lts2smv LTS file ({err}); rebuild it with 'lts2smv build'") from None
    except (OSError, ValueError, KeyError, TypeError, IndexError, EOFError, zipfile.BadZipFile) as err:
        raise InputError(f"{path}: not a readable lts2smv LTS file ({type(err).__name__}: {str(err)[:100]}); rebuild it with 'lts2smv build'") from None
