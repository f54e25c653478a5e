"""Shard files of a sharded build: one shard's walked states, witnesses and robot-0 moves, checksummed.

A shard file (``shard-NNNN.npz``, uncompressed) holds

- ``keys``: int64, one row per walked state in first-occurrence order (the key's integers);
- ``witness``: int64, per state the index of each robot's parameter in ``values``;
- ``values``: the distinct parameters as ASCII lines ``numerator/denominator type`` (exact);
- ``rows``: int64 (src, act, dst) in local ids, sorted and without repeats (the walks record a move many times);
- ``labels``, ``unsure``, ``why`` (optional, made on the worker): the label rows of the walked
  states (as ``label_matrix`` gives them), the local ids of the states whose covering is unsure
  and, per such state, its first triple of windows as (robot, pivot) pairs (-1 padded);
- ``meta``: JSON with the build id, the shard's number and intervals, the counts and the
  SHA-256 of the four walk arrays (shapes included) and of the label arrays, so a truncated or
  altered file is detected.

Files are written to a temporary name and renamed, so a killed worker leaves no half file
under the shard's name.
"""
from __future__ import annotations

import hashlib
import json
import os
import zipfile
from dataclasses import dataclass
from fractions import Fraction
from itertools import chain
from pathlib import Path
from typing import Sequence

import numpy as np
from gmpy2 import mpq

Number = Fraction | type(mpq())

FORMAT = 1
ARRAYS = ("keys", "witness", "values", "rows")
LABEL_ARRAYS = ("labels", "unsure", "why")


class ShardFileError(Exception):
    """A shard file is missing, unreadable, from another build or fails its counts or checksum."""


@dataclass(frozen=True)
class ShardData:
    """One shard's walked states (keys, witnesses) and its robot-0 rows in local ids."""

    keys: np.ndarray
    witness: np.ndarray
    values: tuple[Number, ...]
    rows: np.ndarray
    labels: np.ndarray | None = None
    unsure: np.ndarray | None = None
    why: np.ndarray | None = None


def shard_name(i: int) -> str:
    return f"shard-{i:04d}.npz"


def checksum(arrays: dict[str, np.ndarray], names: Sequence[str] = ARRAYS) -> str:
    """SHA-256 over the arrays in a fixed order, each preceded by its dtype and shape."""
    h = hashlib.sha256()
    for name in names:
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


_TAGS = {mpq: "q", Fraction: "f"}
_TYPES = {tag: kind for kind, tag in _TAGS.items()}


def encode_values(values: Sequence[Number]) -> np.ndarray:
    """Exact parameters as ASCII bytes, one ``numerator/denominator type`` line each (q: mpq, f: Fraction)."""
    text = "".join(f"{v.numerator}/{v.denominator} {_TAGS[type(v)]}\n" for v in values)
    return np.frombuffer(text.encode("ascii"), dtype=np.uint8)


def decode_values(raw: np.ndarray) -> tuple[Number, ...]:
    lines = raw.tobytes().decode("ascii").split("\n")[:-1]
    out = []
    for line in lines:
        ratio, tag = line.split(" ")
        n, d = ratio.split("/")
        out.append(_TYPES[tag](int(n), int(d)))
    return tuple(out)


