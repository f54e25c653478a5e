"""The free LTS of a robot system, cached on disk so that a second algorithm costs seconds.

Key: SHA-256 of (cache schema, lts2smv version, exact polygon, exact robot positions, names).
File: ``<key>.npz`` in ``$LTS2SMV_CACHE`` (default ``~/.cache/lts2smv/lts``), an uncompressed NPZ
written to a temporary name in the same folder and renamed atomically. Its members are read as
memory maps: the arrays the product needs (labels, robot edges and intervals, transitions,
neighbour kinds) are paged in on use, and each state's sequence and witness (their JSON text in
one byte blob with an offset array) is decoded only when asked for, so loading costs no per-state
work. A file that does not load, has another schema or key, or describes another system is
never used: it is rebuilt and replaced.
"""
from __future__ import annotations

import hashlib
import json
import os
import struct
import tempfile
import zipfile
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from lts2smv import __version__
from lts2smv.lts import LTS, TextRows
from lts2smv.algorithms.observations import ObservationTable, neighbours

CACHE_SCHEMA = "lts2smv-free-cache/2"
ARRAYS = ("labels", "robot_edges", "robot_intervals", "transitions", "neighbours",
          "sequences_text", "sequences_offsets", "witnesses_text", "witnesses_offsets")


def cache_dir(override: Path | str | None = None) -> Path:
    if override:
        return Path(override)
    env = os.environ.get("LTS2SMV_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "lts2smv" / "lts"


def system_key(system_dict: dict) -> str:
    """Hash of everything the free LTS depends on (not the policy: the cache holds policy free)."""
    blob = json.dumps({"cache": CACHE_SCHEMA, "version": __version__, "polygon": system_dict["polygon"],
                       "robots": system_dict["robots"], "names": system_dict["names"],
                       "nudge": system_dict.get("nudge", False)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def _dump(obj) -> str:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=True)


def _texts(rows, as_json: Callable) -> Iterable[str]:
    """The compact JSON text of every row (what TextRows already holds, else dumped)."""
    if isinstance(rows, TextRows):
        return rows.texts()
    return (_dump(as_json(r)) for r in rows)


def _blob(texts: Iterable[str], n: int) -> tuple[np.ndarray, np.ndarray]:
    """(uint8 blob, int64 offsets of n + 1 entries) of n ASCII texts laid end to end."""
    offsets = np.zeros(n + 1, dtype=np.int64)
    blob = bytearray()
    for i, t in enumerate(texts):
        blob += t.encode("ascii")
        offsets[i + 1] = len(blob)
    return np.frombuffer(blob, dtype=np.uint8), offsets


def _rows(text: np.ndarray, offsets: np.ndarray, decode: Callable) -> TextRows:
    """Rows decoded from the blob on access (sequences or witnesses)."""
    def json_text(i: int) -> str:
        return bytes(text[offsets[i]:offsets[i + 1]]).decode("ascii")

    def json_range(lo: int, hi: int) -> list[str]:
        blob = bytes(text[offsets[lo]:offsets[hi]]).decode("ascii")
        cuts = (offsets[lo:hi + 1] - offsets[lo]).tolist()
        return [blob[a:b] for a, b in zip(cuts, cuts[1:])]

    return TextRows(len(offsets) - 1, lambda i: decode(json.loads(json_text(i))), json_text, json_range)


def _sequence(value: list) -> tuple[str, ...]:
    return tuple(value)


def _witness(value: list) -> tuple[tuple[str, str], ...]:
    return tuple(tuple(p) for p in value)


def store(lts: LTS, path: Path, key: str) -> ObservationTable:
    """Write the free LTS (and its neighbour table) atomically; return the observation table."""
    names = list(lts.names)
    n = lts.num_states
    neigh = np.zeros((n, len(names), 2), dtype=np.int8)
    for s in range(n):
        neigh[s] = neighbours(lts.sequences[s], names)
    seq_text, seq_off = _blob(_texts(lts.sequences, list), n)
    wit_text, wit_off = _blob(_texts(lts.witnesses, lambda w: [list(p) for p in w]), n)
    header = {"cache_schema": CACHE_SCHEMA, "key": key, "system": lts.system_dict(), "actions": list(lts.actions),
              "propositions": list(lts.propositions), "initial": lts.initial}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            np.savez(handle, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
                     labels=lts.labels, robot_edges=lts.robot_edges, robot_intervals=lts.robot_intervals,
                     transitions=lts.transitions, neighbours=neigh, sequences_text=seq_text,
                     sequences_offsets=seq_off, witnesses_text=wit_text, witnesses_offsets=wit_off)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    table = ObservationTable(lts)
    table._neighbours = neigh
    return table


def _member(handle, path: Path, info: zipfile.ZipInfo) -> np.ndarray:
    """A stored (uncompressed) NPZ member as a read-only memory map of the file."""
    if info.compress_type != zipfile.ZIP_STORED:
        raise ValueError(f"{info.filename} is compressed")
    handle.seek(info.header_offset)
    local = handle.read(30)
    if local[:4] != b"PK\x03\x04":
        raise ValueError(f"{info.filename}: bad local header")
    name_len, extra_len = struct.unpack("<HH", local[26:30])
    start = info.header_offset + 30 + name_len + extra_len
    handle.seek(start)
    version = np.lib.format.read_magic(handle)
    readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
    if version not in readers:
        raise ValueError(f"{info.filename}: npy version {version}")
    shape, fortran, dtype = readers[version](handle)
    offset = handle.tell()
    size = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if fortran or dtype.hasobject or offset - start + size != info.file_size:
        raise ValueError(f"{info.filename}: unexpected layout")
    if size == 0:
        return np.zeros(shape, dtype=dtype)
    return np.memmap(path, dtype=dtype, mode="r", offset=offset, shape=shape)


def _open(path: Path) -> tuple[dict, dict]:
    """(header, memory-mapped arrays) of a cache file; errors for a missing member or bad layout."""
    with zipfile.ZipFile(path) as zf, open(path, "rb") as handle:
        infos = {i.filename: i for i in zf.infolist()}
        header = json.loads(bytes(_member(handle, path, infos["header.npy"])).decode())
        if header.get("cache_schema") != CACHE_SCHEMA:
            return header, {}
        return header, {k: _member(handle, path, infos[k + ".npy"]) for k in ARRAYS}


def load(path: Path, key: str, system_dict: dict) -> ObservationTable | None:
    """The cached free LTS, or None when the file is missing, corrupt, foreign or of another version."""
    try:
        header, arrays = _open(path)
        if header.get("cache_schema") != CACHE_SCHEMA or header.get("key") != key:
            return None
        if {k: header["system"][k] for k in ("polygon", "names")} != {k: system_dict[k] for k in ("polygon", "names")}:
            return None
        system = header["system"]
        n = len(arrays["labels"])
        trans = arrays["transitions"]
        k = len(system["names"])
        for name in ("sequences", "witnesses"):
            off, text = arrays[f"{name}_offsets"], arrays[f"{name}_text"]
            if off.shape != (n + 1,) or off[0] != 0 or off[-1] != len(text):
                return None
        if trans.ndim != 2 or trans.shape[1] != 3 or arrays["neighbours"].shape != (n, k, 2):
            return None
        if len(trans) and (trans.min() < 0 or max(trans[:, 0].max(), trans[:, 2].max()) >= n
                           or trans[:, 1].max() >= len(header["actions"])):
            return None
        lts = LTS(polygon=tuple(tuple(p) for p in system["polygon"]), robots=tuple(tuple(r) for r in system["robots"]),
                  names=tuple(system["names"]), policy=system["policy"], actions=tuple(header["actions"]),
                  propositions=tuple(header["propositions"]),
                  sequences=_rows(arrays["sequences_text"], arrays["sequences_offsets"], _sequence),
                  labels=arrays["labels"], robot_edges=arrays["robot_edges"], robot_intervals=arrays["robot_intervals"],
                  witnesses=_rows(arrays["witnesses_text"], arrays["witnesses_offsets"], _witness),
                  initial=int(header["initial"]), transitions=trans)
        if lts.policy != "free" or not 0 <= lts.initial < max(n, 1):
            return None
    except (OSError, ValueError, KeyError, TypeError, IndexError, EOFError, zipfile.BadZipFile, UnicodeDecodeError,
            struct.error):
        return None
    table = ObservationTable(lts)
    table._neighbours = arrays["neighbours"]
    return table


def free_table(system, build: Callable[[], LTS], cache: Path | str | None = None, use_cache: bool = True,
               nudge: bool = False, warn: Callable[[str], None] | None = None) -> ObservationTable:
    """The free LTS of ``system`` with its observations, from the cache when it holds a valid copy."""
    from lts2smv.geometry.exact import format_number

    system_dict = {"polygon": [[format_number(c) for c in v] for v in system.vertices],
                   "robots": [[format_number(c) for c in r] for r in system.robots], "names": list(system.names),
                   "nudge": nudge}
    if not use_cache:
        return ObservationTable(build())
    key = system_key(system_dict)
    path = cache_dir(cache) / f"{key}.npz"
    if path.exists():
        table = load(path, key, system_dict)
        if table is not None:
            return table
        if warn:
            warn(f"{path}: cached free LTS is unreadable or from another version; rebuilding it")
    lts = build()
    try:
        return store(lts, path, key)
    except OSError as err:
        if warn:
            warn(f"{path}: cannot write the free-LTS cache ({err.strerror}); continuing without it")
        return ObservationTable(lts)
