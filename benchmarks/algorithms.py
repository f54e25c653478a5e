"""Navigation algorithms x Table 1 polygons x k robots -> benchmarks/results/algorithms.md.

    python benchmarks/algorithms.py                       # the default table (k = 2 on all four, k = 3 on fig1b, fig1d)
    python benchmarks/algorithms.py --systems fig1a:3 --algorithms bounce,random_walk --storm-only --append
    python benchmarks/algorithms.py --warm fig1a:3        # only fill the free-LTS cache (timed)

Robots stand at event-interval midpoints (as bench_validate.py places them), nudged when needed.
Per (system, algorithm): product states and choices, product build seconds (free LTS from the
cache; the first, uncached free build is reported per system), and per property the verdict or
value, checker and seconds. NuSMV and Storm both check G connectivity and F covering on the
product's transition graph and must agree; G F covering under weak fairness is checked by the
project's explicit fair-cycle check (lts2smv.checking.fair_cycles) and by NuSMV --fair, which
must agree wherever NuSMV runs (the script stops on a disagreement); NuSMV runs under a stated
budget (--nusmv-timeout seconds, --nusmv-memory-gb through ulimit -v) and an overrun is the
measured cell. Pmax=? [F covering] and R{"moves"}min=? [F covering] by Storm (sound value
iteration). Also: the load time of every example algorithm file, and the PRISM explicit export
time of the largest product. --free-lts SPEC=FILE uses a free LTS file built beforehand (e.g. a
refined one) instead of building the system's.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from lts2smv.algorithms.load import free_observations, load_product  # noqa: E402
from lts2smv.algorithms.mdp import export_prism  # noqa: E402
from lts2smv.algorithms.parser import load_algorithm  # noqa: E402
from lts2smv.algorithms.queries import format_value, parse_query, run_queries  # noqa: E402
from lts2smv.checking.checkers import find_nusmv, run_nusmv, run_storm  # noqa: E402
from lts2smv.checking.fair_cycles import gf_fair_holds  # noqa: E402
from lts2smv.errors import CheckerError  # noqa: E402
from lts2smv.properties import parse_property  # noqa: E402

ALGS = ROOT / "examples" / "algorithms"
DEFAULT_SYSTEMS = ["fig1a:2", "fig1b:2", "fig1c:2", "fig1d:2", "fig1b:3", "fig1d:3"]
NUSMV_LIMIT = 150_000


def system_file(spec: str, folder: Path) -> Path:
    """benchmarks/polygons/NAME.json with K robots at event-interval midpoints, as a system file."""

    name, k = spec.split(":")
    from systems import thirds_system

    polygon, robots, ev = thirds_system(name, int(k))
    path = folder / f"{name}_{k}.json"
    path.write_text(json.dumps({"polygon": polygon, "robots": robots}))
    return path


def timed(f):
    t = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t


def yn(v: bool) -> str:
    return "holds" if v else "fails"


class Budget:
    """NuSMV's budget: states it is tried on, seconds, and memory (ulimit -v through a wrapper script)."""

    def __init__(self, limit: int, timeout: float, memory_gb: float, folder: Path):
        self.limit, self.timeout, self.memory_gb = limit, timeout, memory_gb
        self.binary, self.log = None, folder / "nusmv-budget.err"
        nusmv = find_nusmv()
        if nusmv:
            wrapper = folder / "nusmv-budget.sh"
            wrapper.write_text(f"#!/bin/sh\nulimit -v {int(memory_gb * 1024 * 1024)}\n'{nusmv}' \"$@\" 2> '{self.log}'\n"
                               f"rc=$?\ncat '{self.log}' >&2\nexit $rc\n")
            wrapper.chmod(0o755)
            self.binary = str(wrapper)

    def run(self, lts, props, fair: bool = False):
        """(results or None, seconds, note when it did not finish)."""
        try:
            out, s = timed(lambda: run_nusmv(lts, props, fair=fair, encoding="factored", timeout=self.timeout,
                                             binary=self.binary))
            return out, s, ""
        except CheckerError as err:
            text = str(err)
            if "did not finish" in text:
                return None, self.timeout, f"timeout after {self.timeout:g} s"
            err = self.log.read_text(errors="replace") if self.log.exists() else ""
            if "out of memory" in err.lower():
                return None, 0.0, f"out of memory ({self.memory_gb:g} GB budget)"
            return None, 0.0, f"failed within the budget: {(err.strip() or text)[-120:]}"