def payload(space, k: int) -> ShardData:
    """The walked part of a shard's Space as arrays (witnesses by index into distinct values,
    numbered by first appearance; keyed by type too when types mix: mpq(1, 2) == Fraction(1, 2))."""
    n = len(space.keys)
    keys = space.key_matrix().reshape(n, k + k * (k - 1) // 2)
    flat = list(chain.from_iterable(space.witness))
    kinds = set(map(type, flat))
    strange = kinds - set(_TAGS)
    if strange:
        raise TypeError(f"witness parameter of type {next(iter(strange)).__name__} is neither an mpq nor a Fraction")
    if len(kinds) > 1:
        flat = list(zip(map(type, flat), flat))
    distinct = list(dict.fromkeys(flat))
    number = dict(zip(distinct, range(len(distinct))))
    witness = np.fromiter(map(number.__getitem__, flat), dtype=np.int64, count=len(flat)).reshape(n, k)
    values = tuple(v for _, v in distinct) if len(kinds) > 1 else tuple(distinct)
    return ShardData(keys, witness, values, space.walked_rows())


def add_states(space, data: ShardData, name: str) -> None:
    """Add a shard's states to ``space`` in the file's order, with their witnesses; every one must be
    new (else ShardFileError naming the shard ``name``: never a silently smaller space)."""
    values = list(data.values)
    columns = (map(values.__getitem__, column) for column in data.witness.T.tolist())
    try:
        space.extend(data.keys, list(zip(*columns)))
    except ValueError as err:
        raise ShardFileError(f"{name} repeats states or holds a malformed key ({err})") from None


def write_shard(path: Path, data: ShardData, meta: dict) -> dict:
    """Write one shard file atomically; the meta written (with counts and checksum)."""
    arrays = {"keys": data.keys, "witness": data.witness, "values": encode_values(data.values), "rows": data.rows}
    meta = dict(meta, format=FORMAT, states=int(len(data.keys)), rows=int(len(data.rows)),
                values=len(data.values), sha256=checksum(arrays))
    if data.labels is not None:
        extra = {"labels": data.labels, "unsure": data.unsure, "why": data.why}
        meta["labels_sha256"] = checksum(extra, LABEL_ARRAYS)
        arrays.update(extra)
    save_members(path, meta, arrays)
    return meta


def save_members(path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    """Write a shard folder's file (its meta as JSON, then the arrays) atomically: a temporary name, renamed."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as handle:
            np.savez(handle, meta=np.frombuffer(json.dumps(meta, sort_keys=True).encode(), dtype=np.uint8), **arrays)
        os.replace(tmp, path)  # no fsync: a file a crash left damaged fails its checks on resume and is made again
    finally:
        if tmp.exists():
            tmp.unlink()


def load_members(path: Path, expect: dict, names: Sequence[str], optional: Sequence[str] = ()) -> tuple[dict, dict, dict | None]:
    """A shard folder's file: its meta (checked against ``expect``), its arrays ``names`` and, when the
    file has them, the arrays ``optional``; ShardFileError when missing, unreadable or another's."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(z["meta"].tobytes())
            arrays = {name: z[name] for name in names}
            extra = {name: z[name] for name in optional} if optional and optional[0] in z.files else None
    except FileNotFoundError:
        raise ShardFileError(f"{path.name} is missing") from None
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as err:
        raise ShardFileError(f"{path.name} is unreadable ({type(err).__name__})") from None
    for field, want in expect.items():
        if meta.get(field) != want:
            raise ShardFileError(f"{path.name} has {field} {meta.get(field)!r}, expected {want!r}")
    return meta, arrays, extra


def read_meta(path: Path) -> dict:
    """The meta of a shard file (without checking its arrays)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return json.loads(z["meta"].tobytes())
    except FileNotFoundError:
        raise ShardFileError(f"{path.name} is missing") from None
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as err:
        raise ShardFileError(f"{path.name} is unreadable ({type(err).__name__})") from None


def read_shard(path: Path, expect: dict) -> tuple[ShardData, dict]:
    """A shard's data, after checking that its meta matches ``expect`` and its counts and checksum hold."""
    meta, arrays, extra = load_members(path, expect, ARRAYS, LABEL_ARRAYS)
    if meta.get("format") != FORMAT:
        raise ShardFileError(f"{path.name} has format {meta.get('format')!r}, expected {FORMAT}")
    if checksum(arrays) != meta.get("sha256"):
        raise ShardFileError(f"{path.name} fails its SHA-256 checksum")
    if (extra is None) != ("labels_sha256" not in meta) or (extra is not None and checksum(extra, LABEL_ARRAYS) != meta["labels_sha256"]):
        raise ShardFileError(f"{path.name} fails the SHA-256 checksum of its labels")
    try:
        values = decode_values(arrays["values"])
    except (ValueError, KeyError, UnicodeDecodeError):
        raise ShardFileError(f"{path.name} has unreadable parameters") from None
    data = ShardData(arrays["keys"], arrays["witness"], values, arrays["rows"], *(extra[name] for name in LABEL_ARRAYS)) if extra \
        else ShardData(arrays["keys"], arrays["witness"], values, arrays["rows"])
    n = len(data.keys)
    counts = {"states": n, "rows": len(data.rows), "values": len(data.values)}
    for field, got in counts.items():
        if meta.get(field) != got:
            raise ShardFileError(f"{path.name} holds {got} {field}, its meta says {meta.get(field)}")
    if len(data.witness) != n or (data.witness.size and data.witness.max() >= len(values)) or (data.rows.size and (data.rows[:, [0, 2]].min() < 0 or data.rows[:, [0, 2]].max() >= n)):
        raise ShardFileError(f"{path.name} is inconsistent (witness rows or transition ids out of range)")
    if extra is not None and (len(data.labels) != n or len(data.why) != len(data.unsure)
                              or (data.unsure.size and (data.unsure.min() < 0 or data.unsure.max() >= n))):
        raise ShardFileError(f"{path.name} is inconsistent (label rows or unsure ids out of range)")
    return data, meta


def valid_shard(path: Path, expect: dict) -> bool:
    """Whether ``path`` is a complete shard file of this build (resume: it need not be recomputed)."""
    try:
        read_shard(path, expect)
    except ShardFileError:
        return False
    return True
