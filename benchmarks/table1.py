"""Reproduce Table 1 of the paper: state counts of four polygons for k = 1..4 robots.

    python benchmarks/table1.py                 # k = 1..4, writes benchmarks/results/table1.md
    python benchmarks/table1.py --max-k 3 --budget 120
    python benchmarks/table1.py --anonymous     # also states up to permutation of robots

Every cell (polygon, k) runs ``lts2smv.abstraction.count.count_states`` in a fresh process (two at a
time, one per core), so its wall time and peak resident memory (``ru_maxrss`` of that
process) belong to that cell alone. The events of each polygon are computed once, in the
parent's pool, and handed to the cells; their time is reported separately. A cell that
exceeds the per-cell budget is stopped by an interval timer inside its worker and recorded as
"over budget"; a k that ``count_states`` does not support (``InputError``) is recorded as
"not computed". Nothing here counts states itself.

Columns: measured count, the paper's number, the labelled lower bound |I|^k (each robot's
interval can be chosen independently), the multiset lower bound C(|I|+k-1, k) that any count
of indistinguishable robots must reach, and Lemma 2's recursion T(1) = |I|,
T(k) = T(k-1)^2 + |Pref|^2 as a rough upper-bound column.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import resource
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, as_completed, wait
from queue import Empty
from dataclasses import dataclass, field
from itertools import permutations
from math import comb, factorial
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

POLYGONS = {
    "a": HERE / "polygons" / "fig1a.json",
    "b": HERE / "polygons" / "fig1b.json",
    "c": HERE / "polygons" / "fig1c.json",
    "d": HERE / "polygons" / "fig1d.json",
}

PAPER: dict[str, tuple[int, int, int, int]] = {
    "a": (133, 3_389, 233_683, 363_719_760),
    "b": (23, 406, 9_674, 482_640),
    "c": (135, 4_254, 308_706, 418_697_132),
    "d": (84, 2_481, 137_806, 61_352_369),
}

RESULTS = HERE / "results" / "table1.md"


# -- bounds ------------------------------------------------------------------------------------
def lemma2_bound(events: int, reflex: int, k: int) -> int:
    """T(1) = |I|, T(k) = T(k-1)^2 + |Pref|^2 (the O(|Pref|^2) term taken with constant 1)."""
    t = events
    for _ in range(2, k + 1):
        t = t * t + reflex * reflex
    return t


def labelled_lower(events: int, k: int) -> int:
    return events**k


def multiset_lower(events: int, k: int) -> int:
    """Multisets of k intervals: a lower bound for robots that cannot be told apart."""
    return comb(events + k - 1, k)


# -- anonymous states -----------------------------------------------------------------------------
def canonical_key(key: tuple[int, ...], k: int, comparisons: dict, perms: list[tuple[int, ...]]) -> tuple[int, ...]:
    """The least key over all relabellings of the robots.

    A key is (interval of robot 0..k-1, bits of pair (0,1), (0,2), ..., (1,2), ...); bit c of
    pair (i, j) says whether comparison c of comparisons[(a_i, a_j)] -- mover ``first`` of
    robot i against mover ``second`` of robot j -- has robot i's mover after robot j's. Robot
    positions are generic, so for the swapped pair the answer is the complement, read off the
    comparison (second, first) of comparisons[(a_j, a_i)].
    """
    intervals = key[:k]
    slots = [(i, j) for i in range(k) for j in range(i + 1, k)]
    bits = dict(zip(slots, key[k:]))

    def after(i: int, j: int, mi: int, mj: int) -> bool:
        """Does mover mi of robot i lie after mover mj of robot j (old labels)?"""
        if i < j:
            comps = comparisons[(intervals[i], intervals[j])]
            c = comps.index((mi, mj))
            return bool(bits[(i, j)] >> c & 1)
        return not after(j, i, mj, mi)

    best = None
    for p in perms:  # new robot r is old robot p[r]
        new_iv = tuple(intervals[p[r]] for r in range(k))
        new_bits = []
        for r, s in slots:
            i, j = p[r], p[s]
            comps = comparisons.get((new_iv[r], new_iv[s]), ())
            b = 0
            for c, (mf, ms) in enumerate(comps):
                if after(i, j, mf, ms):
                    b |= 1 << c
            new_bits.append(b)
        cand = (*new_iv, *new_bits)
        if best is None or cand < best:
            best = cand
    return best


def anonymous_from_count(states: int, k: int) -> int:
    """States up to relabelling: the robots stand at distinct points, so no relabelling other than
    the identity fixes a state, every orbit has k! states and Burnside's count is states / k!."""
    q, r = divmod(states, factorial(k))
    if r:
        raise AssertionError(f"{states} labelled states are not a multiple of {k}! = {factorial(k)}")
    return q


