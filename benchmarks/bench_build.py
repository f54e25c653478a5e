"""End to end `lts2smv build SYSTEM -o FILE`, as a user runs it: wall, CPU, peak RSS, bytes/state.

    python benchmarks/bench_build.py [--cells fig1a:2:npz fig1b:3:json fig1a:3:npz fig1b:4:npz] [--storm]

NAME:K:EXT builds benchmarks/polygons/NAME.json with K robots at spread-out interval midpoints
(benchmarks/systems.py, nudged) to a .lts.EXT file. Each build is its own process measured by
/usr/bin/time -v. --storm also checks `G connectivity` on every k = 4 LTS with Storm.
Writes benchmarks/results/build.md.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from systems import midpoint_system  # noqa: E402

DEFAULT = ["fig1a:2:npz", "fig1a:2:json", "fig1b:3:npz", "fig1b:3:json", "fig1b:4:npz", "fig1a:3:npz"]


def timed(cmd: list[str]) -> dict:
    """Run cmd under /usr/bin/time -v: wall and CPU seconds, peak RSS in MiB."""
    start = time.perf_counter()
    proc = subprocess.run(["/usr/bin/time", "-v", *cmd], capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    field = lambda name: float(re.search(rf"{name}: ([0-9.]+)", proc.stderr).group(1))
    cpu = field(r"User time \(seconds\)") + field(r"System time \(seconds\)")
    return {"wall": wall, "cpu": cpu, "peak_mib": field(r"Maximum resident set size \(kbytes\)") / 1024, "stdout": proc.stdout}


def cell(spec: str, work: Path, storm: bool) -> dict:
    name, k, ext = spec.split(":")
    system = work / f"{name}_k{k}.json"
    system.write_text(json.dumps(midpoint_system(name, int(k))) + "\n")
    out = work / f"{name}_k{k}.lts.{ext}"
    run = timed([sys.executable, "-m", "lts2smv", "build", str(system), "--nudge", "-o", str(out)])
    states, transitions = map(int, re.search(r"(\d+) states, (\d+) transitions", run["stdout"]).groups())
    row = {"cell": spec, "states": states, "transitions": transitions, "bytes": out.stat().st_size, **run}
    if storm and k == "4":
        check = timed([sys.executable, "-m", "lts2smv", "check", str(out), "--ltl", "G connectivity", "-b", "storm"])
        row["storm"] = f"{check['stdout'].strip().splitlines()[-1]} ({check['wall']:.1f} s, {check['peak_mib']:.0f} MiB)"
    out.unlink()
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", nargs="*", default=DEFAULT)
    parser.add_argument("--storm", action="store_true")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "build.md")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for spec in args.cells:
            row = cell(spec, Path(tmp), args.storm)
            print(json.dumps({k: v for k, v in row.items() if k != "stdout"}), flush=True)
            rows.append(row)
    lines = [
        "# `lts2smv build` end to end (writing included)",
        "",
        f"`python benchmarks/bench_build.py --cells {' '.join(args.cells)}{' --storm' if args.storm else ''}`",
        f"(2 cores shared with other jobs, load average at the end {os.getloadavg()[0]:.1f}; CPU = user + system of the build process and its label workers).",
        "",
        "| cell | states | transitions | wall | CPU | states/s (wall) | peak RSS | file | bytes/state | Storm `G connectivity` |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['cell']} | {r['states']:,} | {r['transitions']:,} | {r['wall']:.1f} s | {r['cpu']:.1f} s | "
            f"{r['states'] / r['wall']:,.0f} | {r['peak_mib']:.0f} MiB | {r['bytes'] / 2**20:.1f} MiB | {r['bytes'] / r['states']:.0f} | {r.get('storm', '')} |"
        )
    args.out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
