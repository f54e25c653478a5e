"""What ``Merged.gather``'s page release costs: random gathers of 2^17 states' rows from a file-mapped
int64 array of STATES states (5 to 11 rows each), with and without dropping the whole mapping after
each gather (``pages.release``), alternating twice.

    python benchmarks/gather_release.py STATES DIR      # DIR: where the temporary file goes

One JSON line per pass: CPU milliseconds and minor faults per gather. Numbers: docs/scale.md
("two suspects cleared").
"""
from __future__ import annotations

import json
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.space import spans  # noqa: E402
from lts2smv.pages import release  # noqa: E402

CHUNK = 1 << 17  # states per gather, as the sharded searches take them
GATHERS = 12


def main(states: int, folder: str) -> None:
    rng = np.random.default_rng(1)
    count = rng.integers(5, 12, states).astype(np.int64)
    starts = np.concatenate(([0], np.cumsum(count)))
    total = int(starts[-1])
    with tempfile.TemporaryFile(dir=folder) as handle:
        handle.truncate(total * 8)
        rows = np.memmap(handle, dtype=np.int64, mode="r+", shape=(total,))
        for lo in range(0, total, 1 << 24):
            rows[lo:lo + (1 << 24)] = 1
        rows.flush()
        rows = np.memmap(handle, dtype=np.int64, mode="r", shape=(total,))
        for mode in ("release", "keep", "release", "keep"):
            release(rows)
            faults, cpu = resource.getrusage(resource.RUSAGE_SELF).ru_minflt, time.process_time()
            for _ in range(GATHERS):
                chunk = rng.integers(0, states, CHUNK)
                np.asarray(rows[spans(starts[chunk], count[chunk])])
                if mode == "release":
                    release(rows)
            cpu = time.process_time() - cpu
            faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults
            print(json.dumps({"mode": mode, "gigabytes": round(total * 8 / 1e9, 2),
                              "cpu_ms_per_gather": round(cpu / GATHERS * 1000, 1),
                              "minor_faults_per_gather": faults // GATHERS}), flush=True)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(int(sys.argv[1]), sys.argv[2])