def anonymous_orbits(ev, k: int) -> int:
    """The same number by brute force (k <= 3): distinct least relabelled keys of all states."""
    from lts2smv.abstraction.statespace import Walker

    if k == 1:
        return len(ev.events)
    comparisons = {key: tuple((c.first, c.second) for c in v) for key, v in ev.comparisons.items()}
    perms = list(permutations(range(k)))
    keys = Walker(ev, k).run(movers=[0]).keys
    return len({canonical_key(key, k, comparisons, perms) for key in keys})


# -- workers ----------------------------------------------------------------------------------
class OverBudget(Exception):
    pass


def _alarm(signum, frame):  # pragma: no cover - only runs on timeout
    raise OverBudget()


def _rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB


def events_worker(name: str, path: str) -> dict:
    from lts2smv.abstraction.events import compute_events
    from lts2smv.system import load_system
    from lts2smv.geometry.windows import reflex_vertices

    start = time.perf_counter()
    system = load_system(path, require_robots=False)
    ev = compute_events(system)
    ev.comparisons  # computed once here, pickled with the events
    return {
        "name": name,
        "ev": ev,
        "n": system.n,
        "reflex": len(reflex_vertices(system.vertices)),
        "events": len(ev.events),
        "seconds": time.perf_counter() - start,
    }


def cell_worker(name: str, ev, k: int, budget: float, anonymous: bool, queue=None) -> dict:
    from lts2smv.abstraction.count import count_states
    from lts2smv.errors import InputError

    def tick(n: int) -> None:
        if queue is not None:
            queue.put((name, k, n))

    base_rss = _rss_bytes()
    out = {"name": name, "k": k, "states": None, "status": "ok", "seconds": 0.0, "rss": 0, "base_rss": base_rss, "anonymous": None}
    if budget > 0:
        signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, budget)
    start = time.perf_counter()
    try:
        out["states"] = count_states(ev, k, progress=tick)
        out["seconds"] = time.perf_counter() - start
        if anonymous:
            out["anonymous"] = anonymous_from_count(out["states"], k)
    except OverBudget:
        out["status"] = f"over budget (> {budget:g} s)"
    except InputError as err:
        out["status"] = "not computed"
        out["reason"] = str(err)
    except MemoryError:
        out["status"] = "out of memory"
    finally:
        if budget > 0:
            signal.setitimer(signal.ITIMER_REAL, 0)
        if not out["seconds"]:
            out["seconds"] = time.perf_counter() - start
        out["rss"] = _rss_bytes()
    return out


# -- formatting --------------------------------------------------------------------------------
def fmt_int(x: int | None) -> str:
    return "—" if x is None else f"{x:,}"


def fmt_big(x: int) -> str:
    return f"{x:,}" if x < 10**12 else f"{x:.3e}"


def fmt_mib(b: int) -> str:
    return f"{b / 2**20:,.0f} MiB"


@dataclass
class Run:
    polys: dict[str, dict] = field(default_factory=dict)
    cells: dict[tuple[str, int], dict] = field(default_factory=dict)


def cell_text(cell: dict) -> str:
    return fmt_int(cell["states"]) if cell["status"] == "ok" else cell["status"]


