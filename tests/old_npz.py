"""The schema-1 NPZ form (one JSON header with every sequence and witness), written the plain way.

lts2smv writes layout 2 now; this is the old layout, made with ``np.savez_compressed`` as the
schema documents it, so the tests can check that such files are still read, and read the same.
"""
from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from lts2smv.lts import LTS, SCHEMA


def old_npz_bytes(lts: LTS) -> bytes:
    header = {
        "schema": SCHEMA,
        "system": lts.system_dict(),
        "actions": list(lts.actions),
        "propositions": list(lts.propositions),
        "initial": lts.initial,
        "sequences": [list(q) for q in lts.sequences],
        "witnesses": [[list(p) for p in w] for w in lts.witnesses],
    }
    if lts.certificates is not None:
        header["certificates"] = [None if c is None else [[list(p) for p in c[0]], list(c[1])] for c in lts.certificates]
    out = io.BytesIO()
    np.savez_compressed(
        out,
        header=np.frombuffer(json.dumps(header, separators=(",", ":")).encode(), dtype=np.uint8),
        labels=lts.labels, robot_edges=lts.robot_edges, robot_intervals=lts.robot_intervals,
        transitions=lts.transitions,
    )
    return out.getvalue()


def write_old_npz(lts: LTS, path: Path) -> None:
    Path(path).write_bytes(old_npz_bytes(lts))
