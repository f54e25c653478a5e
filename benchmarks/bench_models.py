"""Export size/time and NuSMV / Storm build+check time, per NuSMV encoding; writes results/models.md.

    python benchmarks/bench_models.py [--sizes 1000,10000,100000] [--factored-sizes 1000,10000]
        [--storm-sizes ...,1000000] [--real fig1b,fig1d,fig1a,fig1c]  (also: lshape, lemma1_counterexample) [--nusmv-timeout 900]

Random LTSs (3 moves per state to uniform random states) and the LTSs of real robot systems
(benchmarks/polygons/*.json, examples/*.json, built with the free policy). NuSMV time is reported
as wall clock and as the CPU time of the NuSMV process (user+sys of the child): the machine may be
shared, and CPU time is what the run costs. Peak memory is the child's maximum resident set size.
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

from lts2smv.checking.checkers import find_nusmv, run_nusmv, run_storm
from lts2smv.errors import CheckerError
from lts2smv.exporting.formats import export
from lts2smv.lts import LTS
from lts2smv.properties import parse_property

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROPS = [("ltl", "G connectivity"), ("ctl", "AG EF covering"), ("ltl", "G F covering")]
REAL = {"fig1a": HERE / "polygons" / "fig1a.json", "fig1b": HERE / "polygons" / "fig1b.json",
        "fig1c": HERE / "polygons" / "fig1c.json", "fig1d": HERE / "polygons" / "fig1d.json",
        "lshape": ROOT / "examples" / "lshape.json", "lemma1_counterexample": ROOT / "examples" / "lemma1_counterexample.json"}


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


def child_usage() -> tuple[float, float]:
    """(CPU seconds, max RSS in MB) of all finished children so far."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024


def bench_nusmv(name: str, lts: LTS, props, encoding: str, timeout: float, rows: list) -> None:
    cpu0, _ = child_usage()
    t = time.perf_counter()
    try:
        res = run_nusmv(lts, props, timeout=timeout, encoding=encoding)
        verdicts = " ".join("T" if r.holds else "F" for r in res)
    except CheckerError as err:
        verdicts = f"error: {err}"[:70]
    wall = time.perf_counter() - t
    cpu, rss = child_usage()
    rows.append((name, lts.num_states, len(lts.transitions), encoding, wall, cpu - cpu0, rss, verdicts))
    print("nusmv", rows[-1], flush=True)


def bench_storm(name: str, lts: LTS, props, via: str, rows: list) -> None:
    t, c = time.perf_counter(), time.process_time()
    res = run_storm(lts, props, via=via)
    rows.append((name, lts.num_states, via, time.perf_counter() - t, time.process_time() - c, " ".join("T" if r.holds else "F" for r in res)))
    print("storm", rows[-1], flush=True)


def write_results(args, rows_export, rows_nusmv, rows_storm) -> None:
    cmd = (f"python benchmarks/bench_models.py --sizes {args.sizes} --factored-sizes {args.factored_sizes} --storm-sizes {args.storm_sizes} "
           f"--storm-file-sizes {args.storm_file_sizes} --real {args.real}")
    out = ["# Model export and checking benchmarks", "",
           f"Command: `{cmd}`  ",
           f"Machine: {platform.machine()}, {__import__('os').cpu_count()} cores (shared with other jobs: wall times are inflated, "
           f"CPU times are the real cost), Python {platform.python_version()}, NuSMV 2.5.4, stormpy 2.0.0.  ",
           "LTSs: `random N` = N states, 3 moves each to uniformly random states; the others are the real LTSs of "
           "benchmarks/polygons/*.json and examples/*.json (free policy). Properties: "
           + "; ".join(f"{k} `{t}`" for k, t in PROPS) + ".", "",
           "## Export", "",
           "| LTS | states | format | bytes | seconds | MB/s |", "|---|---:|---|---:|---:|---:|"]
    out += [f"| {name} | {n} | {f} | {b} | {s:.2f} | {r:.1f} |" for name, n, f, b, s, r in rows_export]
    out += ["", "## NuSMV 2.5.4 (export + parse + build + 3 checks + traces, one run), per encoding", "",
            "| LTS | states | transitions | encoding | wall s | NuSMV CPU s | peak RSS of NuSMV runs so far (MB) | verdicts |",
            "|---|---:|---:|---|---:|---:|---:|---|"]
    out += [f"| {name} | {n} | {t} | {e} | {w:.1f} | {c:.1f} | {m:.0f} | {v} |" for name, n, t, e, w, c, m, v in rows_nusmv]
    out += ["", "## Storm (stormpy 2.0.0, 3 checks): model built in memory from the arrays, or parsed from the PRISM-language export", "",
            "| LTS | states | model from | wall s | CPU s (this process) | verdicts |", "|---|---:|---|---:|---:|---|"]
    out += [f"| {name} | {n} | {'arrays' if via == 'memory' else 'prism-lang file'} | {w:.1f} | {c:.1f} | {v} |" for name, n, via, w, c, v in rows_storm]
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "models.md").write_text("\n".join(out) + "\n")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--factored-sizes", default="1000,10000", help="random sizes also run with --encoding factored")
    ap.add_argument("--storm-sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--storm-file-sizes", default="1000,10000", help="random sizes (and real LTSs up to the largest) also checked through the PRISM-language file")
    ap.add_argument("--real", default="fig1b,fig1d,fig1a,fig1c")
    ap.add_argument("--nusmv-timeout", type=float, default=900)
    args = ap.parse_args()
    ints = lambda text: [int(x) for x in text.split(",") if x]
    sizes, factored_sizes, storm_sizes, file_sizes = ints(args.sizes), ints(args.factored_sizes), ints(args.storm_sizes), ints(args.storm_file_sizes)
    real = [x for x in args.real.split(",") if x]
    rows_export, rows_nusmv, rows_storm = [], [], []
    have_nusmv = find_nusmv() is not None
    with tempfile.TemporaryDirectory() as tmp:
        from lts2smv.abstraction.build import load_lts

        cases = [(key, lambda key=key: load_lts(REAL[key])) for key in real]
        cases += [(f"random {n}", lambda n=n: random_lts(n)) for n in sorted(set(sizes) | set(storm_sizes))]
        for name, make in cases:
            lts = make()
            n = lts.num_states
            is_random = name.startswith("random")
            props = [parse_property(t, k, lts.propositions) for k, t in PROPS]
            encodings = ["flat", "factored"] if (not is_random or n in factored_sizes) else ["flat"]
            for fmt, enc in [("nusmv", e) for e in encodings] + [("prism", None), ("prism-lang", None), ("aut", None)]:
                t = time.perf_counter()
                written = export(lts, fmt, Path(tmp) / f"m.{fmt}", props, **({"encoding": enc} if enc else {}))
                dt = time.perf_counter() - t
                size = sum(written.values())
                label = f"nusmv {enc}" if enc else fmt
                rows_export.append((name, n, label, size, dt, size / dt / 1e6))
                print("export", rows_export[-1], flush=True)
            if have_nusmv and (not is_random or n in sizes):
                for enc in encodings:
                    bench_nusmv(name, lts, props, enc, args.nusmv_timeout, rows_nusmv)
            if not is_random or n in storm_sizes:
                bench_storm(name, lts, props, "memory", rows_storm)
            if n in file_sizes or (not is_random and n <= max(file_sizes, default=0)):
                bench_storm(name, lts, props, "prism", rows_storm)
            write_results(args, rows_export, rows_nusmv, rows_storm)  # after every LTS: partial runs keep their rows
    return 0


if __name__ == "__main__":
    sys.exit(main())
