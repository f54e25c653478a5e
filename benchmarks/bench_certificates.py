"""Build LTSs with transition certificates and replay them all (``validate --certificates``).

    python benchmarks/bench_certificates.py [--workers J] [--out FILE] SPEC ...

SPEC is NAME:K (benchmarks/polygons/NAME.json with K robots at event-interval midpoints, as in
bench_validate.py), a system file, or an LTS file built with ``lts2smv build --witnesses``
(``*.lts.npz`` or an LTS JSON: replayed as it is, build time "–"). Writes a markdown table (default
benchmarks/results/certificates.md): states, transitions, build time with certificates,
confirmed transitions, violations by kind, replay time and throughput, peak RSS of the replay
(main process and largest worker), and up to five unconfirmed transitions per system.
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
from lts2smv.jsonio import read_json  # noqa: E402
from lts2smv.validating.lean import read_lean  # noqa: E402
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


def is_lts_file(spec: str) -> bool:
    if spec.endswith(".npz"):
        return True
    if ":" in spec or not spec.endswith(".json"):
        return False
    head = read_json(spec)
    return isinstance(head, dict) and "transitions" in head


def peak_mib() -> tuple[float, float]:
    """Peak RSS so far of this process and of its largest finished child (worker), in MiB."""
    return (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)


def cpu_seconds() -> float:
    """User + system CPU of this process and its finished children (the pool workers) so far."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("specs", nargs="+")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "certificates.md")
    args = parser.parse_args()
    rows, unconfirmed = [], []
    for spec in args.specs:
        t0 = time.perf_counter()
        table = None
        if is_lts_file(spec):
            (lts, table), built, name = read_lean(spec), None, Path(spec).name
            n, k = len(lts.polygon), len(lts.names)
            print(f"{name}: read in {time.perf_counter() - t0:.0f} s", flush=True)
        else:
            system = system_of(spec)
            lts = build_lts(system, nudge=True, certify=True)
            built, name = time.perf_counter() - t0, Path(spec).name if ":" not in spec else spec
            n, k = len(system.vertices), len(system.robots)
        cpu0 = cpu_seconds()
        report = check_certificates(lts, workers=args.workers, certificates=table)
        cpu = cpu_seconds() - cpu0
        main_peak, worker_peak = peak_mib()
        bad = ", ".join(f"{k} {v}" for k, v in report.counts.items() if v) or "0"
        build = "–" if built is None else f"{built:.1f} s"
        rows.append(f"| {name} | {n} | {k} | {lts.num_states:,} | {report.transitions:,} | {build} "
                    f"| {report.confirmed:,} | {bad} | {report.seconds:.1f} s | {report.rate:,.0f} | {cpu:.1f} s | {report.transitions / max(cpu, 1e-9):,.0f} "
                    f"| {main_peak:,.0f} / {worker_peak:,.0f} MiB |")
        print(rows[-1], flush=True)
        for kind, examples in report.examples.items():
            for ex in examples[:5]:
                unconfirmed.append(f"- {name}: `{kind}` {ex}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    text = [
        "# Transition certificates",
        "",
        f"`python benchmarks/bench_certificates.py --workers {args.workers} {' '.join(args.specs)}`",
        f"on CPython {platform.python_version()}, {os.cpu_count()} cores (shared with other jobs), load average {os.getloadavg()[0]:.1f} at the end,"
        f" peak RSS of the main process {peak:,.0f} MiB.",
        "",
        "Build = `build_lts(..., certify=True)` (the free LTS with one certificate per transition);",
        "replay = `check_certificates` (what `lts2smv validate --certificates` runs) on the given workers;",
        "replay CPU = user + system time of the main process and the workers during the replay (the machine is shared,",
        "so transitions per CPU second is the load-independent figure); peak RSS = main process / largest worker,",
        "after that system's replay (build included for built systems).",
        "",
        "| system | n | k | states | transitions | build | confirmed | violations | replay (wall) | transitions/s | replay CPU | transitions/CPU s | peak RSS |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        *(["Unconfirmed transitions (up to five per kind and system):", "", *unconfirmed, ""] if unconfirmed else ["Every transition confirmed.", ""]),
    ]
    args.out.write_text("\n".join(text))


if __name__ == "__main__":
    main()
