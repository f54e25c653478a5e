"""Export size/time and NuSMV / Storm build+check time on random LTSs; writes results/models.md.

    python benchmarks/bench_models.py [--sizes 1000,10000,100000] [--storm-sizes ...,1000000] [--nusmv-timeout 600]

Peak memory of NuSMV is its maximum resident set size (ru_maxrss of the child).
"""
from __future__ import annotations

import argparse
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lts2smv.checkers import find_nusmv, run_nusmv, run_storm
from lts2smv.errors import CheckerError
from lts2smv.export import export
from lts2smv.lts import LTS
from lts2smv.properties import parse_property

HERE = Path(__file__).resolve().parent
PROPS = [("ltl", "G connectivity"), ("ctl", "AG EF covering"), ("ltl", "G F covering")]


def random_lts(n: int, seed: int = 0, degree: int = 3) -> LTS:
    """n states, ``degree`` moves each to uniformly random states, two random labels (vectorized)."""
    rng = np.random.default_rng(seed)
    src = np.repeat(np.arange(n), degree)
    act = np.tile(np.arange(degree), n)
    dst = rng.integers(0, n, n * degree)
    labels = np.zeros((n, 3), dtype=bool)
    labels[:, 0] = rng.random(n) < 0.9
    labels[:, 1] = rng.random(n) < 0.5
    return LTS(
        polygon=(("0", "0"), ("1", "0"), ("1", "1")), robots=(("0", "0"), ("1", "0")), names=("r1", "r2"), policy="free",
        actions=("r1_cw", "r1_ccw", "r2_cw", "r2_ccw")[:degree], propositions=("connectivity", "covering", "deadlock"),
        sequences=tuple(("",) for _ in range(n)), labels=labels,
        robot_edges=rng.integers(0, 3, (n, 2)), robot_intervals=rng.integers(0, 5, (n, 2)),
        witnesses=tuple((("0", "0"), ("1", "0")) for _ in range(n)), initial=0,
        transitions=np.stack([src, act, dst], axis=1),
    )


def child_maxrss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--storm-sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--nusmv-timeout", type=float, default=600)
    args = ap.parse_args()
    sizes = [int(x) for x in args.sizes.split(",")]
    storm_sizes = [int(x) for x in args.storm_sizes.split(",")]
    rows_export, rows_nusmv, rows_storm = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sorted(set(sizes) | set(storm_sizes)):
            lts = random_lts(n)
            props = [parse_property(t, k, lts.propositions) for k, t in PROPS]
            for fmt in ("nusmv", "prism", "prism-lang", "aut"):
                t = time.perf_counter()
                written = export(lts, fmt, Path(tmp) / f"m.{fmt}", props)
                dt = time.perf_counter() - t
                size = sum(written.values())
                rows_export.append((n, fmt, size, dt, size / dt / 1e6))
                print("export", n, fmt, size, f"{dt:.2f}s", flush=True)
            if n in sizes and find_nusmv():
                t = time.perf_counter()
                try:
                    res = run_nusmv(lts, props, timeout=args.nusmv_timeout)
                    verdicts = " ".join("T" if r.holds else "F" for r in res)
                except CheckerError as err:
                    verdicts = f"error: {err}"[:60]
                rows_nusmv.append((n, time.perf_counter() - t, child_maxrss_mb(), verdicts))
                print("nusmv", rows_nusmv[-1], flush=True)
            if n in storm_sizes:
                t = time.perf_counter()
                res = run_storm(lts, props)
                rows_storm.append((n, time.perf_counter() - t, " ".join("T" if r.holds else "F" for r in res)))
                print("storm", rows_storm[-1], flush=True)
    out = ["# Model export and checking benchmarks", "",
           f"Command: `python benchmarks/bench_models.py --sizes {args.sizes} --storm-sizes {args.storm_sizes}`  ",
           f"Machine: {platform.machine()}, Python {platform.python_version()}; random LTS, 3 moves per state, "
           "properties: " + "; ".join(f"{k} `{t}`" for k, t in PROPS) + ".", "",
           "## Export (flat NuSMV encoding, PRISM explicit = 4 files)", "",
           "| states | format | bytes | seconds | MB/s |", "|---:|---|---:|---:|---:|"]
    out += [f"| {n} | {f} | {b} | {s:.2f} | {r:.1f} |" for n, f, b, s, r in rows_export]
    out += ["", "## NuSMV 2.5.4 (export + parse + build + 3 checks, one run)", "",
            "| states | seconds | peak RSS of children (MB) | verdicts |", "|---:|---:|---:|---|"]
    out += [f"| {n} | {s:.1f} | {m:.0f} | {v} |" for n, s, m, v in rows_nusmv]
    out += ["", "## Storm (stormpy 2.0.0, model built in memory, 3 checks)", "",
            "| states | seconds | verdicts |", "|---:|---:|---|"]
    out += [f"| {n} | {s:.1f} | {v} |" for n, s, v in rows_storm]
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "models.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
