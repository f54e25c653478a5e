"""Storm and NuSMV (factored encoding) on one large real LTS, built from a Table 1 polygon.

    python benchmarks/bench_big_lts.py fig1a:3

NAME:K builds benchmarks/polygons/NAME.json with K robots at event-interval midpoints (as
bench_validate.py does) and checks the three properties of bench_models.py with both tools.
Prints one line per step: states and transitions, then each tool's verdicts, wall seconds and,
for NuSMV, its CPU seconds and peak RSS.
"""
from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_validate import midpoint_lts  # noqa: E402

from lts2smv.checking.checkers import run_nusmv, run_storm  # noqa: E402
from lts2smv.properties import parse_property  # noqa: E402

PROPS = [("ltl", "G connectivity"), ("ctl", "AG EF covering"), ("ltl", "G F covering")]


def main(spec: str) -> None:
    start = time.perf_counter()
    lts = midpoint_lts(spec)
    print(f"{spec}: {lts.num_states} states, {len(lts.transitions)} transitions, built in {time.perf_counter() - start:.1f} s", flush=True)
    props = [parse_property(text, kind, lts.propositions) for kind, text in PROPS]
    start = time.perf_counter()
    verdicts = ["T" if r.holds else "F" for r in run_storm(lts, props)]
    print(f"storm (in memory): {' '.join(verdicts)} in {time.perf_counter() - start:.1f} s", flush=True)
    start = time.perf_counter()
    verdicts = ["T" if r.holds else "F" for r in run_nusmv(lts, props, encoding="factored", timeout=3600)]
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(f"nusmv (factored, export included): {' '.join(verdicts)} in {time.perf_counter() - start:.1f} s, "
          f"NuSMV CPU {usage.ru_utime + usage.ru_stime:.1f} s, peak RSS {usage.ru_maxrss // 1024} MB", flush=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "fig1a:3")
