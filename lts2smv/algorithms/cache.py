"""The free LTS of a robot system, cached on disk so that a second algorithm costs seconds.

Key: SHA-256 of (cache schema, lts2smv version, exact polygon, exact robot positions, names).
File: ``<key>.npz`` in ``$LTS2SMV_CACHE`` (default ``~/.cache/lts2smv/lts``), written to a temporary
name in the same folder and renamed atomically. A file that does not load, has another schema or
key, or describes another system is never used: it is rebuilt and replaced.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from lts2smv import __version__
from lts2smv.lts import LTS
from lts2smv.algorithms.observations import ObservationTable, neighbours

CACHE_SCHEMA = "lts2smv-free-cache/1"
ARRAYS = ("labels", "robot_edges", "robot_intervals", "transitions", "neighbours")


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


class _Lines:
    """Items decoded on access from one newline-separated text (sequences or witnesses)."""

    def __init__(self, lines: list[str], decode: Callable[[str], tuple]):
        self._lines, self._decode = lines, decode

    def __len__(self) -> int:
        return len(self._lines)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._decode(x) for x in self._lines[i]]
        return self._decode(self._lines[i])

    def __iter__(self):
        return (self._decode(x) for x in self._lines)


def _seq(line: str) -> tuple[str, ...]:
    return tuple(line.split(" "))


def _wit(line: str) -> tuple[tuple[str, str], ...]:
    return tuple(tuple(p.split(",")) for p in line.split(";"))


def _text(values) -> np.ndarray:
    return np.frombuffer("\n".join(values).encode("ascii"), dtype=np.uint8)


def store(lts: LTS, path: Path, key: str) -> ObservationTable:
    """Write the free LTS (and its neighbour table) atomically; return the observation table."""
    names = list(lts.names)
    n = lts.num_states
    neigh = np.zeros((n, len(names), 2), dtype=np.int8)
    seq_parts, wit_parts = [], []
    for s in range(n):  # one pass, nothing per state kept but its text line
        q = lts.sequences[s]
        neigh[s] = neighbours(q, names)
        seq_parts.append(" ".join(q))
        wit_parts.append(";".join(",".join(p) for p in lts.witnesses[s]))
    seq_blob, wit_blob = _text(seq_parts), _text(wit_parts)
    del seq_parts, wit_parts
    header = {"cache_schema": CACHE_SCHEMA, "key": key, "system": lts.system_dict(), "actions": list(lts.actions),
              "propositions": list(lts.propositions), "initial": lts.initial}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            np.savez(handle, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
                     labels=lts.labels, robot_edges=lts.robot_edges, robot_intervals=lts.robot_intervals,
                     transitions=lts.transitions, neighbours=neigh,
                     sequences=seq_blob, witnesses=wit_blob)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    table = ObservationTable(lts)
    table._neighbours = neigh
    return table


def load(path: Path, key: str, system_dict: dict) -> ObservationTable | None:
    """The cached free LTS, or None when the file is missing, corrupt, foreign or of another version."""
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(bytes(data["header"]).decode())
            if header.get("cache_schema") != CACHE_SCHEMA or header.get("key") != key:
                return None
            if {k: header["system"][k] for k in ("polygon", "names")} != {k: system_dict[k] for k in ("polygon", "names")}:
                return None
            arrays = {k: data[k] for k in ARRAYS}
            seq_lines = bytes(data["sequences"]).decode("ascii").split("\n")
            wit_lines = bytes(data["witnesses"]).decode("ascii").split("\n")
        system = header["system"]
        n = len(arrays["labels"])
        trans = arrays["transitions"]
        if len(seq_lines) != n or len(wit_lines) != n or (len(trans) and (trans.min() < 0 or trans[:, [0, 2]].max() >= n)):
            return None
        lts = LTS(polygon=tuple(tuple(p) for p in system["polygon"]), robots=tuple(tuple(r) for r in system["robots"]),
                  names=tuple(system["names"]), policy=system["policy"], actions=tuple(header["actions"]),
                  propositions=tuple(header["propositions"]), sequences=_Lines(seq_lines, _seq),
                  labels=arrays["labels"], robot_edges=arrays["robot_edges"], robot_intervals=arrays["robot_intervals"],
                  witnesses=_Lines(wit_lines, _wit), initial=int(header["initial"]), transitions=trans)
        if lts.policy != "free" or arrays["neighbours"].shape != (n, len(lts.names), 2):
            return None
    except (OSError, ValueError, KeyError, TypeError, IndexError, EOFError, zipfile.BadZipFile, UnicodeDecodeError):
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