def run_cell(path: Path, alg: Path, cache: Path, storm_only: bool, budget: Budget) -> list[str]:
    loaded, build_s = timed(lambda: load_product(path, alg, nudge=True, cache_dir=cache))
    product, lts = loaded.product, loaded.lts
    qual = [parse_property(t, "ltl", lts.propositions) for t in ("G connectivity", "F covering")]
    fair = [parse_property("G F covering", "ltl", lts.propositions)]
    storm, storm_s = timed(lambda: run_storm(lts, qual))
    explicit, explicit_s = timed(lambda: gf_fair_holds(lts, lts.holds("covering")))
    cells = []
    nusmv = gf = None
    nusmv_s = gf_s = 0.0
    note = "--storm-only" if storm_only else f"NuSMV skipped: over {budget.limit:,} states"
    if not storm_only and product.num_states <= budget.limit:
        nusmv, nusmv_s, note = budget.run(lts, qual)
        if nusmv is not None:
            gf, gf_s, note = budget.run(lts, fair, fair=True)
    if nusmv is not None:
        if not all(a.holds == b.holds for a, b in zip(nusmv, storm)):
            raise SystemExit(f"NuSMV and Storm disagree on {path.name} x {alg.stem}")
        cells += [f"{yn(r.holds)} (NuSMV = Storm)" for r in storm]
    else:
        cells += [f"{yn(r.holds)} (Storm; NuSMV: {note})" for r in storm]
    if gf is not None:
        if gf[0].holds != explicit:
            raise SystemExit(f"NuSMV --fair and the explicit fair-cycle check disagree on {path.name} x {alg.stem}")
        cells.append(f"{yn(explicit)} (NuSMV = explicit, fair)")
    else:
        cells.append(f"{yn(explicit)} (explicit, fair; NuSMV: {note})")
    check_note = (f"NuSMV {nusmv_s + gf_s:.1f}, " if nusmv is not None or note.startswith("timeout") else "") + \
        f"Storm {storm_s:.1f}, explicit fair {explicit_s:.1f}"
    qs = [parse_query(q, lts.propositions, product.is_dtmc) for q in
          ("Pmax=? [F covering]", 'R{"moves"}min=? [F covering]')]
    answers, q_s = timed(lambda: run_queries(product, qs, lts=lts))
    cells += [format_value(a.value) for a in answers]
    check_note += f", queries {q_s:.1f}"
    return [path.stem.replace("_", ":"), alg.stem, f"{product.num_states:,}", f"{len(product.act_src):,}",
            f"{build_s:.1f}", *cells, check_note]


def phases(path: Path, alg: Path, cache: Path, out: str, what: str) -> None:
    """One line per phase (wall s, CPU s, peak RSS) of: cache load, product, skeleton, Storm checks, queries."""
    from lts2smv.algorithms.product import build_product
    from lts2smv.algorithms.skeleton import product_lts

    lines, clock = [], [time.perf_counter(), time.process_time()]

    def mark(name: str) -> None:
        wall, cpu = time.perf_counter(), time.process_time()
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
        lines.append(f"  - {name}: {wall - clock[0]:.1f} s wall, {cpu - clock[1]:.1f} s CPU, peak RSS {peak} MB")
        print(lines[-1], flush=True)
        clock[:] = [wall, cpu]

    table = free_observations(path, nudge=True, cache_dir=cache)
    mark("load the cached free LTS")
    product = build_product(table.lts, load_algorithm(alg), table)
    mark(f"product ({product.num_states:,} states, {len(product.act_src):,} choices)")
    lts = product_lts(product)
    mark("skeleton LTS")
    qual = [parse_property(t, "ltl", lts.propositions) for t in ("G connectivity", "F covering")]
    run_storm(lts, qual)
    mark("Storm: G connectivity, F covering")
    qs = [parse_query(q, lts.propositions, product.is_dtmc) for q in ("Pmax=? [F covering]", 'R{"moves"}min=? [F covering]')]
    run_queries(product, qs, lts=lts)
    mark("Storm: Pmax=? [F covering], R{\"moves\"}min=? [F covering] (one model)")
    with open(out, "a") as handle:
        handle.write(f"- Phases of {what} (`--phases`):\n" + "\n".join(lines) + "\n")


