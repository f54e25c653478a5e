"""Throughput of ``lts2smv validate``: configurations/s (states and labels) and motion steps/s.

    python benchmarks/bench_validate.py [--samples N] [--steps M] [--workers W] [--batch B] [--out FILE]
                                        [--systems FILE ...] [--midpoints NAME:K ...]

Systems: every examples/*.json that builds (the builder is timed separately and not counted),
or the given files (system files are built, LTS files such as ``*.lts.npz`` are read); ``--midpoints fig1b:3`` builds benchmarks/polygons/fig1b.json with k robots
at the midpoints of event intervals 0, m//3+1, 2m//3+2 (as tests/test_validate_tables.py).
Writes a Markdown table to benchmarks/results/validate.md (or --out).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lts2smv.abstraction.build import load_lts  # noqa: E402
from lts2smv.validating.lean import read_lean  # noqa: E402
from lts2smv.validating.sampling import validate  # noqa: E402


def midpoint_lts(spec: str):
    """The LTS of benchmarks/polygons/NAME.json with K robots at event-interval midpoints."""

    from lts2smv.abstraction.build import build_lts
    from lts2smv.system import parse_system

    name, k = spec.split(":")
    from systems import thirds_system

    polygon, robots, ev = thirds_system(name, int(k))
    return build_lts(parse_system({"polygon": polygon, "robots": robots}, name), nudge=True, events=ev)


def violation_kinds(*reports) -> str:
    kinds = {}
    for r in reports:
        for k, v in r.counts.items():
            kinds[k] = kinds.get(k, 0) + v
    return "".join(f", {k} {v}" for k, v in kinds.items() if v)


def peak_mib() -> float:
    """Peak RSS so far of this process or its largest finished worker, in MiB."""
    import resource

    return max(resource.getrusage(who).ru_maxrss for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)) / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=4000)
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--batch", type=int, default=1, help="validate(batch=...): samples drawn in batches (one robot moves)")
    parser.add_argument("--systems", nargs="*", default=None)
    parser.add_argument("--midpoints", nargs="*", default=None, metavar="NAME:K")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "validate.md")
    args = parser.parse_args()
    if args.midpoints:
        systems = list(args.midpoints)
    else:
        systems = [Path(p) for p in args.systems] if args.systems else sorted((ROOT / "examples").glob("*.json"))
    rows = []
    for path in systems:
        t0 = time.perf_counter()
        try:
            if isinstance(path, str):
                lts = midpoint_lts(path)
            elif path.suffix == ".npz":
                lts = read_lean(path)[0]  # big files: interned strings, certificates not kept
            else:
                lts = load_lts(path)
        except Exception as err:  # a system the builder refuses is reported, not fatal
            label = path if isinstance(path, str) else path.name
            rows.append(f"| {label} | – | – | – | build failed: {str(err).splitlines()[0][:80]} | | | |")
            continue
        build = time.perf_counter() - t0
        s = validate(lts, samples=args.samples, steps=0, seed=1, workers=args.workers, batch=args.batch)
        m = validate(lts, samples=0, steps=args.steps, seed=1, workers=args.workers)
        rows.append(
            f"| {path if isinstance(path, str) else path.name} | {len(lts.polygon)} | {len(lts.names)} | {lts.num_states} | {build:.1f} s "
            f"| {s.samples / s.seconds:.0f} ({s.samples:,} in {s.seconds:.0f} s) | {m.steps / m.seconds:.0f} ({m.events} changes) "
            f"| {s.violations}{violation_kinds(s)} / {m.violations}{violation_kinds(m)} | {s.states_hit}/{lts.num_states} | {peak_mib():,.0f} MiB |"
        )
        print(rows[-1], flush=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    text = [
        "# validate throughput",
        "",
        f"`python benchmarks/bench_validate.py --samples {args.samples} --steps {args.steps} --workers {args.workers}"
        + (f" --batch {args.batch}" if args.batch > 1 else "")
        + (f" --midpoints {' '.join(args.midpoints)}`" if args.midpoints else f" --systems {' '.join(map(str, args.systems))}`" if args.systems else "`"),
        f"on {platform.python_implementation()} {platform.python_version()}, {os.cpu_count()} cores, load average {load:.1f} at the end.",
        "",
        "| system | n | k | states | build/load | configurations/s | motion steps/s | violations (samples / motion) | states hit (samples) | peak RSS |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(text))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
