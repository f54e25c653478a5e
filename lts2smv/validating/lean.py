"""Read a big NPZ LTS for validation in little memory: strings interned, certificates as an id table.

``read_lts`` decodes the whole NPZ header (sequences, witnesses and certificates) at once and keeps
every string separately: for the refined polygon (d) with three robots (780,090 states, 4.9
million certificates) that needs about 10 GB. Here the header is walked one list element at a
time (``lts.npz_parts``, the reading path ``read_lts`` uses too), every token and coordinate string is interned, and the
certificates become a ``CertificateTable``: the distinct coordinate pairs once, and an integer
array of pair ids per transition (shared by forked workers without copying). The same checks as
``read_lts`` run on shapes and indices (``lts_schema.check_header``, ``lts.lts_of_parts``).
"""
from __future__ import annotations

import zipfile
from array import array
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lts2smv.errors import InputError
from lts2smv.lts import LTS, lts_of_parts, npz_layout, npz_parts, read_lts, read_npz2



@dataclass(frozen=True)
class CertificateTable:
    """Certificates aligned with the transition rows: ``ids[i]`` = the k robots' pair ids and the
    crossing's pair id (all -1: no certificate) into ``points``."""

    points: tuple[tuple[str, str], ...]
    ids: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)

    def __getitem__(self, i: int):
        row = self.ids[i].tolist()
        if row[-1] < 0:
            return None
        pts = self.points
        return tuple(pts[j] for j in row[:-1]), pts[row[-1]]


class _Interner:
    """One object per distinct string and per distinct coordinate pair."""

    def __init__(self) -> None:
        self.strings: dict[str, str] = {}
        self.pairs: dict[tuple[str, str], int] = {}
        self.points: list[tuple[str, str]] = []

    def text(self, s: str) -> str:
        return self.strings.setdefault(s, s)

    def pair(self, p) -> tuple[str, str]:
        return self.points[self.pair_id(p)]

    def pair_id(self, p) -> int:
        if not (isinstance(p, list) and len(p) == 2 and all(isinstance(c, str) for c in p)):
            raise ValueError("a point must be a pair of number strings")
        key = (self.text(p[0]), self.text(p[1]))
        i = self.pairs.get(key)
        if i is None:
            i = self.pairs[key] = len(self.points)
            self.points.append(key)
        return i


def read_lean(path: Path | str) -> tuple[LTS, CertificateTable | None]:
    """The LTS of an NPZ file (without its certificates) and its certificate table; JSON files go
    through ``read_lts``. One InputError line on a damaged file."""
    from lts2smv.lts_schema import LtsFileError

    path = Path(path)
    if path.suffix != ".npz":
        lts = read_lts(path)
        return lts, lts.certificates
    intern = _Interner()
    sequences: list[tuple[str, ...]] = []
    witnesses: list[tuple[tuple[str, str], ...]] = []
    head: dict = {}
    flat = array("i")  # k + 1 pair ids per certificate, -1 for none

    def sequence(item, start, end) -> None:
        if not (isinstance(item, list) and all(isinstance(t, str) for t in item)):
            raise ValueError("a sequence must be a list of strings")
        sequences.append(tuple(intern.text(t) for t in item))

    def witness(item, start, end) -> None:
        if not isinstance(item, list):
            raise ValueError("a witness must be a list of points")
        witnesses.append(tuple(intern.pair(p) for p in item))

    def certificate(item, start, end) -> None:
        k = len(head["system"]["names"])
        if item is None:
            flat.extend([-1] * (k + 1))
        elif isinstance(item, list) and len(item) == 2 and isinstance(item[0], list) and len(item[0]) == k:
            flat.extend([*(intern.pair_id(p) for p in item[0]), intern.pair_id(item[1])])
        else:
            raise ValueError(f"certificates[{len(flat) // (k + 1)}] must be [[{k} robot points], crossing point] or null")

    try:
        if npz_layout(path) == 2:  # sequences and witnesses already id arrays
            _, arrays, sequences, witnesses = read_npz2(path, str(path), certificate, head)
        else:
            arrays = npz_parts(path, str(path), {"sequences": sequence, "witnesses": witness, "certificates": certificate}, head)
        k = len(head["system"]["names"])
        lts = lts_of_parts(head, arrays, sequences, witnesses, with_certificates=False)
        rows = len(arrays["transitions"])
        table = None
        if "certificates" in head:
            if head["certificates"] != rows:
                raise LtsFileError(f"certificates must be a list of {rows} entries, one per transition")
            ids = np.frombuffer(flat, dtype=np.int32).reshape(rows, k + 1).copy()
            del flat
            table = CertificateTable(tuple(intern.points), ids)
        if not np.array_equal(lts.transitions, np.asarray(arrays["transitions"]).reshape(-1, 3)):
            raise LtsFileError("the transition rows are not sorted and distinct, as lts2smv writes them")
        return lts, table
    except LtsFileError as err:
        raise InputError(f"{path}: not a readable lts2smv LTS file ({err}); rebuild it with 'lts2smv build'") from None
    except (OSError, ValueError, KeyError, TypeError, IndexError, EOFError, UnicodeDecodeError, zipfile.BadZipFile) as err:
        raise InputError(f"{path}: not a readable lts2smv LTS file ({err}); rebuild it with 'lts2smv build'") from None