HEADER = ("| system | algorithm | product states | choices | build s (cached free LTS) | G connectivity | F covering | "
          "G F covering (fair) | Pmax=? [F covering] | R{\"moves\"}min=? [F covering] | check s |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--systems", default=",".join(DEFAULT_SYSTEMS))
    ap.add_argument("--algorithms", default="all")
    ap.add_argument("--storm-only", action="store_true")
    ap.add_argument("--append", action="store_true", help="add rows to the existing results file")
    ap.add_argument("--warm", default=None, help="only build the free LTS of this system into the cache")
    ap.add_argument("--export", default=None, help="SYSTEM:ALGORITHM whose product is exported to PRISM explicit (timed)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "algorithms.md"))
    ap.add_argument("--nusmv-limit", type=int, default=NUSMV_LIMIT, help="largest product NuSMV is tried on")
    ap.add_argument("--nusmv-timeout", type=float, default=1800.0, help="NuSMV's time budget per call (s)")
    ap.add_argument("--nusmv-memory-gb", type=float, default=6.0, help="NuSMV's memory budget (ulimit -v)")
    ap.add_argument("--explicit-fair", action="store_true",
                    help="only the explicit fair-cycle verdict of G F covering per (system, algorithm), printed")
    ap.add_argument("--phases", default=None, help="SYSTEM:ALGORITHM: CPU and wall seconds of each phase, cached free LTS")
    ap.add_argument("--free-lts", action="append", default=[], help="SPEC=FILE: this system's free LTS file (e.g. refined)")
    args = ap.parse_args()
    prebuilt = dict(item.split("=", 1) for item in args.free_lts)
    cache = Path(os.environ.get("LTS2SMV_CACHE", Path.home() / ".cache" / "lts2smv" / "lts"))
    folder = Path(tempfile.mkdtemp(prefix="lts2smv-bench-"))
    if args.warm:
        path = system_file(args.warm, folder)
        table, s = timed(lambda: free_observations(path, nudge=True, cache_dir=cache))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
        print(f"{args.warm}: free LTS {table.size:,} states in {s:.1f} s (cache: {cache}), peak RSS {peak} MB")
        return
    if args.phases:
        spec, alg = args.phases.rsplit(":", 1)
        phases(system_file(spec, folder), ALGS / f"{alg}.toml", cache, args.out, f"{spec} x {alg}")
        return
    if args.export:
        spec, alg = args.export.rsplit(":", 1)
        path = system_file(spec, folder)
        loaded, build_s = timed(lambda: load_product(path, ALGS / f"{alg}.toml", nudge=True, cache_dir=cache))
        _, export_s = timed(lambda: export_prism(loaded.product, folder / "product", lts=loaded.lts))
        size = sum(p.stat().st_size for p in folder.glob("product.*"))
        line = (f"- PRISM explicit export of {spec} x {alg}: {loaded.product.num_states:,} states, "
                f"{len(loaded.product.act_src):,} choices, {size / 1e6:.0f} MB in {export_s:.1f} s "
                f"(product built in {build_s:.1f} s from the cached free LTS)")
        print(line)
        with open(args.out, "a") as handle:
            handle.write(line + "\n")
        return
    algs = sorted(ALGS.glob("*.toml")) if args.algorithms == "all" else [ALGS / f"{a}.toml" for a in args.algorithms.split(",")]
    lines = []
    if not args.append:
        loads = []
        for alg in sorted(ALGS.glob("*.toml")):
            _, s = timed(lambda: load_algorithm(alg))
            loads.append(f"{alg.stem} {s * 1000:.1f} ms")
        lines += ["# Navigation algorithms on the Table 1 polygons", "",
                  f"Command: `python benchmarks/algorithms.py` (then the rows and lines marked below); "
                  f"{os.cpu_count()} cores, nice 10.", "",
                  "Example files load in: " + ", ".join(loads) + " (target: each <= 100 ms).", "",
                  HEADER, "|" + "---|" * 11]
    mode = "a" if args.append else "w"
    with open(args.out, mode) as handle:  # rows are appended as they are measured
        handle.write("\n".join(lines) + ("\n" if lines else ""))
    if args.explicit_fair:
        for spec in args.systems.split(","):
            path = Path(prebuilt[spec]) if spec in prebuilt else system_file(spec, folder)
            for alg in algs:
                loaded = load_product(path, alg, nudge=True, cache_dir=cache)
                verdict, s = timed(lambda: gf_fair_holds(loaded.lts, loaded.lts.holds("covering")))
                print(f"{spec} | {alg.stem} | {loaded.product.num_states} | {yn(verdict)} | {s:.2f} s", flush=True)
        return
    budget = Budget(args.nusmv_limit, args.nusmv_timeout, args.nusmv_memory_gb, folder)
    for spec in args.systems.split(","):
        path = Path(prebuilt[spec]) if spec in prebuilt else system_file(spec, folder)
        table, free_s = timed(lambda: free_observations(path, nudge=True, cache_dir=cache))
        print(f"{spec}: free LTS {table.size:,} states, {free_s:.1f} s", flush=True)
        for alg in algs:
            try:
                row = run_cell(path, alg, cache, args.storm_only, budget)
            except Exception as err:  # report the cell, keep going
                row = [spec, alg.stem, "-", "-", "-", f"error: {str(err).splitlines()[0][:120]}", "", "", "", "", ""]
            row[0] = f"{spec} ({table.size:,} free, {free_s:.1f} s)"
            print(" | ".join(row), flush=True)
            with open(args.out, "a") as handle:
                handle.write("| " + " | ".join(row) + " |\n")


if __name__ == "__main__":
    main()
