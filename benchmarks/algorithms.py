"""Navigation algorithms x Table 1 polygons x k robots -> benchmarks/results/algorithms.md.

    python benchmarks/algorithms.py                       # the default table (k = 2 on all four, k = 3 on fig1b, fig1d)
    python benchmarks/algorithms.py --systems fig1a:3 --algorithms bounce,random_walk --storm-only --append
    python benchmarks/algorithms.py --warm fig1a:3        # only fill the free-LTS cache (timed)

Robots stand at event-interval midpoints (as bench_validate.py places them), nudged when needed.
Per (system, algorithm): product states and choices, product build seconds (free LTS from the
cache; the first, uncached free build is reported per system), and per property the verdict or
value, checker and seconds. NuSMV and Storm both check G connectivity and F covering on the
product's transition graph and must agree; G F covering is checked by NuSMV under weak
fairness (--fair); Pmax=? [F covering] and R{"moves"}min=? [F covering] by Storm (sound value
iteration). Also: the load time of every example algorithm file, and the PRISM explicit export
time of the largest product.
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
from lts2smv.checking.checkers import run_nusmv, run_storm  # noqa: E402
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


def run_cell(path: Path, alg: Path, cache: Path, storm_only: bool) -> list[str]:
    loaded, build_s = timed(lambda: load_product(path, alg, nudge=True, cache_dir=cache))
    product, lts = loaded.product, loaded.lts
    qual = [parse_property(t, "ltl", lts.propositions) for t in ("G connectivity", "F covering")]
    fair = [parse_property("G F covering", "ltl", lts.propositions)]
    storm, storm_s = timed(lambda: run_storm(lts, qual))
    cells = []
    if not storm_only and product.num_states <= NUSMV_LIMIT:
        nusmv, nusmv_s = timed(lambda: run_nusmv(lts, qual, encoding="factored", timeout=1800))
        agree = [a.holds == b.holds for a, b in zip(nusmv, storm)]
        if not all(agree):
            raise SystemExit(f"NuSMV and Storm disagree on {path.name} x {alg.stem}")
        for r in storm:
            cells.append(f"{yn(r.holds)} (NuSMV = Storm)")
        gf, gf_s = timed(lambda: run_nusmv(lts, fair, fair=True, encoding="factored", timeout=1800))
        cells.append(f"{yn(gf[0].holds)} (NuSMV, fair)")
        check_note = f"NuSMV {nusmv_s + gf_s:.1f}, Storm {storm_s:.1f}"
    else:
        for r in storm:
            cells.append(f"{yn(r.holds)} (Storm)")
        cells.append("not run (NuSMV skipped: size)" if not storm_only else "not run (--storm-only)")
        check_note = f"Storm {storm_s:.1f}"
    qs = [parse_query(q, lts.propositions, product.is_dtmc) for q in
          ("Pmax=? [F covering]", 'R{"moves"}min=? [F covering]')]
    answers, q_s = timed(lambda: run_queries(product, qs, lts=lts))
    cells += [format_value(a.value) for a in answers]
    check_note += f", queries {q_s:.1f}"
    return [path.stem.replace("_", ":"), alg.stem, f"{product.num_states:,}", f"{len(product.act_src):,}",
            f"{build_s:.1f}", *cells, check_note]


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
    args = ap.parse_args()
    cache = Path(os.environ.get("LTS2SMV_CACHE", Path.home() / ".cache" / "lts2smv" / "lts"))
    folder = Path(tempfile.mkdtemp(prefix="lts2smv-bench-"))
    if args.warm:
        path = system_file(args.warm, folder)
        table, s = timed(lambda: free_observations(path, nudge=True, cache_dir=cache))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
        print(f"{args.warm}: free LTS {table.size:,} states in {s:.1f} s (cache: {cache}), peak RSS {peak} MB")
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
    for spec in args.systems.split(","):
        path = system_file(spec, folder)
        table, free_s = timed(lambda: free_observations(path, nudge=True, cache_dir=cache))
        print(f"{spec}: free LTS {table.size:,} states, {free_s:.1f} s", flush=True)
        for alg in algs:
            try:
                row = run_cell(path, alg, cache, args.storm_only)
            except Exception as err:  # report the cell, keep going
                row = [spec, alg.stem, "-", "-", "-", f"error: {str(err).splitlines()[0][:120]}", "", "", "", "", ""]
            row[0] = f"{spec} ({table.size:,} free, {free_s:.1f} s)"
            print(" | ".join(row), flush=True)
            with open(args.out, "a") as handle:
                handle.write("| " + " | ".join(row) + " |\n")


if __name__ == "__main__":
    main()