def markdown(run: Run, max_k: int, anonymous: bool, command: str, wall: float, budget: float, load: tuple[float, float]) -> str:
    lines = [
        "# Table 1: measured state counts beside the paper's",
        "",
        f"Produced by `{command}` (wall time {wall:.1f} s for the whole run, "
        f"{os.cpu_count()} CPUs, per-cell budget {'none' if budget <= 0 else f'{budget:g} s'}; "
        f"1-minute load average {load[0]:.1f} at the start and {load[1]:.1f} at the end -- other jobs "
        "on the machine slow every cell down).",
        "",
        "## Polygons",
        "",
        "| polygon | file | n | reflex | I | events time |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for name, p in run.polys.items():
        lines.append(f"| ({name}) | `{POLYGONS[name].relative_to(ROOT)}` | {p['n']} | {p['reflex']} | {p['events']} | {p['seconds']:.2f} s |")
    lines += ["", "## Counts (labelled robots)", ""]
    head = "| polygon | " + " | ".join(f"k={k} measured | k={k} paper" for k in range(1, max_k + 1)) + " |"
    lines += [head, "|---|" + "---:|---:|" * max_k]
    for name in run.polys:
        row = [f"({name})"]
        for k in range(1, max_k + 1):
            row += [cell_text(run.cells[(name, k)]), f"{PAPER[name][k - 1]:,}"]
        lines.append("| " + " | ".join(row) + " |")
    lines += [
        "",
        "## Each cell: bounds, time, memory",
        "",
        "`|I|^k` is the labelled lower bound, `C(|I|+k-1,k)` the lower bound for indistinguishable "
        "robots, `T(k)` Lemma 2's recursion. `paper ≥ |I|^k?` says whether the published number "
        "could be a labelled count of a polygon with the published k = 1 count. Peak RSS is the "
        "cell's process (Python, numpy and lts2smv alone take the baseline); bytes/state uses "
        "peak minus baseline.",
        "",
        "| polygon | k | measured | paper | \\|I\\|^k | C(\\|I\\|+k-1,k) | T(k) | paper ≥ \\|I\\|^k? | paper ≥ C? | measured ≥ \\|I\\|^k? | measured ≤ T(k)? | time | states/s | peak RSS | bytes/state |"
        + (" anonymous |" if anonymous else ""),
        "|---|---:|---:|---:|---:|---:|---:|---|---|---|---|---:|---:|---:|---:|" + ("---:|" if anonymous else ""),
    ]
    for name, p in run.polys.items():
        I, R = p["events"], p["reflex"]
        for k in range(1, max_k + 1):
            c = run.cells[(name, k)]
            paper = PAPER[name][k - 1]
            lo, ms, up = labelled_lower(I, k), multiset_lower(I, k), lemma2_bound(I, R, k)
            ok = c["status"] == "ok"
            rate = f"{c['states'] / c['seconds']:,.0f}" if ok and c["seconds"] > 0 else "—"
            bps = f"{max(0, c['rss'] - c['base_rss']) / c['states']:,.0f}" if ok and c["states"] else "—"
            meas_ok = ("yes" if c["states"] >= lo else "**no**") if ok else "—"
            meas_up = ("yes" if c["states"] <= up else "**no**") if ok else "—"
            row = [
                f"({name})", str(k), cell_text(c), f"{paper:,}", fmt_big(lo), fmt_big(ms), fmt_big(up),
                "yes" if paper >= lo else "**no**", "yes" if paper >= ms else "**no**", meas_ok, meas_up,
                f"{c['seconds']:.2f} s", rate, fmt_mib(c["rss"]), bps,
            ]
            if anonymous:
                row.append(fmt_int(c.get("anonymous")))
            lines.append("| " + " | ".join(row) + " |")
    notes = sorted({c["reason"] for c in run.cells.values() if c.get("reason")})
    if notes:
        lines += ["", "Cells marked \"not computed\": " + "; ".join(f"`{n}`" for n in notes)]
    if anonymous:
        lines += [
            "",
            "Anonymous counts are states up to relabelling the robots. Robots stand at distinct "
            "points, so only the identity relabelling fixes a state; every orbit has k! states and "
            "Burnside gives count(k) / k!. `anonymous_orbits` (enumerating the states of "
            "`Walker(ev, k)` and taking each one's least relabelled key) confirms this for k <= 3 in "
            "`tests/test_table1.py`.",
        ]
    else:
        lines += ["", "Anonymous counts were not requested for this run (`--anonymous`)."]
    return "\n".join(lines) + "\n"


def console_table(run: Run, max_k: int, anonymous: bool):
    from rich.table import Table

    t = Table(title="Table 1: measured (paper)")
    t.add_column("polygon")
    t.add_column("|I|", justify="right")
    for k in range(1, max_k + 1):
        t.add_column(f"k={k}", justify="right")
    for name, p in run.polys.items():
        cells = []
        for k in range(1, max_k + 1):
            c = run.cells[(name, k)]
            text = f"{cell_text(c)}\n({PAPER[name][k - 1]:,})\n{c['seconds']:.1f} s, {fmt_mib(c['rss'])}"
            if anonymous and c.get("anonymous") is not None:
                text += f"\nanon {c['anonymous']:,}"
            cells.append(text)
        t.add_row(f"({name})", str(p["events"]), *cells)
    return t


# -- main ------------------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    from lts2smv.abstraction.count import progress_total
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--max-k", type=int, default=4, help="largest number of robots (default 4)")
    ap.add_argument("--budget", type=float, default=600.0, help="per-cell time budget in seconds, 0 for none (default 600)")
    ap.add_argument("--anonymous", action="store_true", help="also count states up to permutation of robots")
    ap.add_argument("--only", default="abcd", help="polygons to run, e.g. 'ab' (default abcd)")
    ap.add_argument("--out", type=Path, default=RESULTS, help=f"markdown output (default {RESULTS.relative_to(ROOT)})")
    ap.add_argument("--workers", type=int, default=2, help="parallel processes (default 2, one per core)")
    args = ap.parse_args(argv)
    if not 1 <= args.max_k <= 4:
        ap.error("--max-k must be 1 to 4")
    names = [n for n in "abcd" if n in args.only]
    command = "python benchmarks/table1.py" + "".join(f" {a}" for a in (argv if argv is not None else sys.argv[1:]))
    console = Console()
    run = Run()
    ctx = multiprocessing.get_context("spawn")
    start = time.perf_counter()
    load_start = os.getloadavg()[0]
    cols = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*cols, console=console) as progress:
        with ProcessPoolExecutor(max_workers=args.workers, mp_context=ctx) as pool:
            task = progress.add_task("events", total=len(names))
            futs = [pool.submit(events_worker, n, str(POLYGONS[n])) for n in names]
            for f in as_completed(futs):
                r = f.result()
                run.polys[r["name"]] = r
                progress.advance(task)
        run.polys = {n: run.polys[n] for n in names}
        cells = [(n, k) for n in names for k in range(1, args.max_k + 1)]
        # largest first, so the two processes finish together
        cells.sort(key=lambda c: -(run.polys[c[0]]["events"] ** c[1]))
        task = progress.add_task("cells", total=len(cells))
        bars: dict[tuple[str, int], int] = {}
        queue = ctx.Manager().Queue()

        def drain() -> None:
            while True:
                try:
                    n, k, step = queue.get_nowait()
                except Empty:
                    return
                if (n, k) not in bars:
                    bars[(n, k)] = progress.add_task(f"  ({n}) k={k}", total=progress_total(run.polys[n]["ev"], k))
                progress.advance(bars[(n, k)], step)

        # one process per cell, so ru_maxrss is that cell's peak
        with ProcessPoolExecutor(max_workers=args.workers, mp_context=ctx, max_tasks_per_child=1) as pool:
            pending = {pool.submit(cell_worker, n, run.polys[n]["ev"], k, args.budget, args.anonymous, queue) for n, k in cells}
            while pending:
                done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                drain()
                for f in done:
                    r = f.result()
                    run.cells[(r["name"], r["k"])] = r
                    if (r["name"], r["k"]) in bars:
                        progress.remove_task(bars.pop((r["name"], r["k"])))
                    progress.update(task, advance=1, description=f"cells (last: ({r['name']}) k={r['k']} {cell_text(r)} in {r['seconds']:.1f} s)")
    wall = time.perf_counter() - start
    console.print(console_table(run, args.max_k, args.anonymous))
    text = markdown(run, args.max_k, args.anonymous, command, wall, args.budget, (load_start, os.getloadavg()[0]))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    console.print(f"wrote {args.out} (wall {wall:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
