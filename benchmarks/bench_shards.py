"""Sharded builds on a Dask LocalCluster: per-shard time, peak memory, states and robot-0 rows; Storm's memory.

    python benchmarks/bench_shards.py build SYSTEM.json N [--workers W] [--out FILE.lts.npz] [--compare PLAIN.lts.npz]
    python benchmarks/bench_shards.py storm FILE.lts.npz [--arrays-only]

``build`` runs `build --shards N` in this process (the driver) through the same API as the CLI
(``sharded_build``: the low-memory merge),
records every shard's figures (measured inside the worker: wall, CPU, peak RSS of the worker
process while the shard ran, states, robot-0 rows) and the driver's phases and peak RSS, and
appends a section to benchmarks/results/shards.md. ``--compare`` checks the output is byte-identical
to a plain build's file. ``storm`` measures Storm's sparse engine on an LTS: resident memory of
the model alone (after the LTS is read) per state and per transition, and of checking
``G connectivity``.
"""
from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "shards.md"


def rss() -> int:
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def mib(n: float) -> str:
    return f"{n / 2**20:,.0f}"


class PeakAnon:
    """Peak anonymous resident memory (RssAnon: without the pages of memory-mapped files) while the block runs."""

    def __enter__(self):
        import threading

        self.peak = self._anon()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    @staticmethod
    def _anon() -> int:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith("RssAnon:"):
                    return int(line.split()[1]) * 1024
        return 0

    def _sample(self):
        while not self._stop.wait(0.02):
            self.peak = max(self.peak, self._anon())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def bench_build(args) -> str:
    from lts2smv.abstraction.dask_shards import sharded_build
    from lts2smv.errors import CoveringUndeterminedError
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.shards import PeakRss
    from lts2smv.lts_writers import write_npz
    from lts2smv.system import load_system

    system = load_system(args.system)
    out = Path(args.out or f"/tmp/bench_shards_{os.getpid()}.lts.npz")
    figures: list = []
    marks: dict = {}
    start = time.perf_counter()
    cpu0 = time.process_time()
    with PeakRss() as driver, PeakAnon() as anon:
        ev = compute_events(system)
        merged = [0]

        def on_merge(n: int) -> None:
            merged[0] += n
            if merged[0] == len(ev.intervals):
                marks["read"] = time.perf_counter()

        stages: dict = {}
        failed = None
        try:
            lts = sharded_build(system, ev, args.shards, Path(args.shard_dir or f"/tmp/bench_shards_{os.getpid()}"),
                                keep=args.shard_dir is not None, workers=args.workers, nudge=True, figures=figures,
                                on_merge=on_merge, stages=stages,
                                on_plan=lambda total, todo: marks.setdefault("plan", time.perf_counter()),
                                on_shard=lambda f: marks.__setitem__("shards", time.perf_counter()))
        except CoveringUndeterminedError as err:  # k = 4 without refinement: report how far it got
            failed = str(err)
        marks["built"] = time.perf_counter()
        if failed is None:
            write_npz(lts, out)
    end = time.perf_counter()
    same = None
    if args.compare and failed is None:
        same = Path(args.compare).read_bytes() == out.read_bytes()
    refined = [f for f in figures if "refined" in f]  # a refined shard's figures (no "states")
    figures = sorted((f for f in figures if "states" in f), key=lambda f: f["shard"])
    lines = [f"### `{Path(args.system).name}`, k = {len(system.robots)}, {args.shards} shards, "
             f"{args.workers or os.cpu_count()} workers (LocalCluster, processes)", "",
             f"`python benchmarks/bench_shards.py build {args.system} {args.shards}"
             f"{f' --workers {args.workers}' if args.workers else ''}` on {time.strftime('%Y-%m-%d %H:%M')}, "
             f"load average {os.getloadavg()[0]:.1f} at the end.", "",
             "| shard | intervals | states | robot-0 rows | wall s | CPU s | worker peak RSS MiB |",
             "|---:|---|---:|---:|---:|---:|---:|"]
    for f in figures:
        iv = lts_intervals(f)
        lines.append(f"| {f['shard']} | {iv} | {f['states']:,} | {f['rows']:,} | {f['seconds']:.1f} | {f['cpu']:.1f} | {mib(f['peak_rss'])} |")
    total_states = sum(f["states"] for f in figures)
    total_rows = sum(f["rows"] for f in figures)
    cpu_shards = sum(f["cpu"] for f in figures)
    shards_end = marks.get("shards", marks.get("plan", start))
    lines += [f"| all | | {total_states:,} | {total_rows:,} | | {cpu_shards:.1f} | max {mib(max((f['peak_rss'] for f in figures), default=0))} |", ""]
    if refined:
        lines.append(f"- refined shards: {len(refined)}, {sum(f['refined'] for f in refined):,} refined states, CPU "
                     f"{sum(f['cpu'] for f in refined):.1f} s, worker peak RSS at most "
                     f"{mib(max(f['peak_rss'] for f in refined))} MiB")
    if failed is None:
        lines.append(f"- LTS: {lts.num_states:,} reachable states, {len(lts.transitions):,} transitions; file "
                     f"{out.stat().st_size:,} bytes ({out.stat().st_size / lts.num_states:.0f} bytes/state)"
                     + ("" if same is None else f"; byte-identical to the plain build: **{'yes' if same else 'NO'}**"))
    else:
        lines.append(f"- **stopped**: {stages.get('walked', 0):,} walked states, {stages.get('reachable', 0):,} reachable, "
                     f"{stages.get('transitions_walked', 0):,} transitions (all robots, deduplicated), "
                     f"{stages.get('unsure', 0):,} reachable states with undecided covering: `{failed[:300]}`")
    steps = [("reading the shards", "read"), ("role images and transition buckets", "merged"),
             ("search", "searched"), ("renumbering", "renumbered")]
    last = shards_end
    parts = []
    for what, key in steps:
        if key in marks or key in stages:
            t = marks.get(key, stages.get(key))
            parts.append(f"{what} {t - last:.1f} s")
            last = t
    lines += [f"- wall: cluster start and shards {shards_end - start:.1f} s (shards from plan to last "
              f"{shards_end - marks.get('plan', start):.1f} s), " + ", ".join(parts)
              + (f", write {end - marks['built']:.1f} s" if failed is None else "") + f"; total {end - start:.1f} s",
              f"- driver: CPU {time.process_time() - cpu0:.1f} s, peak RSS {mib(driver.peak)} MiB, of which anonymous "
              f"(not pages of the merge's memory-mapped temporary files) at most {mib(anon.peak)} MiB", ""]
    if not args.out and out.exists():
        out.unlink()
    return "\n".join(lines)


