"""The certificates of one shard (``build --shards N --witnesses``), in a file beside its shard file.

``certificates-NNNN.npz`` holds the shard walk's first certificate record of each robot-0 move in
order (``certificates.Recorder.tables``: local state ids, parameter and crossing ids), the exact
parameters and crossings they index, and a meta naming the build, the shard and the SHA-256 of its
shard file and of these arrays. A move links two states of one shard (robot 1 stays in its
interval), so every move's records come from one shard, and the merge that appends the shards'
records in shard order keeps the first record of every move, as the single-process walk does.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from lts2smv.abstraction.certificates import Recorder
from lts2smv.abstraction.shard_files import (ShardFileError, checksum, decode_values, encode_values, load_members,
                                             save_members)

ARRAYS = ("records", "params", "crossing_edges", "crossing_values")


def certificates_name(i: int) -> str:
    return f"certificates-{i:04d}.npz"


def write_certificates(path: Path, recorder: Recorder, meta: dict) -> None:
    """Write the recorder's tables atomically (temporary name, then renamed)."""
    records, params, crossings = recorder.tables()
    arrays = {"records": records, "params": encode_values(params),
              "crossing_edges": np.array([e for e, _ in crossings], dtype=np.int64),
              "crossing_values": encode_values([t for _, t in crossings])}
    save_members(path, dict(meta, records=int(len(records)), sha256=checksum(arrays, ARRAYS)), arrays)


def read_certificates(path: Path, expect: dict) -> tuple[np.ndarray, tuple, list]:
    """(records, parameters, crossings) of a certificate file of this build and shard, or ShardFileError."""
    meta, arrays, _ = load_members(path, expect, ARRAYS)
    if checksum(arrays, ARRAYS) != meta.get("sha256") or len(arrays["records"]) != meta.get("records"):
        raise ShardFileError(f"{path.name} fails its SHA-256 checksum")
    try:
        params, values = decode_values(arrays["params"]), decode_values(arrays["crossing_values"])
    except (ValueError, KeyError, UnicodeDecodeError):
        raise ShardFileError(f"{path.name} has unreadable parameters") from None
    edges = arrays["crossing_edges"].tolist()
    records = arrays["records"]
    if len(edges) != len(values) or (records.size and (records[:, 3].max() >= len(edges) or records[:, 4 + (records.shape[1] - 4) // 2:].max() >= len(params))):
        raise ShardFileError(f"{path.name} is inconsistent (parameter or crossing ids out of range)")
    return records, params, list(zip(edges, values))
