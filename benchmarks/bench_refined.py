"""Full free LTS of systems whose states must be split (refined states), time and peak memory.

    python benchmarks/bench_refined.py [--out FILE] SPEC ...

SPEC is NAME:K (benchmarks/polygons/NAME.json, K robots at event-interval midpoints, as in
bench_validate.py) or a system file. Writes benchmarks/results/refined.md by default.
"""
from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_certificates import system_of  # noqa: E402
from lts2smv.abstraction.build import build_lts  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("specs", nargs="+")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "refined.md")
    args = parser.parse_args()
    rows = []
    for spec in args.specs:
        system = system_of(spec)
        t0 = time.perf_counter()
        lts = build_lts(system, nudge=True)
        seconds = time.perf_counter() - t0
        plain = {tuple(t for t in q if not t.startswith("[")) for q in lts.sequences}
        bracketed = sum(1 for q in lts.sequences if q and q[-1].startswith("["))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        rows.append(f"| {spec} | {len(system.vertices)} | {len(system.robots)} | {len(plain):,} | {lts.num_states:,} | {bracketed:,} "
                    f"| {len(lts.transitions):,} | {seconds:.1f} s | {peak:,.0f} MiB |")
        print(rows[-1], flush=True)
    text = [
        "# Refined states: full free LTS",
        "",
        f"`python benchmarks/bench_refined.py {' '.join(args.specs)}`",
        f"on CPython {platform.python_version()}, {os.cpu_count()} cores (shared with other jobs), load average {os.getloadavg()[0]:.1f} at the end.",
        "",
        "sequences = distinct boundary sequences; states = refined states (a split sequence counts once per sign vector found);",
        "with tokens = states whose sequence carries `[...: +|-]` tokens; peak RSS of the process so far (includes the earlier rows).",
        "",
        "| system | n | k | sequences | states | with tokens | transitions | build | peak RSS |",
        "|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
    ]
    args.out.write_text("\n".join(text))


if __name__ == "__main__":
    main()