def lts_intervals(f: dict) -> str:
    iv = f.get("intervals")
    return "" if not iv else (f"{iv[0]}–{iv[-1]}" if len(iv) > 1 else str(iv[0]))


def arrays_only(path: str):
    """What the Storm model needs of an .npz LTS (labels, transitions, names), without parsing the
    header's sequences and witnesses (which dominate reading a big file); free LTSs only."""
    from types import SimpleNamespace

    import numpy as np

    from lts2smv.naming import actions, propositions
    from lts2smv.system import default_names

    with np.load(path, allow_pickle=False) as z:
        labels, trans, k = z["labels"], z["transitions"], z["robot_intervals"].shape[1]
    names = default_names(k)
    return SimpleNamespace(names=names, actions=actions(names), propositions=propositions(names), labels=labels,
                           transitions=trans, num_states=len(labels), initial=0)


def bench_storm(args) -> str:
    import stormpy

    from lts2smv.checking.checkers import storm_formula, storm_model
    from lts2smv.exporting.common import names_for
    from lts2smv.lts import read_lts
    from lts2smv.properties import parse_property

    t = time.perf_counter()
    lts = arrays_only(args.lts) if args.arrays_only else read_lts(args.lts)
    read_s = time.perf_counter() - t
    gc.collect()
    before = rss()
    t = time.perf_counter()
    model = storm_model(lts)
    gc.collect()
    build_s = time.perf_counter() - t
    after = rss()
    prop = parse_property("G connectivity", "ltl", lts.propositions)
    formula = stormpy.parse_properties(storm_formula(prop, names_for(lts, "prism").ids))[0]
    t = time.perf_counter()
    result = stormpy.model_checking(model, formula, only_initial_states=True)
    check_s = time.perf_counter() - t
    peak = rss()
    n, m = model.nr_states, model.nr_transitions
    model_bytes = after - before
    return "\n".join([
        f"### Storm sparse engine on `{Path(args.lts).name}`", "",
        f"`python benchmarks/bench_shards.py storm {args.lts}{' --arrays-only' if args.arrays_only else ''}`: {n:,} states, {m:,} transitions "
        f"({model.nr_choices:,} choices); `G connectivity` {'holds' if result[lts.initial] else 'FAILS'}.", "",
        f"- reading the LTS file {read_s:.1f} s; building the sparse model {build_s:.1f} s; checking {check_s:.1f} s",
        f"- resident memory of the model (RSS after minus before building it): {mib(model_bytes)} MiB = "
        f"{model_bytes / n:.0f} bytes/state, {model_bytes / m:.1f} bytes/transition",
        f"- RSS after checking: {mib(peak)} MiB (the LTS as read, the model and the checker's vectors)", ""])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    b = sub.add_parser("build")
    b.add_argument("system")
    b.add_argument("shards", type=int)
    b.add_argument("--workers", type=int)
    b.add_argument("--out")
    b.add_argument("--compare")
    b.add_argument("--shard-dir", help="keep the shard files here (a rerun resumes)")
    s = sub.add_parser("storm")
    s.add_argument("lts")
    s.add_argument("--arrays-only", action="store_true", help="read only the arrays of the .npz (default robot names)")
    args = parser.parse_args()
    text = bench_build(args) if args.what == "build" else bench_storm(args)
    print(text)
    RESULTS.parent.mkdir(exist_ok=True)
    if not RESULTS.exists():
        RESULTS.write_text("# Sharded builds and Storm's memory (benchmarks/bench_shards.py)\n\n"
                           "Measured on the shared 2-core, 24 GB machine (other jobs running: see the load).\n\n")
    with open(RESULTS, "a") as handle:
        handle.write(text + "\n")


if __name__ == "__main__":
    sys.exit(main())
