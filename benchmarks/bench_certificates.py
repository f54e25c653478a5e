"""Build LTSs with transition certificates and replay them all (``validate --certificates``).

    python benchmarks/bench_certificates.py [--workers J] [--out FILE] SPEC ...

SPEC is NAME:K (benchmarks/polygons/NAME.json with K robots at event-interval midpoints, as in
bench_validate.py) or a system file. Writes a markdown table (default
benchmarks/results/certificates.md): states, transitions, build time with certificates,
confirmed transitions, violations by kind and replay throughput.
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

from lts2smv.abstraction.build import build_lts  # noqa: E402
from lts2smv.abstraction.events import compute_events  # noqa: E402
from lts2smv.system import load_system, parse_system  # noqa: E402
from lts2smv.validating.certificates import check_certificates  # noqa: E402


def system_of(spec: str):
    """The robot system of a NAME:K spec or a system file."""

    if ":" not in spec:
        return load_system(spec)
    name, k = spec.split(":")
    from systems import thirds_system

    polygon, robots, ev = thirds_system(name, int(k))
    return parse_system({"polygon": polygon, "robots": robots}, spec)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("specs", nargs="+")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "certificates.md")
    args = parser.parse_args()
    rows = []
    for spec in args.specs:
        system = system_of(spec)
        t0 = time.perf_counter()
        lts = build_lts(system, nudge=True, certify=True)
        built = time.perf_counter() - t0
        report = check_certificates(lts, workers=args.workers)
        bad = ", ".join(f"{k} {v}" for k, v in report.counts.items() if v) or "0"
        rows.append(f"| {spec} | {len(system.vertices)} | {len(system.robots)} | {lts.num_states:,} | {report.transitions:,} | {built:.1f} s "
                    f"| {report.confirmed:,} | {bad} | {report.seconds:.1f} s | {report.rate:,.0f} |")
        print(rows[-1], flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    text = [
        "# Transition certificates",
        "",
        f"`python benchmarks/bench_certificates.py --workers {args.workers} {' '.join(args.specs)}`",
        f"on CPython {platform.python_version()}, {os.cpu_count()} cores (shared with other jobs), load average {os.getloadavg()[0]:.1f} at the end,"
        f" peak RSS of the main process {peak:,.0f} MiB.",
        "",
        "Build = `build_lts(..., certify=True)` (the free LTS with one certificate per transition);",
        "replay = `check_certificates` (what `lts2smv validate --certificates` runs) on the given workers.",
        "",
        "| system | n | k | states | transitions | build | confirmed | violations | replay | transitions/s |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
    ]
    args.out.write_text("\n".join(text))


if __name__ == "__main__":
    main()
