"""Synthesis on the Table 1 polygons: winning regions, file size and solver time.

    python benchmarks/synthesis.py                 # fig1a..fig1d with two robots
    python benchmarks/synthesis.py fig1a:3         # choose NAME:K systems
    python benchmarks/synthesis.py --out benchmarks/results/synthesis_fig1a3.md fig1a:3

Each NAME:K is benchmarks/polygons/NAME.json with K robots at event-interval midpoints (as in
bench_validate.py). For each goal: does a controller win from the initial state, the sure-winning
region (the geometry adversarial, as synthesize computes it), the region a cooperative geometry
would give (what an MDP scheduler of Storm, resolving both choices, would claim), the number of
rules of the written file, and the seconds of the solver and of writing the file.
Writes benchmarks/results/synthesis.md (or --out FILE).
"""
from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from lts2smv.algorithms.cache import free_table  # noqa: E402

from lts2smv.synthesis.algorithm_file import algorithm_text, fair_algorithm_text  # noqa: E402
from lts2smv.synthesis.fair import solve_fair  # noqa: E402
from lts2smv.synthesis.game import game_of  # noqa: E402
from lts2smv.synthesis.goals import parse_goal  # noqa: E402
from lts2smv.synthesis.strategy import solve  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "synthesis.md"
GOALS = ["G connectivity", "F covering", "G connectivity & F covering", "G F covering",
         "G connectivity & G F covering", "G !covering", "G F covering --fair", "G connectivity & G F covering --fair"]
DEFAULT = ["fig1a:2", "fig1b:2", "fig1c:2", "fig1d:2"]
FAIR_MAX_STATES = 10**6  # the fair game has (k + 1) copies of every choice: keep it within a few GB


def midpoint_lts(spec: str):
    """benchmarks/polygons/NAME.json with K robots at event-interval midpoints, exactly as
    bench_validate.midpoint_lts places them, through the free-LTS cache ($LTS2SMV_CACHE)."""

    from lts2smv.abstraction.build import build_lts
    from lts2smv.system import parse_system

    name, k = spec.split(":")
    from systems import thirds_system

    polygon, robots, ev = thirds_system(name, int(k))
    system = parse_system({"polygon": polygon, "robots": robots}, name)
    return free_table(system, lambda: build_lts(system, nudge=True, events=ev), nudge=True, warn=print).lts


def main(specs: list[str], out: Path) -> None:
    rows, builds = [], []
    for spec in specs:
        start = time.perf_counter()
        lts = midpoint_lts(spec)
        built = time.perf_counter() - start
        game = game_of(lts)
        multi = int((np.diff(game.choice_start) > 1).sum())
        print(f"{spec}: {lts.num_states} states, {len(lts.transitions)} transitions, {multi} moves with several exits, built in {built:.1f} s", flush=True)
        builds.append(f"{spec}: {built:.1f} s")
        for text in GOALS:
            fair = text.endswith(" --fair")
            if fair and lts.num_states > FAIR_MAX_STATES:
                continue
            goal = parse_goal(text.removesuffix(" --fair"), lts.propositions)
            t = time.perf_counter()
            strategy = solve_fair(lts, goal) if fair else solve(lts, goal)
            solve_s = time.perf_counter() - t
            winning = int((strategy.free_winning() if fair else strategy.winning).sum())
            coop = "-" if fair else f"{int(solve(lts, goal, angelic=True).winning.sum()):,}"
            t = time.perf_counter()
            write = fair_algorithm_text if fair else algorithm_text
            rules = write(lts, strategy, "bench", spec).count("'when at ") if strategy.wins else 0
            write_s = time.perf_counter() - t
            row = (spec, f"{lts.num_states:,}", f"{len(lts.transitions):,}", f"{multi:,}", f"`{text}`",
                   "yes" if strategy.wins else "no", f"{winning:,}", coop,
                   f"{rules:,}" if strategy.wins else "-", f"{solve_s:.2f}", f"{write_s:.2f}" if strategy.wins else "-")
            print("  " + " | ".join(row[4:]), flush=True)
            rows.append(row)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
    head = ("system", "states", "transitions", "moves with >1 exit", "goal", "initial wins", "sure-winning states",
            "if the geometry cooperated", "rules written", "solve s", "write s")
    lines = [
        "# Synthesis on the Table 1 polygons",
        "",
        f"`python benchmarks/synthesis.py {'' if out == OUT else '--out ' + (str(out.relative_to(ROOT)) if out.is_relative_to(ROOT) else str(out)) + ' '}{' '.join(specs)}` (robots at event-interval midpoints; peak RSS {peak:,} MB",
        "for the whole run, LTS builds included; *built* is the free LTS's build or cache read). *Sure-winning states*: the states from which a central",
        "controller forces the goal whatever first exit the geometry takes (what `lts2smv synthesize`",
        "computes). *If the geometry cooperated*: the same fixpoints when the controller may also pick the",
        "exit, which is what resolving both choices by one MDP scheduler (Storm's `Pmax`) would claim; the",
        "difference is the states where that claim is wrong. *Rules written*: states the written controller",
        "can visit from the initial state (one rule each; with `--fair`: (state, mode) pairs). `--fair`: every",
        "robot must also move infinitely often (no cooperative baseline computed for those rows; not run above",
        f"{FAIR_MAX_STATES:,} states, where the expanded game would need several GB).",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "|".join("---" for _ in head) + "|",
    ]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    lines += ["", "Free LTS built (or read from the cache) in: " + ", ".join(builds) + "."]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    args = sys.argv[1:]
    out = OUT
    if args[:1] == ["--out"]:
        out, args = Path(args[1]).resolve(), args[2:]
    main(args or DEFAULT, out)
