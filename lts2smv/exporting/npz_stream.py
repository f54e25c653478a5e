"""An ``.npz`` LTS whose arrays are read a block of rows at a time, for the exports that stream.

``np.load`` inflates a member whole: 24 bytes per transition (about 17 GB for polygon (d) with four
robots). Here each array member is inflated forward only, as the PRISM explicit writer asks for
consecutive blocks, so the export holds one block per array plus one byte per state. A first
pass over the transitions checks what ``read_lts`` checks (ranges) and that the rows are sorted
without repeats, as lts2smv writes them; a file whose rows are not is read whole by ``read_lts``
(which sorts them), so the export is the same either way.
"""
from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lts2smv.errors import InputError

BLOCK = 1 << 20  # rows per block of the checking pass


class Member:
    """One array of the archive, sliced forward in rows (a slice behind the last restarts the member)."""

    def __init__(self, path: Path, name: str):
        self.path, self.name = path, name
        self._open()
        self.shape = self._shape

    def _open(self) -> None:
        self._zip = zipfile.ZipFile(self.path)
        self._file = self._zip.open(f"{self.name}.npy")
        readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
        version = np.lib.format.read_magic(self._file)
        if version not in readers:
            raise ValueError(f"{self.name} has .npy version {version}")
        shape, fortran, dtype = readers[version](self._file)
        if fortran or dtype.hasobject:
            raise ValueError(f"{self.name} is not a C-ordered plain array")
        self._shape, self.dtype = shape, dtype
        self._row = int(np.prod(shape[1:], dtype=np.int64)) * dtype.itemsize
        self._at = 0

    def __len__(self) -> int:
        return self.shape[0] if self.shape else 0

    def __getitem__(self, part: slice) -> np.ndarray:
        lo, hi, _ = part.indices(len(self))
        hi = max(lo, hi)
        if lo < self._at:
            self.close()
            self._open()
        if lo > self._at:
            self._read(lo - self._at)
        return self._read(hi - lo)

    def _read(self, rows: int) -> np.ndarray:
        raw = self._file.read(rows * self._row)
        if len(raw) != rows * self._row:
            raise EOFError(f"{self.name} ends early")
        self._at += rows
        return np.frombuffer(raw, dtype=self.dtype).reshape((rows, *self.shape[1:]))

    def close(self) -> None:
        self._file.close()
        self._zip.close()


@dataclass
class StreamedLTS:
    """The fields of an LTS that the streaming exports read; the arrays are ``Member``s."""

    names: tuple
    actions: tuple
    propositions: tuple
    initial: int
    labels: Member
    robot_edges: Member
    robot_intervals: Member
    transitions: Member

    @property
    def num_states(self) -> int:
        return len(self.labels)


def streamed_lts(path: Path) -> StreamedLTS | None:
    """The LTS of an ``.npz`` file, arrays streamed; None when it must be read whole (``read_lts``)."""
    from lts2smv.lts_schema import LtsFileError, check_header

    try:
        head = _small_header(path)
        if head is None:
            return None
        system = head["system"]
        arrays = {name: Member(path, name) for name in ("labels", "robot_edges", "robot_intervals", "transitions")}
        lts = StreamedLTS(tuple(system["names"]), tuple(head["actions"]), tuple(head["propositions"]), int(head["initial"]),
                          **arrays)
        return lts if _checked(lts, len(system["polygon"])) else None
    except LtsFileError as err:
        raise InputError(f"{path}: not a readable lts2smv LTS file ({err}); rebuild it with 'lts2smv build'") from None
    except (OSError, ValueError, KeyError, TypeError, IndexError, EOFError, zipfile.BadZipFile) as err:
        raise InputError(f"{path}: not a readable lts2smv LTS file ({type(err).__name__}: {str(err)[:100]}); "
                         f"rebuild it with 'lts2smv build'") from None


def _small_header(path: Path) -> dict | None:
    """The header's fields other than the sequences, witnesses and certificates, checked; None when
    only a whole read can give them (a schema-1 header that holds certificates)."""
    from lts2smv.lts import SCHEMA, _npz_prefix, npz_layout
    from lts2smv.lts_header import header_text, walk_header
    from lts2smv.lts_npz import SCHEMA_NPZ
    from lts2smv.lts_schema import check_header

    if npz_layout(path) == 2:  # a small header: pieces, points, and the certificates skipped one at a time
        with np.load(path, allow_pickle=False) as data:
            head = walk_header(header_text(data["header"]), {"certificates": lambda item, start, end: None}, {})
        check_header(head, str(path), SCHEMA_NPZ)
        return head
    head, certificates = _npz_prefix(path)
    if head is None or certificates:
        return None
    check_header(head, str(path), SCHEMA)
    return head


def _checked(lts: StreamedLTS, n_vertices: int) -> bool:
    """Shapes and ranges, block by block; False when the transitions are not sorted without repeats."""
    from lts2smv.lts_schema import LtsFileError

    n, k = lts.num_states, len(lts.names)
    if n < 1 or not 0 <= lts.initial < n:
        raise LtsFileError(f"initial state {lts.initial} is not one of the {n} states")
    if lts.labels.shape != (n, len(lts.propositions)) or lts.labels.dtype != bool:
        raise LtsFileError(f"labels must be a {n} x {len(lts.propositions)} boolean matrix")
    for name, top in (("robot_edges", n_vertices), ("robot_intervals", np.iinfo(np.int32).max + 1)):
        member = getattr(lts, name)
        if member.shape != (n, k) or member.dtype.kind not in "iu":
            raise LtsFileError(f"{name} must give {k} integers per state")
        for lo in range(0, n, BLOCK):
            part = member[lo:lo + BLOCK]
            if part.size and (int(part.min()) < 0 or int(part.max()) >= top):
                raise LtsFileError(f"{name} has an entry out of range")
    trans = lts.transitions
    if len(trans.shape) != 2 or trans.shape[1] != 3 or trans.dtype.kind not in "iu":
        raise LtsFileError("transitions must be a list of [source, action, target] integer triples")
    last = None
    for lo in range(0, len(trans), BLOCK):
        part = np.asarray(trans[lo:lo + BLOCK], dtype=np.int64)
        for col, what, top in ((0, "source state", n), (1, "action", len(lts.actions)), (2, "target state", n)):
            bad = np.flatnonzero((part[:, col] < 0) | (part[:, col] >= top))
            if bad.size:
                raise LtsFileError(f"transitions[{lo + bad[0]}] = {part[bad[0]].tolist()} has {what} out of range 0..{top - 1}")
        rows = part if last is None else np.concatenate([last, part])
        step = np.diff(rows, axis=0)
        first = np.where(step[:, 0] != 0, step[:, 0], np.where(step[:, 1] != 0, step[:, 1], step[:, 2]))
        if (first <= 0).any():
            return False
        last = part[-1:]
    return True
